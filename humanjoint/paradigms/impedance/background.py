"""The background torque T0(t) of an imposed-position trial: a slow spline in time, its flexibility chosen by held-out prediction.

The torque model of docs/model.md ("Imposed-position trials") holds one T0
per trial. A trial whose contraction changes (a ramp of effort, fatigue, a
slow drift of the sensor) has a background torque that moves, and one
constant cannot follow it: what it misses lands in the residual, where the
discrepancy principle reads it as misfit the profile must take up -- k(t)
bends to follow a torque that is not stiffness, or the noise estimate
swells and k(t) comes out flat. The profile problem therefore holds

    T0(t) = T0_const + sum_j c_j N_j(t)

with N_j a cubic B-spline basis in time on uniform knots of spacing ``h``
[s] (docs/methods/position.md); ``h = inf`` is one constant, the model of
the constant fit. The c_j enter the torque linearly and unpenalized (a
ridge far below the data's keeps a coefficient defined where a window sees
little of its support), so a spline of spacing h can follow any background
that changes more slowly than about h, and nothing faster.

Choosing h (:func:`choose_knots`): held-out prediction of the torque on
interleaved stretches. The trial is cut into stretches of ``stretch_s``
(0.25 s), dealt round-robin into ``folds`` (4) folds; each fold is left out
in turn and predicted from a fit to the others. The fit is the noise
estimate's model made global (:mod:`.noise`): k a cubic spline in time on
knots of the noise window's length (k locally smooth, no model of why it
moves), one damping B, and the candidate T0 spline -- an ordinary least
squares, so the choice needs no smoothness weight and is the same whatever
regularization the profile uses. Among :data:`T0_KNOTS_S` the coarsest
spacing whose held-out SSE lies within one standard error of the best is
taken (the standard error of the paired per-stretch differences): a
background that is constant in truth keeps one constant unless the data
show otherwise, and a spline is added only where it predicts held-out
torque better by more than chance.

What T0 may take from k: a spline of spacing h also spans the slow part of
the perturbation (a binary sequence has power down to zero frequency; one
that switches every 140 ms puts 30-40 % of its variance within reach of a
1 s spline, one that switches every 10 ms about 1 %). That share ρ(h) of
the perturbation is then no longer evidence about k: k is estimated from the
faster rest alone, and where the joint's torque follows slow angle changes
with another slope than K (reflex, the response of a person to a slow
push) k's level shifts by ρ (1 - K_slow/K) / (1 - ρ) of K, at most
ρ/(1 - ρ) while that slow slope K_slow lies between 0 and 2K (on the five
stationary real ankle trials, +1 % to +3 % at ρ of 3-6 %, +2 % to +8 % at
5-15 %, +6 % to +23 % at 30-39 %). A candidate whose basis spans more than
:data:`SHARE_MAX` (2 %) of the perturbation's variance is therefore not
tried: making room for the background moves k's level by at most about 2 %,
well inside the 5 % by which a stationary trial's median k may differ from
its least-squares K beside the 1-2 % it already differs with T0 constant.
(With 5 % two of the five synthetic ankle trials of the default cohort took
4 s and 16 s knots and their k(t) RMS error rose by 3-4 %; with 2 % they
keep 32 s or one constant and the error is unchanged to 0.4 %.)

When it fails: a background that changes as fast as the stiffness's own
scale (faster than about a noise window) cannot be told from k(t) p by
time alone, and a background that follows the perturbation (a reflex, a
voluntary response to each step) is not slow: the first is split between
T0(t) and k(t), the second is left to k(t) and the residual.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: The knot spacings [s] the choice tries, coarsest first (inf: one constant, the constant fit's model).
T0_KNOTS_S = (math.inf, 32.0, 16.0, 8.0, 4.0, 2.0, 1.0)
#: Held-out stretch [s] and folds of the choice (module docstring); a stretch is shorter than the finest
#: spacing, so every coefficient keeps data on both sides of a gap.
STRETCH_S, FOLDS = 0.25, 4
#: The largest share of the perturbation's variance a T0 spline may span (module docstring, "What T0 may
#: take from k"): a spacing whose basis spans more is not tried.
SHARE_MAX = 0.02
#: Ridge on the spline coefficients, relative to the mean diagonal of their normal matrix: keeps a
#: coefficient defined where a window sees little of its support, far below what the data decide.
RIDGE = 1e-9


def spline_basis(n: int, dt: float, knot_s: float):
    """The cubic B-spline basis of T0(t) on ``n`` steps of ``dt`` [s], uniform knots of spacing ``knot_s`` [s].

    Returns a sparse CSR matrix (n, q): ``q = m + 3`` for ``m = max(1, round(duration / knot_s))``
    knot intervals, one column of ones for ``knot_s = inf``. Its rows sum to one (a constant is in its span).
    """
    from scipy import sparse
    from scipy.interpolate import BSpline

    if not (knot_s > 0):
        raise ValueError(f"the T0 knot spacing must be > 0 s (inf: constant), got {knot_s!r}")
    if n < 1:
        raise ValueError("the T0 basis needs at least one step")
    duration = max((n - 1) * dt, dt)
    if math.isinf(knot_s):
        return sparse.csr_matrix(np.ones((n, 1)))
    m = max(1, int(round(duration / knot_s)))
    breaks = np.linspace(0.0, duration, m + 1)
    knots = np.r_[[0.0] * 3, breaks, [duration] * 3]
    t = np.clip(np.arange(n) * dt, 0.0, duration)
    return BSpline.design_matrix(t, knots, 3).tocsr()


def knot_intervals(n: int, dt: float, knot_s: float) -> int:
    """How many knot intervals :func:`spline_basis` puts on the trial (0 for one constant)."""
    return 0 if math.isinf(knot_s) else max(1, int(round(max((n - 1) * dt, dt) / knot_s)))


def ridge(gram: np.ndarray) -> np.ndarray:
    """:data:`RIDGE` times the mean diagonal of ``gram``, as a diagonal matrix to add to it."""
    q = gram.shape[0]
    return RIDGE * (float(np.trace(gram)) / max(q, 1) or 1.0) * np.eye(q)


@dataclass(frozen=True)
class BackgroundChoice:
    """The chosen T0 flexibility of one trial and what the choice saw.

    Attributes
    ----------
    knot_s : float
        The chosen knot spacing [s] (inf: one constant).
    candidates : tuple of float
        The spacings tried [s].
    excluded : tuple of float
        The spacings not tried: their basis spans more than :data:`SHARE_MAX` of the perturbation [s].
    held_out_sse : tuple of float
        Held-out torque SSE of each [N^2 m^2].
    se : float
        Standard error of the best candidate's held-out SSE difference [N^2 m^2] (the one-SE rule's margin).
    offset : ndarray (N,)
        T0(t) - T0_const of the chosen spline fitted on all steps [N m] (zero for one constant: the constant
        fit's T0 stands).
    k_knot_s : float
        The k spline's knot spacing of the choice's fits [s].
    """

    knot_s: float
    candidates: tuple
    excluded: tuple
    held_out_sse: tuple
    se: float
    offset: np.ndarray
    k_knot_s: float

    def describe(self) -> str:
        h = "constant" if math.isinf(self.knot_s) else f"a cubic spline with knots every {self.knot_s:g} s"
        out = (f"T0(t) {h}, by held-out prediction ({FOLDS} folds of {STRETCH_S:g} s stretches, k a spline with "
               f"knots every {self.k_knot_s:.3g} s; the coarsest within one SE of the best)")
        if self.excluded:
            out += (f"; knots every {', '.join(f'{h:g}' for h in self.excluded)} s not tried (they span more than "
                    f"{100 * SHARE_MAX:g} % of the perturbation)")
        return out


def _design(Pk, omega, T):
    """The choice's design ``[p N_k, ω, T]`` from the k columns ``Pk`` and the candidate's basis ``T``."""
    from scipy import sparse

    return sparse.hstack([Pk, sparse.csr_matrix(omega[:, None]), T], format="csr"), T


def perturbation_share(p: np.ndarray, basis) -> float:
    """ρ: the share of the variance of ``p`` (mean removed) that the span of ``basis`` (holding a constant) holds."""
    x = np.asarray(p, dtype=float) - float(np.mean(p))
    total = float(x @ x)
    if basis.shape[1] <= 1 or not total > 0:
        return 0.0
    G = (basis.T @ basis).toarray()
    coef = np.linalg.solve(G + ridge(G), basis.T @ x)
    slow = basis @ coef
    return float(slow @ slow) / total


def choose_knots(p: np.ndarray, omega: np.ndarray, y: np.ndarray, dt: float, k_knot_s: float,
                 candidates=T0_KNOTS_S, stretch_s: float = STRETCH_S, folds: int = FOLDS,
                 share_max: float = SHARE_MAX) -> BackgroundChoice:
    """T0(t)'s knot spacing by held-out prediction (module docstring).

    Parameters
    ----------
    p, omega, y : ndarray (N,)
        Perturbation [rad], ω [rad/s], torque less the held parts (``D - I α - T0_const - reflex``) [N m].
    dt : float
        Analysis step [s].
    k_knot_s : float
        Knot spacing of k's spline in the choice's fits [s] (the noise window: k locally smooth on it).
    candidates : sequence of float
        Spacings to try [s]; spacings that give the same number of knot intervals on this trial are tried once,
        and those whose basis spans more than ``share_max`` of the perturbation's variance not at all
        (:func:`perturbation_share`; one constant is always tried).

    Raises
    ------
    ValueError
        If the arrays differ in length or are not finite, or the trial holds fewer than two stretches per fold.
    """
    p, omega, y = (np.asarray(a, dtype=float) for a in (p, omega, y))
    n = p.size
    if not (p.shape == omega.shape == y.shape and p.ndim == 1):
        raise ValueError(f"p, omega and y must be vectors of one length, got {p.shape}, {omega.shape}, {y.shape}")
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(omega)) and np.all(np.isfinite(y))):
        raise ValueError("the T0 choice needs finite p, omega and y")
    width = max(1, int(round(stretch_s / dt)))
    stretch = np.arange(n) // width
    n_stretch = int(stretch[-1]) + 1
    if n_stretch < 2 * folds:
        raise ValueError(f"the T0 choice needs at least {2 * folds} stretches of {stretch_s:g} s; the trial holds "
                         f"{n_stretch}")
    fold = stretch % folds
    bases = {}  # each spacing's basis built once: the share, the held-out fits and the final fit all ask

    def basis(h):
        if h not in bases:
            bases[h] = spline_basis(n, dt, h)
        return bases[h]

    seen, tried, excluded = set(), [], []
    for h in sorted(candidates, reverse=True):
        m = knot_intervals(n, dt, h)
        if m in seen:
            continue
        seen.add(m)
        if m and perturbation_share(p, basis(h)) > share_max:
            excluded.append(float(h))
        else:
            tried.append(float(h))
    if not tried:
        tried = [math.inf]
    from scipy import sparse

    Pk = sparse.diags(p) @ spline_basis(n, dt, k_knot_s)  # k's columns, the same in every candidate's design
    from .compiled import fold_grams, fold_residuals

    fold_rows = [np.flatnonzero(fold == f) for f in range(folds)]
    per_stretch = []
    for h in tried:
        X, _ = _design(Pk, omega, basis(h))
        # X'X and X'y over all rows and over each fold's in one pass, and each fold's residual: the sums of
        # scipy.sparse's products, in the same order (.compiled), without copying each fold's rows
        grams, moments = fold_grams(X.indptr, X.indices, X.data, X.shape[1], y, fold, folds)
        G, b = grams[0], moments[0]
        sse = np.zeros(n_stretch)
        for f in range(folds):
            Gt = G - grams[f + 1]
            coef = np.linalg.solve(Gt + ridge(Gt), b - moments[f + 1])
            r = fold_residuals(X.indptr, X.indices, X.data, fold_rows[f], y, coef)
            sse += np.bincount(stretch[fold_rows[f]], weights=r * r, minlength=n_stretch)
        per_stretch.append(sse)
    totals = np.array([s.sum() for s in per_stretch])
    best = int(np.argmin(totals))
    diffs = [s - per_stretch[best] for s in per_stretch]
    se_best = 0.0
    chosen = best
    for i in range(len(tried)):  # coarsest first
        d = diffs[i]
        se = float(np.sqrt(n_stretch) * np.std(d, ddof=1)) if i != best else 0.0
        if totals[i] <= totals[best] + se:
            chosen, se_best = i, se
            break
    if math.isinf(tried[chosen]):
        offset = np.zeros(n)  # one constant: the constant fit's T0, already out of y
    else:
        X, T = _design(Pk, omega, basis(tried[chosen]))
        G = (X.T @ X).toarray()
        coef = np.linalg.solve(G + ridge(G), X.T @ y)
        offset = T @ coef[-T.shape[1]:]
    return BackgroundChoice(tried[chosen], tuple(tried), tuple(excluded), tuple(float(v) for v in totals), se_best,
                            np.asarray(offset), float(k_knot_s))


def constant_fit_background(X: np.ndarray, y: np.ndarray, coef: np.ndarray, trials, per_trial: int,
                            i_col: int) -> tuple[np.ndarray, list]:
    """The constant fit's design with each trial's T0 made T0(t), the knots chosen as the profile's (:func:`choose_knots`).

    Why: the constant fit holds one T0 per trial, and a trial whose background moves (a contraction ramp) leaves
    the drift in its residual, where the fast columns take up the part of it they can -- on the synthetic ramp
    A4 (T0 0 -> 12 N m, k = 25 + 7 T0) the inertia came out 8 % high, and the profile, which holds I, put the
    difference into k as a constant bias of 1.2 N m/rad, twice its band. With T0(t) the inertia is the truth's
    to 1 %.

    Parameters
    ----------
    X, y : the constant fit's design (trial blocks of ``per_trial`` columns ``K B T0 [reflex gains]``, then I in
        column ``i_col``) and torque [N m], the trials' rows in order.
    coef : its solution with one T0 per trial: the held parts of each trial's torque in the knot choice.
    trials : the trials, in the design's order.

    Returns
    -------
    (X, knots): the design with, per trial whose choice is a spline, that spline's columns after I (centred on
    the trial's rows, so the trial's T0 column stays its mean background; zero on other trials' rows), and the
    knot spacing per trial [s] (inf: one constant, no column added).
    """
    from .constants import perturbation
    from .noise import window_for

    blocks, knots, row = [], [], 0
    for j, trial in enumerate(trials):
        rows = slice(row, row + trial.n)
        row += trial.n
        c = coef[per_trial * j: per_trial * (j + 1)]
        # y less the held parts: I α, the constant T0 and the reflex torque (columns 3.. of the trial's block)
        held = X[rows, i_col] * coef[i_col] + c[2] + X[rows, per_trial * j + 3: per_trial * (j + 1)] @ c[3:]
        p, omega = perturbation(trial), np.asarray(trial.omega, dtype=float)
        choice = choose_knots(p, omega, y[rows] - held, trial.dt, window_for(p, trial.dt))
        knots.append(choice.knot_s)
        if math.isinf(choice.knot_s):
            continue
        F = spline_basis(trial.n, trial.dt, choice.knot_s).toarray()[:, 1:]  # the constant is the T0 column
        col = np.zeros((X.shape[0], F.shape[1]))
        col[rows] = F - F.mean(axis=0)
        blocks.append(col)
    return (np.column_stack([X, *blocks]) if blocks else X), knots
