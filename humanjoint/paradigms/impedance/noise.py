"""The measurement noise of an imposed-position trial, estimated without a stiffness model (docs/methods/position.md).

The discrepancy principle (:class:`humanjoint.profiles.regularization.Discrepancy`) lets k(t) vary exactly as far
as the torque residual exceeds the noise, so the noise must not already hold
the variation the profile is meant to show. A model of *how* k varies (k a
function of the operating angle, of the background torque, of the cycle
phase) would decide the answer before the data do: every variation it
cannot express would be called noise, and at one operating angle k(t) would
come out flat however much it moved.

The estimate here assumes only that k(t) is *locally smooth*: over every
window the torque less the held parts -- and less the background torque's
slow part T0(t) - T0 that the profile itself fits (:mod:`.background`,
chosen without this estimate) -- is fitted by least squares with k a
polynomial of degree ``degree`` in time (2; with the source
``measured_degree`` the degree held-out blocks choose, "The local degree"
below) and one damping B::

    y(i) - ΔT0(t_i) = (c0 + c1 s + c2 s^2) p(i) + B ω(i) + e(i),   s in [-1, 1] across the window

and σ² is the pooled residual sum of squares over the pooled residual
degrees of freedom, ``Σ SSE_w / Σ (n_w - degree - 2)``.

The background torque: a contraction that changes moves T0, and a fit that
held T0 at one constant would count the drift as noise (on the rig
generator's contraction ramp, 0 to 12 N m over 20 s, σ² came out a hundred
times the true 0.16 N^2 m^2 and the profile flat). The drift is taken out by
the same T0(t) the profile fits, so the discrepancy principle compares the
profile's residual with the noise of the profile's own model. The
alternative, an intercept and a slope in every local fit
(``background="local"``), also follows a drift, but it takes up the slow
part of the noise too, which its degrees of freedom do not count: on the rig
generator's 15 Hz coloured noise σ² came out 8 % below the estimate with the
profile's T0(t), λ fell by more than a decade and the ``full`` profile hit
its k'' limits at hundreds of steps; on the real ankle trials, whose torque
holds much slow noise, the profiles' interquartile range rose from 7-19 % to
15-39 %. It is kept for comparison.

The local degree (:func:`choose_degree`, noise source ``measured_degree``,
opt-in): every window is cut into seven
equal blocks, each of the five inner ones left out in turn (interpolation),
the rest fitted with each degree of :data:`DEGREES` (2, 3, 4) and the block
predicted; the lowest degree whose held-out SSE per window lies within one
standard error of the least is taken. A quadratic that cannot follow k within
a window leaves its misfit in σ² and the profile comes out too smooth (on the
synthetic A3, k twelvefold within 1.5 s in 1.2 s windows, degree 4 is taken
and the profile's RMS error falls from 0.31 to 0.09 of the truth's SD).
Degrees 0 and 1 are not candidates: where k moves at all, a local model too
simple for it biases σ² upward, and the discrepancy λ is steep in σ² (on a
contraction ramp a 7 % higher σ² multiplied λ by 6.5), while the held-out
blocks cannot tell a slowly moving k from a constant one. It is not the
default: the smaller λ it gives where k moves fast leaves more of the Chapter 4
k'' limits to the QP (on the 150 s, 1 kHz benchmark trial of movement cycles
450 rows instead of 82), and the ``full`` profile of that trial then takes
about 10 s instead of 1.5 s.

The window: it holds ``switches`` (30) correlation times of the perturbation (the lag at which its
autocorrelation falls to one half: about one switch of a binary sequence),
and at least ``min_window_s`` (0.5 s): a local fit must see many
independent values of the perturbation, or it fits any torque that is not
noise -- a slow contraction riding on the slow part of the angle, a reflex --
as a local k and B (on the real ankle trials, whose sequence switches about
every 140 ms, a 0.5 s window puts σ 26-44 % below the residual of a constant
k and the profile follows that torque). The windows are
disjoint, so the estimate is a sum of independent local fits (O(N)); none
of them knows θ_op or the cycle, and T0 only as the profile's T0(t). What
it counts as noise: sensor noise, torque noise of any colour, the torque the model's structure cannot hold at
any k (reflex, a sensor's own pole, a background torque that moves faster
than the profile's T0(t) can follow). What it does not: any k(t) smooth on
the window's scale, nor a background the profile's T0(t) holds.

When it fails (the docs say the same): a k that changes faster than a
quadratic can follow within one window (steps, bursts shorter than about a
fifth of a window; with a slow perturbation, whose windows are long, any
change within a few seconds) leaves its change in the residual, so σ² comes
out high and the profile too smooth; torque noise much slower than the perturbation
that the local k partly fits lowers σ² a little (its degrees of freedom are
counted as if the noise were white: on the rig generator's 15 Hz coloured
noise about 2 % in SD at 0.5 s windows).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class TorqueNoise:
    """A measurement-noise estimate of one trial's torque.

    Attributes
    ----------
    variance : float
        σ² per analysis step [N^2 m^2].
    windows : int
        Local fits pooled.
    dof : int
        Residual degrees of freedom pooled.
    window_s : float
        Window length [s].
    degree : int
        Degree of k's local polynomial in time.
    background_degree : int
        Degree of the local background torque's polynomial in time (-1: none).
    """

    variance: float
    windows: int
    dof: int
    window_s: float
    degree: int
    background_degree: int = -1

    def describe(self) -> str:
        bg = ("" if self.background_degree < 0 else
              f", a local background torque of degree {self.background_degree}")
        return (f"{self.windows} local fits of {self.window_s:.3g} s (measured: k a degree-{self.degree} "
                f"polynomial in time, B constant{bg}; {self.dof} residual degrees of freedom)")


def torque_noise(p: np.ndarray, omega: np.ndarray, y: np.ndarray, dt: float, window_s: float = 0.5,
                 degree: int = 2, background_degree: int | None = None) -> TorqueNoise:
    """σ² [N^2 m^2] of ``y = k(t) p + B ω + T0(t) + e`` by pooled local polynomial fits (module docstring).

    Parameters
    ----------
    p, omega, y : ndarray (N,)
        Perturbation θ - θ_op [rad], ω [rad/s], torque less the held parts [N m].
    dt : float
        Analysis step [s].
    window_s : float
        Length of each local fit [s]; a tail shorter than a window is left out.
    degree : int
        Degree of k's local polynomial in time (0: k constant per window).
    background_degree : int or None
        Degree of the local background torque's polynomial in time (1: an intercept and a slope per
        window; None: no local background, the held T0 taken as exact).

    Raises
    ------
    ValueError
        If the arrays differ in length or are not finite, or the trial holds
        no window with more samples than unknowns.
    """
    p, omega, y = (np.asarray(a, dtype=float) for a in (p, omega, y))
    if not (p.shape == omega.shape == y.shape and p.ndim == 1):
        raise ValueError(f"p, omega and y must be vectors of one length, got {p.shape}, {omega.shape}, {y.shape}")
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(omega)) and np.all(np.isfinite(y))):
        raise ValueError("the noise estimate needs finite p, omega and y")
    if int(degree) != degree or degree < 0 or not window_s > 0:
        raise ValueError(f"degree must be an integer >= 0 and window_s > 0, got {degree!r}, {window_s!r}")
    if background_degree is not None and (int(background_degree) != background_degree or background_degree < 0):
        raise ValueError(f"background_degree must be an integer >= 0 or None, got {background_degree!r}")
    P, W, Y, s, n_bg = _windows(p, omega, y, dt, window_s, int(degree) + 2, background_degree)
    X = _design(P, W, s, int(degree), n_bg)
    r = Y - np.einsum("mwi,mi->mw", X, _local_coef(X, Y))
    dof = P.shape[0] * (P.shape[1] - X.shape[2])
    return TorqueNoise(float(np.sum(r * r)) / dof, int(P.shape[0]), int(dof), float(window_s), int(degree),
                       -1 if background_degree is None else int(background_degree))


def _windows(p, omega, y, dt: float, window_s: float, unknowns: int, background_degree: int | None):
    """The disjoint windows of p, ω, y as (m, width) arrays, the local time s in [-1, 1] and the background's
    column count; ValueError when no window has more samples than ``unknowns`` (plus the background's)."""
    width = int(round(window_s / dt))
    n_bg = 0 if background_degree is None else int(background_degree) + 1
    unknowns += n_bg
    m = p.size // max(width, 1)
    if width <= unknowns or m < 1:
        raise ValueError(f"a {window_s:g} s window holds {width} steps of {dt:g} s and the trial {p.size}: "
                         f"the local fits need more than {unknowns} steps in at least one window")
    P, W, Y = (a[: m * width].reshape(m, width) for a in (p, omega, y))
    return P, W, Y, np.linspace(-1.0, 1.0, width), n_bg


def _design(P, W, s, degree: int, n_bg: int) -> np.ndarray:
    """Every window's local design (m, width, unknowns): p s^0..p s^degree, ω, and the background's s^0.."""
    ones = np.ones_like(P)
    return np.stack([P * s ** d for d in range(degree + 1)] + [W] + [ones * s ** d for d in range(n_bg)], axis=2)


def _local_coef(X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Each window's least-squares coefficients (m, unknowns) of ``Y ~ X``."""
    G = np.einsum("mwi,mwj->mij", X, X)
    b = np.einsum("mwi,mw->mi", X, Y)
    # lstsq per window would cost m SVDs; the normal equations are tiny, and scaled per column (p, ω and 1
    # differ by orders of magnitude) they are well conditioned
    norm = np.sqrt(np.maximum(np.einsum("mii->mi", G), 1e-300))
    Gs = G / norm[:, :, None] / norm[:, None, :]
    return np.linalg.solve(Gs + 1e-12 * np.eye(X.shape[2]), (b / norm)[..., None])[..., 0] / norm


#: The local degrees of k the noise source ``measured_degree`` chooses among (module docstring, "The local
#: degree": none below the quadratic), and the held-out blocks per window of the choice; ``measured`` keeps 2.
DEGREES, DEGREE_FOLDS = (2, 3, 4), 5


@dataclass(frozen=True)
class DegreeChoice:
    """The local degree of k chosen by held-out blocks (:func:`choose_degree`).

    Attributes
    ----------
    degree : int
        The chosen degree: the lowest whose held-out SSE lies within one standard error of the least.
    scores : dict
        Degree -> mean held-out torque SSE per window, summed over the folds [N^2 m^2].
    se : dict
        Degree -> standard error of its paired per-window difference from the least [N^2 m^2].
    """

    degree: int
    scores: dict
    se: dict

    def describe(self) -> str:
        shown = ", ".join(f"{d}: {v:.4g}" for d, v in self.scores.items())
        return (f"degree {self.degree} chosen by held-out blocks inside each window, the lowest within one SE of "
                f"the best (held-out SSE per window by degree {shown})")


def choose_degree(p: np.ndarray, omega: np.ndarray, y: np.ndarray, dt: float, window_s: float,
                  degrees=DEGREES, folds: int = DEGREE_FOLDS, background_degree: int | None = None) -> DegreeChoice:
    """The local degree of k [-] whose fits best predict held-out blocks of their own windows (module docstring,
    "The local degree").

    Every window of :func:`torque_noise` is cut into ``folds + 2`` equal blocks; fold j leaves out block j + 1
    (never a window's first or last: the held-out block lies inside the fitted samples, interpolation), fits
    the rest with k a polynomial of each degree in ``degrees`` and B (and the local background), and predicts
    the block. Rule: the lowest degree whose mean held-out SSE per window lies within one standard error (of
    the paired per-window differences) of the least -- a higher degree only where the held-out blocks show it.
    """
    degrees = tuple(int(d) for d in degrees)
    if not degrees or min(degrees) < 0 or int(folds) != folds or folds < 1:
        raise ValueError(f"degrees must be integers >= 0 and folds an integer >= 1, got {degrees!r}, {folds!r}")
    P, W, Y, s, n_bg = _windows(np.asarray(p, dtype=float), np.asarray(omega, dtype=float),
                                np.asarray(y, dtype=float), dt, window_s, max(degrees) + 2, background_degree)
    width = P.shape[1]
    edges = np.linspace(0, width, int(folds) + 3).astype(int)
    if width - int(np.max(np.diff(edges))) <= max(degrees) + 2 + n_bg:
        raise ValueError(f"a {window_s:g} s window of {width} steps is too short for {folds} held-out blocks")
    per_window = {}
    for degree in sorted(degrees):
        X = _design(P, W, s, degree, n_bg)
        sse = np.zeros(P.shape[0])
        for j in range(int(folds)):
            held = np.zeros(width, dtype=bool)
            held[edges[j + 1]:edges[j + 2]] = True
            coef = _local_coef(X[:, ~held], Y[:, ~held])
            r = Y[:, held] - np.einsum("mwi,mi->mw", X[:, held], coef)
            sse += np.sum(r * r, axis=1)
        per_window[degree] = sse
    best = min(per_window, key=lambda d: per_window[d].mean())
    m = P.shape[0]
    se = {d: float(np.std(v - per_window[best], ddof=1) / np.sqrt(m)) if m > 1 else 0.0
          for d, v in per_window.items()}
    chosen = next(d for d in per_window if per_window[d].mean() - per_window[best].mean() <= se[d])
    return DegreeChoice(chosen, {d: float(v.mean()) for d, v in per_window.items()}, se)


#: The sources of the discrepancy principle's σ² (``position.profiles.regularization.noise``):
#: :meth:`~.problem.PositionProblem.operating_point_variance` and :func:`measured_variance`.
NOISE_SOURCES = ("operating_point", "measured", "measured_degree")
#: The one the impedance paradigm uses unless told otherwise: the noise measured without a model of how k varies,
#: so that the profile, not the noise model, decides whether k(t) moves (docs/methods/position.md).
DEFAULT_NOISE = "measured"
#: Perturbation correlation times per local fit, and the shortest window [s] (module docstring).
SWITCHES, MIN_WINDOW_S = 30, 0.5


def correlation_time(p: np.ndarray, dt: float) -> float:
    """The lag [s] at which the autocorrelation of ``p`` (mean removed) first falls below one half."""
    x = np.asarray(p, dtype=float) - float(np.mean(p))
    power = np.abs(np.fft.rfft(x, 2 * x.size)) ** 2  # zero-padded: the linear, not circular, autocorrelation
    acf = np.fft.irfft(power)[: x.size]
    if not acf[0] > 0:
        raise ValueError("the perturbation is constant: its correlation time is undefined")
    below = np.flatnonzero(acf < 0.5 * acf[0])
    return float((below[0] if below.size else x.size) * dt)


def window_for(p: np.ndarray, dt: float, switches: float = SWITCHES, min_window_s: float = MIN_WINDOW_S) -> float:
    """The local fits' window [s]: ``switches`` correlation times of the perturbation, at least ``min_window_s``."""
    return max(float(min_window_s), float(switches) * correlation_time(p, dt))


def measured_variance(problem, background: str = "held", degrees=(2,)) -> tuple[float, str]:
    """σ² [N^2 m^2] of a :class:`~.problem.PositionProblem` by :func:`torque_noise` on the window
    :func:`window_for` gives, and what it is (θ_op is not used). ``degrees``: the local degrees of k tried, the
    one :func:`choose_degree` picks used (one degree: that one, no choice made).

    ``background``: ``held`` -- the background's slow part the profile itself fits (the problem's
    :meth:`~.problem.PositionProblem.background`, chosen without this estimate) is taken out first and the
    local fits hold no background of their own; ``local`` -- each local fit holds an intercept and a slope
    (module docstring, "The background torque")."""
    y = problem.y
    choice = problem.background() if background == "held" else None
    if choice is not None:
        y = y - choice.offset
    window_s, bg = window_for(problem.p, problem.dt), None if background == "held" else 1
    degrees = tuple(degrees)
    local = (choose_degree(problem.p, problem.omega, y, problem.dt, window_s, degrees, background_degree=bg)
             if len(degrees) > 1 else None)
    noise = torque_noise(problem.p, problem.omega, y, problem.dt, window_s,
                         degree=degrees[0] if local is None else local.degree, background_degree=bg)
    what = noise.describe() if local is None else f"{noise.describe()}, {local.describe()}"
    if choice is not None:
        what += ", the profile's T0(t) taken out"
    return noise.variance, what


def check_noise(name: str | None) -> str:
    """``name`` (None: :data:`DEFAULT_NOISE`) if it is one of :data:`NOISE_SOURCES`; ValueError otherwise."""
    name = DEFAULT_NOISE if name is None else name
    if name not in NOISE_SOURCES:
        raise ValueError(f"position.profiles.regularization.noise must be one of {', '.join(NOISE_SOURCES)}, "
                         f"got {name!r}")
    return name
