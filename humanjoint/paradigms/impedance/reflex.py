"""The optional reflex pathway of the position model (docs/model.md, "Imposed-position trials").

The field separates intrinsic stiffness from a reflex torque driven by the
joint's velocity through a delay, a half-wave rectifier and a low-pass (the
parallel-cascade structure of the NLID toolbox)::

    T_reflex(t) = g+ LP_tau[ max(ω(t - δ), 0) ] + g- LP_tau[ max(-ω(t - δ), 0) ]

with ``LP_tau`` a first-order low-pass of time constant τ. One gain per
direction: which direction stretches the contracting muscle depends on the
muscle, so both are offered and the fit says which carries torque. Per
trial, δ and τ are chosen on a grid (:class:`ReflexSpec`) by the torque SSE
of the whole model (the gains enter it linearly, so each grid point is one
least-squares solve: variable projection).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...io.trial import Trial


@dataclass(frozen=True)
class ReflexSpec:
    """The grid the reflex pathway's delay and time constant are chosen on.

    Parameters
    ----------
    delays_s : tuple of float
        Candidate delays δ [s]; the ankle's stretch reflex arrives ~40 ms after the stretch.
    taus_s : tuple of float
        Candidate low-pass time constants τ [s].
    """

    # wide enough that a real ankle's pathway lies inside (on the measured trials the old 0.1 s and 0.24 s edges held)
    delays_s: tuple = tuple(np.round(np.arange(0.02, 0.1501, 0.005), 4))
    taus_s: tuple = (0.01, 0.02, 0.04, 0.06, 0.08, 0.12, 0.16, 0.24, 0.32, 0.48)

    def __post_init__(self) -> None:
        for name in ("delays_s", "taus_s"):
            values = np.asarray(getattr(self, name), dtype=float)
            if values.ndim != 1 or values.size == 0 or np.any(values < 0) or not np.all(np.isfinite(values)):
                raise ValueError(f"ReflexSpec.{name} must be a non-empty list of non-negative seconds, "
                                 f"got {getattr(self, name)!r}")
            object.__setattr__(self, name, tuple(float(v) for v in values))
        if min(self.taus_s) <= 0:
            raise ValueError(f"ReflexSpec.taus_s must be > 0, got {self.taus_s!r}")


def reflex_columns(trial: Trial, delay_s: float, tau_s: float) -> np.ndarray:
    """The two reflex regressors (positive and negative velocity), shape (N, 2) [rad/s]."""
    from scipy.signal import lfilter

    dt = trial.dt
    shift = int(round(delay_s / dt))
    omega = np.asarray(trial.omega, dtype=float)
    delayed = np.concatenate([np.zeros(shift), omega[: omega.size - shift]]) if shift else omega
    a = np.exp(-dt / tau_s)
    out = np.empty((trial.n, 2))
    for j, rectified in enumerate((np.maximum(delayed, 0.0), np.maximum(-delayed, 0.0))):
        out[:, j] = lfilter([1.0 - a], [1.0, -a], rectified)
    return out


def reflex_torque(trial: Trial, pathway: dict | None) -> np.ndarray:
    """The fitted reflex torque of one trial [N m] (zeros without a pathway)."""
    if not pathway:
        return np.zeros(trial.n)
    cols = reflex_columns(trial, pathway["delay_s"], pathway["tau_s"])
    return cols @ np.array([pathway["gain_pos"], pathway["gain_neg"]])


def choose_reflex(trial: Trial, spec: ReflexSpec) -> dict:
    """The delay and time constant of the grid that minimise the trial's torque SSE (all linear parameters free).

    Returns ``{"delay_s", "tau_s", "sse"}``.
    """
    from .constants import design, torque

    base = design(trial)
    y = torque(trial)
    best = None
    for delay in spec.delays_s:
        for tau in spec.taus_s:
            X = np.column_stack([base, reflex_columns(trial, delay, tau)])
            coef, *_ = np.linalg.lstsq(X, y, rcond=None)
            r = y - X @ coef
            sse = float(r @ r)
            if best is None or sse < best["sse"]:
                best = {"delay_s": float(delay), "tau_s": float(tau), "sse": sse}
    return best
