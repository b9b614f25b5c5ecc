"""When the stiffness law is evaluated inside a simulation: its clock (docs/model.md, "The law's clock").

``substep`` (the default) evaluates the law at every simulation step ``h``
(1 ms), from the signals of ``delta`` seconds before, as a rig's controller
and a person do: the model's own theta, omega, alpha at that substep and the
measured D, D', D'' read between the analysis samples by linear interpolation
(the same reading of the torque the plant gets), the target held.
``hold`` is the thesis's choice (Sections 4.2, 7.3): the law is evaluated once
per analysis step ``dt`` (20 ms) from the signals one step old, and its output
held over the step.

Stiffness profiles k(i) live on the analysis grid under both clocks (thesis
Chapter 4): only a law's output changes within a step.
"""

from __future__ import annotations

import os

import numpy as np

from .kernel import grid_to_substeps

#: The clocks a law can run on.
LAW_CLOCKS = ("substep", "hold")
#: The project's default: the law updated every simulation step.
DEFAULT_LAW_CLOCK = "substep"

#: Environment variable the workflow sets from ``analysis.law_clock`` for every job (workflow/rules/common.smk).
ENV_VAR = "HUMANJOINT_LAW_CLOCK"

_current = [os.environ.get(ENV_VAR, DEFAULT_LAW_CLOCK)]


def resolve(clock: str | None) -> str:
    """``clock``, or the process default (:func:`set_law_clock`) when None; unknown names are an error."""
    name = _current[0] if clock is None else clock
    if name not in LAW_CLOCKS:
        origin = f" (from ${ENV_VAR})" if clock is None else ""
        raise ValueError(f"law clock {name!r}{origin} is not one of {list(LAW_CLOCKS)} "
                         "(docs/model.md, \"The law's clock\")")
    return name


def set_law_clock(clock: str) -> str:
    """Make ``clock`` the default of every later simulation in this process; returns the previous one.

    The workflow calls it once per job with ``analysis.law_clock`` of the configuration.
    """
    previous = _current[0]
    _current[0] = resolve(clock)
    return previous


def law_every(clock: str, S: int) -> int:
    """Substeps between two law updates: 1 (``substep``) or ``S`` (``hold``)."""
    return 1 if resolve(clock) == "substep" else int(S)


def law_delay_updates(law_delay: float, dt: float, h: float, clock: str) -> int:
    """The law's delay [s] in law updates: whole simulation steps (``substep``) or analysis steps (``hold``)."""
    return int(round(law_delay / (h if resolve(clock) == "substep" else dt)))


def law_inputs(signals: np.ndarray, target_grid: np.ndarray, target_sub: np.ndarray, dt: float, S: int, h: float,
               clock: str) -> np.ndarray:
    """The measured signals a law reads at each of its updates, shape (updates, 4): D, D', D'', theta_ref.

    ``signals`` (N, 3) and ``target_grid`` (N,) are on the analysis grid. On the ``substep`` clock D, D',
    D'' are interpolated linearly to the simulation steps, operation for operation as the plant's torque
    (:func:`.kernel.grid_to_substeps`), and the target is the held ``target_sub`` the controller sees.
    """
    N = signals.shape[0]
    out = np.empty((N * S if resolve(clock) == "substep" else N, 4))
    if resolve(clock) == "substep":
        for c in range(3):
            out[:, c] = grid_to_substeps(np.ascontiguousarray(signals[:, c]), float(dt), N, S, float(h))
        out[:, 3] = target_sub[:N * S]
    else:
        out[:, :3] = signals
        out[:, 3] = target_grid
    return out
