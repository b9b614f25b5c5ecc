"""The optional reflex pathway of the position model (docs/model.md, "Imposed-position trials"; docs/methods/position.md).

The field separates intrinsic stiffness from a reflex torque driven by the
joint's velocity through a delay, a half-wave rectifier and a second-order
low-pass (the parallel cascade of Kearney, Stein and Parameswaran, 1997)::

    T_reflex(t) = g+ H[ max(ω(t - δ), 0) ] + g- H[ max(-ω(t - δ), 0) ],
    H(s) = ωn² / (s² + 2 ζ ωn s + ωn²)

One gain per direction [N m s/rad]: which direction stretches the
contracting muscle depends on the muscle, so both are offered and the fit
says which carries torque. Per trial, δ, ωn and ζ are continuous and bounded
(:class:`ReflexSpec`) and are fitted by bounded nonlinear least squares
(``scipy.optimize.least_squares``) of the torque with the gains and the
intrinsic parameters eliminated linearly at every step (variable
projection), started from the best point of a coarse grid. The linear
part ``s e^{-sδ} H(s)`` looks like a stiffness only between H's poles
``ωn (ζ ∓ sqrt(ζ² - 1))``: near ωn for ζ <= 1, over a band only towards the
corner of low ωn and high ζ, where a first-order low-pass of a long time
constant copies the angle. A fit that ends on a bound is marked
(``at_bound``); one whose delay ends on a bound, or whose ωn ends on its lower
one, is no reflex (``not_a_reflex``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...io.trial import Trial

#: The nonlinear parameters of the pathway, in the optimizer's order.
NONLINEAR = ("delay_s", "wn_hz", "zeta")


@dataclass(frozen=True)
class ReflexSpec:
    """The bounds of the pathway's delay, natural frequency and damping, and the grid the fit starts from.

    Parameters
    ----------
    delay_s : (float, float)
        δ [s]: the ankle's stretch reflex arrives 30–60 ms after the stretch
        (monosynaptic loop plus electromechanical delay); 20 ms is below any
        spinal loop, 120 ms reaches past the long-latency response.
    wn_hz : (float, float)
        ωn / 2π [Hz]: reflex stiffness of the ankle is a low-pass of a few Hz
        (the twitch dynamics of triceps surae); 1 Hz is below any twitch, 15 Hz
        above the perturbation's useful band.
    zeta : (float, float)
        ζ [-]: from an underdamped 0.3 to an overdamped 2 (a double pole at
        ωn has ζ = 1).
    grid : (int, int, int)
        Points per parameter of the coarse start grid (δ linear, ωn logarithmic, ζ linear). It
        only picks the start: 6 x 4 x 3 ends in the same minima on the five real ankle trials
        (δ within 1.3 ms, ωn within 1.2 %) at twice the cost.
    edge : float
        A fitted parameter within this share of its range of a bound counts as on the bound.
    """

    delay_s: tuple = (0.02, 0.12)
    wn_hz: tuple = (1.0, 15.0)
    zeta: tuple = (0.3, 2.0)
    grid: tuple = (4, 3, 3)
    edge: float = 0.01

    def __post_init__(self) -> None:
        for name in NONLINEAR:
            lo, hi = (float(v) for v in getattr(self, name))
            if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
                raise ValueError(f"ReflexSpec.{name} must be (low, high) with 0 < low < high, got {getattr(self, name)!r}")
            object.__setattr__(self, name, (lo, hi))
        if len(self.grid) != 3 or min(self.grid) < 1:
            raise ValueError(f"ReflexSpec.grid must be three counts >= 1, got {self.grid!r}")
        if not 0 <= self.edge < 0.5:
            raise ValueError(f"ReflexSpec.edge must be in [0, 0.5), got {self.edge!r}")

    # the optimizer works on (δ, log ωn, ζ) scaled to [0, 1]: one step size fits all three
    def to_unit(self, params) -> np.ndarray:
        d, w, z = params
        return np.array([(d - self.delay_s[0]) / (self.delay_s[1] - self.delay_s[0]),
                         np.log(w / self.wn_hz[0]) / np.log(self.wn_hz[1] / self.wn_hz[0]),
                         (z - self.zeta[0]) / (self.zeta[1] - self.zeta[0])])

    def from_unit(self, u) -> tuple[float, float, float]:
        u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
        return (float(self.delay_s[0] + u[0] * (self.delay_s[1] - self.delay_s[0])),
                float(self.wn_hz[0] * (self.wn_hz[1] / self.wn_hz[0]) ** u[1]),
                float(self.zeta[0] + u[2] * (self.zeta[1] - self.zeta[0])))

    def start_grid(self) -> list[tuple[float, float, float]]:
        """The coarse grid's points (interior: a start on a bound is a bad start)."""
        axes = [(np.arange(n) + 0.5) / n for n in self.grid]
        return [self.from_unit((a, b, c)) for a in axes[0] for b in axes[1] for c in axes[2]]

    def on_bound(self, params) -> list[str]:
        """The names of the parameters within ``edge`` of a bound."""
        u = self.to_unit(params)
        return [name for name, v in zip(NONLINEAR, u) if v <= self.edge or v >= 1.0 - self.edge]

    def not_a_reflex(self, params) -> list[str]:
        """The bounds that say the pathway is no reflex: δ on either bound, or ωn on its lower one.

        A delay on a bound is not identified, and a delay is what tells a reflex from
        the intrinsic damping; ωn on 1 Hz is the corner where the low-pass integrates
        velocity and copies the angle, so the pathway stands in for a stiffness. ζ on
        2 or ωn on 15 Hz are the form's limits towards a first-order low-pass and towards
        none: a delayed reflex all the same, reported in ``at_bound`` but not disqualifying.
        """
        u = self.to_unit(params)
        out = ["delay_s"] if (u[0] <= self.edge or u[0] >= 1.0 - self.edge) else []
        return out + (["wn_hz"] if u[1] <= self.edge else [])


