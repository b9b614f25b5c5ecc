"""Standard errors of least-squares estimates whose residuals are autocorrelated in time (config ``laws.se``).

Every estimate of the law stage is a least-squares fit on samples in time
order: the screen's coefficients on the optimized k(i) (Eq. 5.1), the law's
closed-loop refit and the controller constants freed with it (the stacked
errors of Eq. 2.1). Their covariance is the sandwich

    V = (J'J)^-1  S  (J'J)^-1,     S = Var(J' r)

with ``J`` the residual Jacobian (n x p; the design matrix of a linear fit)
and ``r`` the residual at the optimum. The methods of :data:`SE_METHODS`
differ in how they estimate the "meat" ``S`` from the one sample there is:

``iid``
    ``S = s^2 J'J`` with ``s^2 = SSE / (n - p)``: the residuals independent
    with one variance (the Gauss-Newton / OLS standard errors). A 50 Hz
    closed-loop residual is nothing like that: neighbouring samples are
    nearly the same number, and these standard errors are far too small.
``hac``
    Newey-West: ``S`` from the scores ``g_i = J_i r_i`` and their lagged
    cross products within each contiguous run of samples (a trial, or a
    stretch between filtered-out samples), weighted by the Bartlett kernel
    ``1 - l/(L+1)`` up to ``L`` lags (statsmodels'
    ``sandwich_covariance.cov_nw_panel``; runs never lag into one another).
    ``L`` is Andrews' (1991) AR(1) plug-in rule for the Bartlett kernel:
    ``L = 1.1447 (alpha T)^(1/3)``, ``alpha = sum_a 4 rho_a^2 s_a^4 / ((1 - rho_a)^6 (1 + rho_a)^2)
    / sum_a s_a^4 / (1 - rho_a)^4`` over the score columns ``a`` (``rho_a``,
    ``s_a^2`` their pooled lag-1 autocorrelation and innovation variance),
    ``T`` the mean run length, capped at the longest run less one. The
    estimate is then divided by ``1 - b + b^2/3``, ``b = (L + 1)/T``: the mean
    of the Bartlett estimator's fixed-b limit (Kiefer and Vogelsang 2005),
    which is below the truth because the scores of the fitted residual sum to
    zero over the sample; with a long bandwidth the shortfall is a tenth.
``block_bootstrap``
    A moving-block bootstrap of the scores over time: each run's scores cut
    into overlapping blocks of ``b`` samples, runs rebuilt from blocks drawn
    with replacement, ``S`` the variance of the resampled score sums. The
    block length is Politis and White's (2004) rule with the AR(1) plug-in
    ``b = (3/2)^(1/3) (2 rho / (1 - rho^2))^(2/3) T^(1/3)``, ``rho`` the pooled
    lag-1 autocorrelation of the residual. It is the linearized bootstrap (the
    fit is not repeated: one refit is hundreds of closed-loop simulations).

What each assumes, and their coverage measured on synthetic subjects, is in
docs/methods/standard-errors.md. All give NaN for a value that ended on a
bound (``active``) and for every value when the Jacobian is not finite or the
remaining columns are not identifiable (condition number above 1e10).
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

#: Condition number of J above which no standard error is given (the estimates are not identifiable).
MAX_CONDITION = 1e10


def segment_labels(masks) -> np.ndarray:
    """Run labels of stacked residuals: one per contiguous stretch of True in each mask, in order.

    ``masks``: per trial, the samples whose residual was stacked (a new run
    starts at every trial and after every gap the mask leaves).
    """
    labels, next_label = [], 0
    for mask in masks:
        m = np.asarray(mask, dtype=bool)
        starts = m & ~np.concatenate([[False], m[:-1]])
        run = np.cumsum(starts) - 1 + next_label
        labels.append(run[m])
        next_label += int(starts.sum())
    return np.concatenate(labels) if labels else np.zeros(0, dtype=np.int64)


def runs_of(segments: np.ndarray | None, n: int) -> list[tuple[int, int]]:
    """``(start, end)`` of each run of equal consecutive labels (one run when ``segments`` is None)."""
    if segments is None:
        return [(0, n)]
    seg = np.asarray(segments)
    if seg.shape != (n,):
        raise ValueError(f"segments: expected {n} run labels, got shape {seg.shape}")
    cuts = np.flatnonzero(seg[1:] != seg[:-1]) + 1
    edges = np.concatenate([[0], cuts, [n]])
    return [(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:])]


def pooled_ar1(x: np.ndarray, runs: list[tuple[int, int]]) -> tuple[float, float]:
    """Lag-1 autocorrelation ``rho`` and innovation variance of ``x`` (pairs within a run), rho in [0, 0.999]."""
    x = np.asarray(x, dtype=float)
    num = den = 0.0
    for a, b in runs:
        if b - a > 1:
            num += float(np.dot(x[a + 1:b], x[a:b - 1]))
            den += float(np.dot(x[a:b - 1], x[a:b - 1]))
    rho = float(np.clip(num / den, 0.0, 0.999)) if den > 0 else 0.0
    var = float(np.mean(x**2)) * (1.0 - rho**2)
    return rho, var


def andrews_bartlett_lags(scores: np.ndarray, runs: list[tuple[int, int]]) -> int:
    """Andrews' (1991) AR(1) plug-in bandwidth of the Bartlett kernel (module docstring), in whole lags."""
    num = den = 0.0
    for col in np.asarray(scores, dtype=float).T:
        rho, var = pooled_ar1(col - col.mean(), runs)
        num += 4 * rho**2 * var**2 / ((1 - rho) ** 6 * (1 + rho) ** 2)
        den += var**2 / (1 - rho) ** 4
    T = float(np.mean([b - a for a, b in runs]))
    alpha = num / den if den > 0 else 0.0
    longest = max(b - a for a, b in runs)
    from ..profiles.longrun import BARTLETT_CONSTANT  # one constant of the kernel for both long-run variances

    return int(min(max(longest - 1, 0), np.floor(BARTLETT_CONSTANT * (alpha * T) ** (1.0 / 3.0))))


