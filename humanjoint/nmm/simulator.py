"""Python interface to the NMM simulator (docs/model.md).

Inputs live on a uniform grid of period ``input_dt`` (by default the analysis
grid). On the simulation step ``h`` the torque is interpolated linearly and
the target held (a step stays a step); a stiffness profile and B are held over
each analysis step ``dt``, and a law's output is updated on its clock
(:mod:`.clock`: every simulation step by default, or held per analysis step);
theta, omega and alpha are reported at the analysis times ``t_i = i dt``.
Delays are rounded to whole simulation steps.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .. import signals as _signals
from . import clock as _clock
from .kernel import STATUS_DIVERGED, grid_to_substeps, simulate_kernel
from .law import StiffnessLaw
from .params import ANALYSIS_DT, K_MAX, K_MIN, SIMULATION_DT, SIMULATION_DT_MAX, NMMParams

#: |theta| beyond which a simulation counts as diverged [rad]: no elbow turns
#: half a revolution away from centre.
THETA_LIMIT = np.pi


class SimulationError(ValueError):
    """Inputs a simulation cannot run on."""


@dataclass
class SimResult:
    """Outcome of one simulation, on the analysis grid.

    Attributes
    ----------
    t : ndarray, shape (N,)        analysis times [s]
    theta, omega, alpha : ndarray  elbow angle [rad], velocity [rad/s], acceleration [rad/s^2]
    k : ndarray                    stiffness at each analysis time [N m/rad] (over the step on the hold clock)
    u : ndarray                    controller torque at each analysis time [N m]
    status : str                   ``"ok"`` or ``"diverged"``
    fail_time : float or None      first analysis time with |theta| > limit
    n_pinned : int                 steps where the law's output was clipped to a bound
    """

    t: np.ndarray
    theta: np.ndarray
    omega: np.ndarray
    alpha: np.ndarray
    k: np.ndarray
    u: np.ndarray
    status: str = "ok"
    fail_time: float | None = None
    n_pinned: int = 0
    extra: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def pinned_fraction(self) -> float:
        return self.n_pinned / max(len(self.t), 1)

    def sse(self, theta_data: np.ndarray) -> float:
        """Eq. 2.1: sum of squared angle errors [rad^2]; ``inf`` if diverged."""
        if not self.ok:
            return float("inf")
        return float(np.sum((self.theta - np.asarray(theta_data)) ** 2))

    def to_frame(self) -> pd.DataFrame:
        return pd.DataFrame(
            {"t": self.t, "theta": self.theta, "omega": self.omega, "alpha": self.alpha, "k": self.k, "u": self.u}
        )


def substeps_per_step(dt: float, h: float) -> int:
    """Number of simulation steps per analysis step; ``dt`` must be a multiple of ``h``."""
    if not (0 < h <= SIMULATION_DT_MAX + 1e-12):
        raise SimulationError(f"simulation step h={h} s must lie in (0, {SIMULATION_DT_MAX}] s (docs/model.md)")
    if not dt > 0:
        raise SimulationError(f"analysis step dt must be > 0, got {dt}")
    ratio = dt / h
    S = int(round(ratio))
    if S < 1 or abs(ratio - S) > 1e-6:
        raise SimulationError(f"analysis step dt={dt} s must be a whole multiple of the simulation step h={h} s")
    return S


def _as_series(name: str, values, n: int | None) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    if arr.ndim != 1:
        raise SimulationError(f"{name} must be one-dimensional, got shape {arr.shape}")
    if n is not None and arr.size != n:
        raise SimulationError(f"{name} has {arr.size} samples, expected {n}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise SimulationError(f"{name} is not finite at sample {bad[0]}")
    return arr


def law_arrays(law: StiffnessLaw | None) -> tuple[np.ndarray, np.ndarray]:
    if law is None:
        return np.zeros((0, 7), dtype=np.int64), np.zeros(0)
    return np.ascontiguousarray(law.exponents, dtype=np.int64), np.ascontiguousarray(law.coefs)


def simulate(
    params: NMMParams,
    disturbance,
    target=None,
    *,
    dt: float = ANALYSIS_DT,
    h: float = SIMULATION_DT,
    input_dt: float | None = None,
    stiffness=None,
    damping=None,
    law: StiffnessLaw | None = None,
    law_signals=None,
    law_delay: float | None = None,
    law_clock: str | None = None,
    plant_torque=None,
    theta0: float = 0.0,
    omega0: float = 0.0,
    k_bounds: tuple[float, float] = (K_MIN, K_MAX),
    theta_limit: float = THETA_LIMIT,
) -> SimResult:
    """Simulate the NMM of docs/model.md on one trial.

    Parameters
    ----------
    params : NMMParams
        Subject constants.
    disturbance : array_like, shape (n,)
        External torque D on the handle [N m], sampled every ``input_dt``.
    target : array_like, shape (n,), optional
        Target theta_ref [rad]; zero when omitted (disturbance trials).
    dt : float
        Analysis step [s]: K held, law evaluated, theta reported.
    h : float
        Simulation step [s] (docs/model.md default 1 ms, at most 5 ms).
    input_dt : float, optional
        Sample period of the inputs [s]; defaults to ``dt``.
    stiffness : float or array_like, shape (N,), optional
        Stiffness per analysis step [N m/rad]; ``params.K0`` when omitted. With
        a law the law's output is added to it (pass 0 for the law alone, the
        default when a law is given).
    damping : float or array_like, shape (N,), optional
        Damping per analysis step [N m s/rad]; ``params.B0`` when omitted.
    law : StiffnessLaw, optional
        Stiffness law read ``law_delay`` seconds old and clipped to ``k_bounds``.
    law_delay : float, optional
        Age of the signals the law reads [s]; one analysis step ``dt`` by
        default (docs/model.md, thesis Section 7.3).
    law_clock : {"substep", "hold"}, optional
        When the law is evaluated: every simulation step ``h`` from the
        signals ``law_delay`` old (``substep``), or once per analysis step and
        held (``hold``, the thesis's 20 ms choice); the process default of
        :func:`humanjoint.nmm.clock.set_law_clock` when omitted.
    law_signals : array_like, shape (N, 3), optional
        Measured D, D', D'' on the analysis grid [N m, N m/s, N m/s^2] for the
        law; estimated from ``disturbance`` with :func:`humanjoint.signals.derivatives`
        when omitted.
    plant_torque : array_like, shape (N*S,), optional
        Torque acting on the plant per simulation step, if it differs from the
        interpolated ``disturbance`` (the synthetic cohort adds motor noise
        here, which the forward model does not know about).
    theta0, omega0 : float
        Initial state [rad, rad/s]; the arm rests there before t = 0.

    Returns
    -------
    SimResult
    """
    if not isinstance(params, NMMParams):
        raise SimulationError("params must be an NMMParams")
    input_dt = dt if input_dt is None else float(input_dt)
    S = substeps_per_step(dt, h)
    D_in = _as_series("disturbance", disturbance, None)
    if D_in.size < 2:
        raise SimulationError("a simulation needs at least two input samples")
    target_in = np.zeros_like(D_in) if target is None else _as_series("target", target, D_in.size)
    if not input_dt > 0:
        raise SimulationError(f"input_dt must be > 0, got {input_dt}")
    duration = D_in.size * input_dt
    N = int(np.floor(duration / dt + 1e-9))
    if N < 1:
        raise SimulationError(f"inputs cover {duration} s, less than one analysis step of {dt} s")
    t_in = np.arange(D_in.size) * input_dt
    t_grid = np.arange(N) * dt
    on_grid = input_dt == dt and D_in.size >= N  # inputs on the analysis grid: no search needed

    if plant_torque is not None:
        D_sub = _as_series("plant_torque", plant_torque, N * S)
    elif on_grid:
        D_sub = grid_to_substeps(D_in, float(dt), N, S, float(h))
    else:
        D_sub = _signals.resample_linear(t_in, D_in, np.arange(N * S) * h)
    if target is None:
        target_sub = np.zeros(N * S)
    elif on_grid:
        # the held target of substep n is sample n // S
        target_sub = np.repeat(target_in[:N], S)
    else:
        target_sub = _signals.resample_hold(t_in, target_in, np.arange(N * S) * h)

    exps, coefs = law_arrays(law)
    if stiffness is None:
        stiffness = 0.0 if law is not None else params.K0
    k_base = np.broadcast_to(np.asarray(stiffness, dtype=float), (N,)).copy()
    _as_series("stiffness", k_base, N)
    lo, hi = k_bounds
    if law is None and (k_base.min() < lo - 1e-9 or k_base.max() > hi + 1e-9):
        raise SimulationError(f"stiffness profile leaves the bounds [{lo}, {hi}] N m/rad")
    B_steps = np.broadcast_to(np.asarray(params.B0 if damping is None else damping, dtype=float), (N,)).copy()
    _as_series("damping", B_steps, N)

    clock = _clock.resolve(law_clock)
    every = _clock.law_every(clock, S)
    signals4 = np.zeros((N, 4))
    if law is not None:
        if law_signals is None:
            fs = 1.0 / input_dt
            spec = _signals.FilterSpec(cutoff_hz=min(10.0, 0.4 * fs))
            D_f, dD, ddD = _signals.derivatives(D_in, fs, spec)
            law_signals = np.column_stack(
                [_signals.resample_linear(t_in, v, t_grid) for v in (D_f, dD, ddD)]
            )
        law_signals = np.asarray(law_signals, dtype=float)
        if law_signals.shape != (N, 3):
            raise SimulationError(f"law_signals must have shape ({N}, 3), got {law_signals.shape}")
        if not np.all(np.isfinite(law_signals)):
            raise SimulationError("law_signals are not all finite")
        signals4[:, :3] = law_signals
        signals4[:, 3] = _signals.resample_hold(t_in, target_in, t_grid)
    delay_s = dt if law_delay is None else float(law_delay)
    d_law = _clock.law_delay_updates(delay_s, dt, h, clock)
    if law is not None and d_law * every < S:
        raise SimulationError(f"law_delay={law_delay} s must be at least one analysis step ({dt} s)")

    out = {name: np.empty(N) for name in ("theta", "omega", "alpha", "k", "u")}
    status, fail_step, n_pinned = simulate_kernel(
        np.ascontiguousarray(D_sub),
        np.ascontiguousarray(target_sub),
        S,
        k_base,
        B_steps,
        exps,
        coefs,
        signals4,
        max(d_law, S // every),
        every,
        params.J,
        params.Kp,
        params.Ki,
        params.Kd,
        params.G,
        params.w_p,
        params.w_v,
        int(round(params.tau_p / h)),
        int(round(params.tau_v / h)),
        h,
        float(theta0),
        float(omega0),
        float(lo),
        float(hi),
        float(theta_limit),
        out["theta"],
        out["omega"],
        out["alpha"],
        out["k"],
        out["u"],
    )
    return SimResult(
        t=t_grid,
        status="diverged" if status == STATUS_DIVERGED else "ok",
        fail_time=float(t_grid[fail_step]) if status == STATUS_DIVERGED and fail_step < N else (
            float(N * dt) if status == STATUS_DIVERGED else None
        ),
        n_pinned=int(n_pinned),
        **out,
    )