def _lowpass(x: np.ndarray, dt: float, wn: float, zeta: float) -> np.ndarray:
    """``ωn² / (s² + 2 ζ ωn s + ωn²)`` applied to ``x`` along axis 0 (zero initial state).

    Bilinear transform ``s = c (1 - z⁻¹)/(1 + z⁻¹)``, ``c = 2/dt``, prewarped at
    ωn so the resonance sits where the continuous filter's does; written out
    (scipy.signal.bilinear's polynomial arithmetic costs more than the filtering).
    """
    from scipy.signal import lfilter

    c = 2.0 / dt
    w = c * np.tan(wn * dt / 2.0)
    a = np.array([c * c + 2.0 * zeta * w * c + w * w, 2.0 * (w * w - c * c), c * c - 2.0 * zeta * w * c + w * w])
    b = w * w * np.array([1.0, 2.0, 1.0])
    if x.ndim == 2 and x.dtype == np.float64:
        from .compiled import biquad_columns

        return biquad_columns(b / a[0], a / a[0], x)  # lfilter's arithmetic to the bit, in half its time (.compiled)
    return lfilter(b / a[0], a / a[0], x, axis=0)


def _columns(t: np.ndarray, omega: np.ndarray, dt: float, delay_s: float, wn_hz: float, zeta: float) -> np.ndarray:
    delayed = np.interp(t - delay_s, t, omega, left=0.0)
    rectified = np.column_stack([np.maximum(delayed, 0.0), np.maximum(-delayed, 0.0)])
    return _lowpass(rectified, dt, 2.0 * np.pi * wn_hz, zeta)


def reflex_columns(trial: Trial, delay_s: float, wn_hz: float, zeta: float) -> np.ndarray:
    """The two reflex regressors (positive and negative velocity through δ and H), shape (N, 2) [rad/s].

    The delay is continuous: ω(t - δ) is interpolated linearly between samples (zero before the trial).
    """
    return _columns(np.asarray(trial.t, dtype=float), np.asarray(trial.omega, dtype=float), trial.dt,
                    delay_s, wn_hz, zeta)


def pathway_columns(trial: Trial, pathway: dict) -> np.ndarray:
    """:func:`reflex_columns` of a fitted pathway (a dict with :data:`NONLINEAR` keys)."""
    return reflex_columns(trial, *(pathway[name] for name in NONLINEAR))