def politis_white_block(residual: np.ndarray, runs: list[tuple[int, int]]) -> int:
    """Moving-block length by Politis and White's rule with the AR(1) plug-in (module docstring), >= 1."""
    rho, _ = pooled_ar1(np.asarray(residual, dtype=float) - np.mean(residual), runs)
    T = float(np.mean([b - a for a, b in runs]))
    longest = max(b - a for a, b in runs)
    b = 1.5 ** (1 / 3) * (2 * rho / (1 - rho**2)) ** (2 / 3) * T ** (1 / 3)
    return int(min(longest, max(1, np.ceil(b))))


class StandardErrors(ABC):
    """How ``S = Var(J' r)`` of the sandwich is estimated (module docstring); ``name`` is its registry name."""

    name = ""

    @abstractmethod
    def meat(self, jac: np.ndarray, residual: np.ndarray, runs: list[tuple[int, int]]) -> np.ndarray:
        """``S`` (p x p) from the Jacobian (n x p) and the residual (n,) at the optimum."""

    def covariance(self, jac: np.ndarray, residual: np.ndarray, segments: np.ndarray | None = None,
                   active: np.ndarray | None = None) -> np.ndarray:
        """The sandwich covariance of the estimates (units of the Jacobian's columns); NaN where not given."""
        jac = np.asarray(jac, dtype=float)
        residual = np.asarray(residual, dtype=float)
        n, p = jac.shape
        if residual.shape != (n,):
            raise ValueError(f"residual: expected {n} values for a {n} x {p} Jacobian, got shape {residual.shape}")
        out = np.full((p, p), np.nan)
        free = np.ones(p, dtype=bool) if active is None else ~np.asarray(active, dtype=bool)
        if n <= p or not free.any() or not (np.all(np.isfinite(jac)) and np.all(np.isfinite(residual))):
            return out
        J = jac[:, free]
        _, s, vt = np.linalg.svd(J, full_matrices=False)
        if s.size == 0 or s[-1] <= s[0] / MAX_CONDITION:
            return out  # not identifiable from these data
        bread = (vt.T / s**2) @ vt
        S = self.meat(J, residual, runs_of(segments, n))
        cov = bread @ S @ bread
        out[np.ix_(free, free)] = (cov + cov.T) / 2
        return out

    def standard_errors(self, jac, residual, segments=None, active=None) -> np.ndarray:
        """Square roots of the covariance's diagonal (NaN where not given)."""
        return np.sqrt(np.clip(np.diag(self.covariance(jac, residual, segments, active)), 0.0, None))

    def linear(self, X: np.ndarray, y: np.ndarray, coef: np.ndarray, weights: np.ndarray | None = None,
               segments: np.ndarray | None = None) -> np.ndarray:
        """Standard errors of a (weighted) linear least-squares fit ``y ~ X coef`` (the screen's, Eq. 5.1)."""
        X = np.asarray(X, dtype=float)
        w = np.ones(X.shape[0]) if weights is None else np.sqrt(np.asarray(weights, dtype=float))
        residual = (np.asarray(y, dtype=float) - X @ np.asarray(coef, dtype=float)) * w
        return self.standard_errors(X * w[:, None], residual, segments)


class IidErrors(StandardErrors):
    """Independent residuals of one variance: ``S = SSE / (n - p) J'J`` (the Gauss-Newton errors)."""

    name = "iid"

    def meat(self, jac, residual, runs):
        n, p = jac.shape
        return jac.T @ jac * float(residual @ residual) / (n - p)


