"""When the stiffness law is evaluated inside a simulation: its clock (docs/model.md, "The law's clock").

``substep`` (the default) evaluates the law at every simulation step ``h``
(1 ms), from the signals of ``delta`` seconds before, as a rig's controller
and a person do: the model's own theta, omega, alpha at that substep and the
measured D, D', D'' read between the analysis samples by linear interpolation
(the reading of the torque the plant gets), the target held.
``hold`` is the thesis's choice (Sections 4.2, 7.3): the law is evaluated once
per analysis step ``dt`` (20 ms) from the signals one step old, and its output
held over the step.

Stiffness profiles k(i) live on the analysis grid under both clocks (thesis
Chapter 4): only a law's output changes within a step.
"""

from __future__ import annotations

import os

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

    The workflow's jobs get theirs from :data:`ENV_VAR` instead, read when this module is imported.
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