def reflex_torque(trial: Trial, pathway: dict | None) -> np.ndarray:
    """The fitted reflex torque of one trial [N m] (zeros without a pathway)."""
    if not pathway:
        return np.zeros(trial.n)
    return pathway_columns(trial, pathway) @ np.array([pathway["gain_pos"], pathway["gain_neg"]])


def reflex_response(pathway: dict, f_hz: np.ndarray) -> np.ndarray:
    """The pathway's linearized torque/angle response at ``f_hz`` [N m/rad] (complex).

    A half-wave rectifier passes half of a zero-mean velocity in each
    direction, so the linear part of the torque is
    ``(g+ - g-)/2 · s e^{-sδ} H(s)`` times the angle.
    """
    s = 2j * np.pi * np.asarray(f_hz, dtype=float)
    wn = 2.0 * np.pi * pathway["wn_hz"]
    H = wn * wn / (s * s + 2.0 * pathway["zeta"] * wn * s + wn * wn)
    return 0.5 * (pathway["gain_pos"] - pathway["gain_neg"]) * s * np.exp(-s * pathway["delay_s"]) * H


def fit_pathway(trial: Trial, X0: np.ndarray, y: np.ndarray, spec: ReflexSpec, rows: np.ndarray | None = None,
                grid_columns: dict | None = None) -> dict:
    """δ, ωn, ζ of the trial by variable projection: bounded least squares of the torque SSE on ``rows``.

    ``X0`` holds the linear regressors fitted with the gains (the intrinsic
    model's); ``rows`` (boolean, default all) the samples fitted. ``grid_columns``, a dict the caller keeps
    for one trial and spec, holds the start grid's :func:`reflex_columns` over the whole trial, which do not
    depend on ``rows``: the folds of :func:`.reflex_decision.decide_reflex` compute them once. Returns
    ``{"delay_s", "wn_hz", "zeta", "sse", "at_bound", "not_a_reflex", "nfev", "converged"}``;
    ``at_bound`` lists the parameters that ended on a bound, ``not_a_reflex`` those of them
    that say the pathway is no reflex (:meth:`ReflexSpec.not_a_reflex`).
    """
    from scipy.optimize import least_squares

    rows = np.ones(trial.n, dtype=bool) if rows is None else np.asarray(rows, dtype=bool)
    t, omega, dt = np.asarray(trial.t, dtype=float), np.asarray(trial.omega, dtype=float), trial.dt  # read once
    fitted = np.flatnonzero(rows)  # the same rows as the mask; taking them by index costs a tenth of masking
    Q, _ = np.linalg.qr(X0[rows])
    y_perp = y[rows] - Q @ (Q.T @ y[rows])  # the intrinsic model projected out once

    def residual(params, columns=None) -> np.ndarray:
        R = (_columns(t, omega, dt, *params) if columns is None else columns).take(fitted, axis=0)
        R = R - Q @ (Q.T @ R)
        G = R.T @ R  # the gains from their 2x2 normal equations (R has full rank unless ω never changes sign)
        c = np.linalg.solve(G + 1e-12 * np.trace(G) * np.eye(2), R.T @ y_perp)
        return y_perp - R @ c

    starts = spec.start_grid()
    grid_columns = {} if grid_columns is None else grid_columns
    for p in starts:
        if p not in grid_columns:
            grid_columns[p] = _columns(t, omega, dt, *p)
    sse = [float(np.sum(residual(p, grid_columns[p]) ** 2)) for p in starts]
    start = starts[int(np.argmin(sse))]
    result = least_squares(lambda u: residual(spec.from_unit(u)), spec.to_unit(start), bounds=(0.0, 1.0),
                           x_scale=1.0, diff_step=1e-3, xtol=1e-6, ftol=1e-8)
    params = spec.from_unit(result.x)
    return {**dict(zip(NONLINEAR, params)), "sse": float(2.0 * result.cost), "at_bound": spec.on_bound(params),
            "not_a_reflex": spec.not_a_reflex(params), "nfev": int(result.nfev + len(starts)),
            "converged": bool(result.status > 0)}


def choose_reflex(trial: Trial, spec: ReflexSpec) -> dict:
    """The pathway of one trial with all the intrinsic parameters free (:func:`fit_pathway` on the whole trial)."""
    from .constants import design, torque

    return fit_pathway(trial, design(trial), torque(trial), spec)