class HacErrors(StandardErrors):
    """Newey-West (Bartlett kernel) within each run, Andrews' bandwidth (module docstring).

    Parameters
    ----------
    max_lags : int or None
        Lags of the kernel; None: Andrews' AR(1) plug-in rule on the scores.
    fixed_b : bool
        Divide by the fixed-b mean of the Bartlett estimator, ``1 - b + b^2/3`` with ``b = (L + 1)/T``.
    """

    name = "hac"

    def __init__(self, max_lags: int | None = None, fixed_b: bool = True) -> None:
        if max_lags is not None and (isinstance(max_lags, bool) or not isinstance(max_lags, int) or max_lags < 0):
            raise ValueError(f"hac: max_lags must be an integer >= 0 or unset, got {max_lags!r}")
        if not isinstance(fixed_b, bool):
            raise ValueError(f"hac: fixed_b must be true or false, got {fixed_b!r}")
        self.max_lags, self.fixed_b = max_lags, fixed_b
        #: the lags the last estimate used
        self.lags_ = None

    def meat(self, jac, residual, runs):
        from statsmodels.stats.sandwich_covariance import S_nw_panel, weights_bartlett

        scores = jac * residual[:, None]
        lags = andrews_bartlett_lags(scores, runs) if self.max_lags is None else int(self.max_lags)
        self.lags_ = lags
        n, p = jac.shape
        # S_nw_panel sums the scores' lagged products within each run (runs never lag into each other);
        # n / (n - p) is the small-sample factor statsmodels' cov_nw_panel applies with use_correction="hac"
        weights = [1.0, 0.0] if lags == 0 else weights_bartlett(lags)
        S = S_nw_panel(scores, weights, runs) * n / (n - p)
        if self.fixed_b and lags > 0:
            b = (lags + 1) / float(np.mean([e - a for a, e in runs]))
            S = S / max(1.0 - b + b**2 / 3.0, 1.0 / 3.0)  # the fixed-b mean falls to 1/3 at b = 1
        return S


class BlockBootstrapErrors(StandardErrors):
    """Moving-block bootstrap of the scores within each run, Politis and White's block (module docstring).

    Parameters
    ----------
    n_boot : int
        Bootstrap resamples.
    block : int or None
        Block length in samples; None: Politis and White's AR(1) rule on the residual.
    seed : int
        Seed of the resampling (results are reproducible).
    """

    name = "block_bootstrap"

    def __init__(self, n_boot: int = 400, block: int | None = None, seed: int = 0) -> None:
        if isinstance(n_boot, bool) or not isinstance(n_boot, int) or n_boot < 20:
            raise ValueError(f"block_bootstrap: n_boot must be an integer >= 20, got {n_boot!r}")
        if block is not None and (isinstance(block, bool) or not isinstance(block, int) or block < 1):
            raise ValueError(f"block_bootstrap: block must be an integer >= 1 or unset, got {block!r}")
        self.n_boot, self.block, self.seed = n_boot, block, int(seed)
        self.block_ = None

    def meat(self, jac, residual, runs):
        scores = jac * residual[:, None]
        b = politis_white_block(residual, runs) if self.block is None else int(self.block)
        self.block_ = b
        rng = np.random.default_rng(self.seed)
        n, p = jac.shape
        total = np.zeros((self.n_boot, p))
        for a, e in runs:
            length = e - a
            bl = min(b, length)
            # block sums of every start (a cumulative sum), blocks drawn until the run is rebuilt
            c = np.vstack([np.zeros((1, p)), np.cumsum(scores[a:e], axis=0)])
            sums = c[bl:] - c[:-bl]
            n_blocks = int(np.ceil(length / bl))
            picks = rng.integers(0, sums.shape[0], size=(self.n_boot, n_blocks))
            drawn = sums[picks].sum(axis=1)
            # n_blocks * bl >= length samples drawn: a sum's variance grows with its samples, so rescale
            total += drawn * np.sqrt(length / (n_blocks * bl))
        # the scores sum to ~0 at the optimum; the variance of the resampled sums about their mean is S
        return np.cov(total, rowvar=False).reshape(p, p) * n / (n - p)


def make_standard_errors(method: str | None = None, **settings) -> StandardErrors:
    """A standard-error method by name (None: :data:`humanjoint.laws.methods.SE_METHODS`' default)."""
    from .methods import SE_METHODS

    return SE_METHODS.create(method or SE_METHODS.default(), **settings)


def from_config(cfg) -> StandardErrors:
    """The method of config ``laws.se``: ``{method: NAME, NAME: {settings}}`` (a bare name is accepted)."""
    if cfg is None or isinstance(cfg, str):
        return make_standard_errors(cfg)
    cfg = dict(cfg)
    method = cfg.get("method")
    from .methods import SE_METHODS

    method = method or SE_METHODS.default()
    return make_standard_errors(method, **dict(cfg.get(method) or {}))
