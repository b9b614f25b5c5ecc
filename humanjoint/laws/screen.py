"""Screening the candidate library against the optimized k(t) (thesis Eq. 5.1), two methods.

* :class:`StepwiseScreen` -- bidirectional stepwise least squares by an
  information criterion (BIC by default): from the constant, add the term
  that lowers the criterion most, then remove any term whose removal lowers it,
  until no move helps or ``max_terms`` are in. The search runs on standardized
  columns with exact rank-one updates of the residual sum of squares; the kept
  terms are then fitted with statsmodels (``WLS``) in SI units, which gives the
  coefficients and their standard errors.
* :class:`LassoScreen` -- an L1-regularized fit (the lasso, by coordinate
  descent on the Gram matrix of the standardized columns, warm-started along
  a path of penalties); at each penalty the surviving terms are refitted by
  OLS, and the penalty whose survivors give the lowest criterion wins; the
  winners are fitted with statsmodels as above.

* :class:`ForwardPathScreen` -- forward stepwise least squares along the
  whole path (one term added at a time, the exact RSS drop), the size chosen
  by a size rule of :mod:`humanjoint.laws.base` (effective-sample-size BIC or
  blocked cross-validation), not by a cap.
* :class:`LassoPathScreen` -- the lasso's path of survivor sets, the size
  chosen by the same rules.

The criterion of a least-squares fit with ``p`` coefficients on ``n``
samples is ``n log(RSS/n) + c p`` with ``c = log n`` (BIC) or ``2`` (AIC),
statsmodels' ``bic``/``aic`` up to a constant. The samples of one trial are
strongly autocorrelated, so either criterion admits more terms than the data
really support; ``max_terms`` caps those two screens, and the closed-loop 3 % rule
(:mod:`humanjoint.laws.selectors`) makes the final cut. The path screens
replace the cap by a size rule that accounts for the autocorrelation.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numba import njit

from .base import PathScreen, Screen, as_weights, check_max_terms
from .library import Standardizer

CRITERIA = ("bic", "aic")


def _penalty(criterion: str, n: int) -> float:
    return float(np.log(n)) if criterion == "bic" else 2.0


def _set_common(screen: Screen, criterion: str, max_terms: int, keep_constant: bool) -> None:
    """Check and set the settings both screens share."""
    if criterion not in CRITERIA:
        raise ValueError(f"criterion {criterion!r}: choose one of {', '.join(CRITERIA)}")
    screen.criterion = criterion
    screen.max_terms = check_max_terms(max_terms)
    screen.keep_constant = bool(keep_constant)


def addition_gains(A: np.ndarray, b: np.ndarray, chosen: Sequence[int], col2: np.ndarray) -> np.ndarray:
    """The exact drop of the RSS of ``b`` on ``A[:, chosen]`` from adding each column, shape (m,).

    From the residual of the current fit and each column's part orthogonal to
    the chosen ones; ``col2`` holds the columns' squared norms. Columns already
    chosen, or (numerically) in their span, gain 0.
    """
    m = A.shape[1]
    if chosen:
        Q, _ = np.linalg.qr(A[:, list(chosen)])
        r = b - Q @ (Q.T @ b)
        QA = Q.T @ A
        proj = np.einsum("ij,ij->j", QA, QA)
    else:
        r, proj = b, np.zeros(m)
    denom = col2 - proj
    ok = denom > 1e-8 * np.maximum(col2, 1e-300)
    gain = np.where(ok, (A.T @ r) ** 2 / np.where(ok, denom, 1.0), 0.0)
    gain[list(chosen)] = 0.0
    return gain


class StepwiseScreen(Screen):
    """Bidirectional stepwise least squares by an information criterion.

    Parameters
    ----------
    criterion : {"bic", "aic"}
    max_terms : int or None
        Most terms kept, the constant included (None: no cap).
    keep_constant : bool
        The constant ``1`` is in from the start and never removed.
    """

    def __init__(self, criterion: str = "bic", max_terms: int | None = 12, keep_constant: bool = True) -> None:
        _set_common(self, criterion, max_terms, keep_constant)

    def fit(self, terms: Sequence[str], X: np.ndarray, y: np.ndarray, weights=None, segments=None) -> StepwiseScreen:
        terms = list(terms)
        X = np.asarray(X, dtype=float)
        y = np.asarray(y, dtype=float)
        n, m = X.shape
        w = as_weights(weights, n)
        sw = np.sqrt(w)
        A = Standardizer.fit(terms, X, w).transform(X) * sw[:, None]
        b = y * sw
        pen = _penalty(self.criterion, n)
        floor = 1e-14 * float(b @ b) + 1e-300  # an exact fit has RSS ~ 0: the criterion stops there
        col2 = np.einsum("ij,ij->j", A, A)

        def rss_of(cols: list[int]) -> float:
            if not cols:
                return float(b @ b)
            coef, *_ = np.linalg.lstsq(A[:, cols], b, rcond=None)
            r = b - A[:, cols] @ coef
            return float(r @ r)

        def crit(rss: float, p: int) -> float:
            return n * np.log(max(rss, floor) / n) + pen * p

        forced = [terms.index("1")] if self.keep_constant and "1" in terms else []
        chosen = list(forced)
        rss = rss_of(chosen)
        best = crit(rss, len(chosen))
        self.history_ = [{"step": 0, "move": "start", "term": "1" if forced else "", "n_terms": len(chosen),
                          "rss": rss, self.criterion: best}]
        while len(chosen) < min(self.max_terms or m, m):
            # forward: the exact RSS drop of adding each column, from the residual of the current fit
            gain = addition_gains(A, b, chosen, col2)
            j = int(np.argmax(gain))
            new_rss = rss_of([*chosen, j])
            new = crit(new_rss, len(chosen) + 1)
            if gain[j] <= 0 or not new < best:
                break
            chosen.append(j)
            rss, best = new_rss, new
            self.history_.append({"step": len(self.history_), "move": "add", "term": terms[j],
                                  "n_terms": len(chosen), "rss": rss, self.criterion: best})
            # backward: drop a term while that lowers the criterion
            while len(chosen) > len(forced) + 1:
                options = [(crit(rss_of([c for c in chosen if c != k]), len(chosen) - 1), k)
                           for k in chosen if k not in forced and k != j]
                if not options:
                    break
                value, k = min(options)
                if not value < best:
                    break
                chosen.remove(k)
                rss, best = rss_of(chosen), value
                self.history_.append({"step": len(self.history_), "move": "remove", "term": terms[k],
                                      "n_terms": len(chosen), "rss": rss, self.criterion: best})
        if not chosen:
            chosen = [int(np.argmax(col2))]
        return self._finish(terms, X, y, w, chosen)


class LassoScreen(Screen):
    """L1-regularized least squares along a penalty path, then OLS on the survivors.

    Parameters
    ----------
    criterion : {"bic", "aic"}
        Picks the penalty: the one whose survivors' OLS fit scores best.
    max_terms : int
        Survivor sets larger than this are not considered.
    n_alphas : int
        Penalties on the path, geometric from the smallest that keeps only the
        constant down to ``alpha_min_ratio`` times it.
    alpha_min_ratio : float
    keep_constant : bool
        The constant is always kept (and not penalized).
    """

    def __init__(self, criterion: str = "bic", max_terms: int | None = 12, n_alphas: int = 20,
                 alpha_min_ratio: float = 1e-3, keep_constant: bool = True) -> None:
        _set_common(self, criterion, max_terms, keep_constant)
        if not isinstance(n_alphas, int) or n_alphas < 2:
            raise ValueError(f"n_alphas must be an integer >= 2, got {n_alphas!r}")
        if not 0 < alpha_min_ratio < 1:
            raise ValueError(f"alpha_min_ratio must lie in (0, 1), got {alpha_min_ratio!r}")
        self.n_alphas = n_alphas
        self.alpha_min_ratio = alpha_min_ratio

    def fit(self, terms: Sequence[str], X: np.ndarray, y: np.ndarray, weights=None, segments=None) -> LassoScreen:
        terms = list(terms)
        X = np.asarray(X, dtype=float)
        y = np.asarray(y, dtype=float)
        n, m = X.shape
        w = as_weights(weights, n)
        sw = np.sqrt(w)
        pen = _penalty(self.criterion, n)
        const = terms.index("1") if "1" in terms else None
        # weighted centring removes the constant, which then needs no penalty
        Z = Standardizer.fit(terms, X, w).transform(X)
        ybar = float(w @ y / w.sum()) if const is not None else 0.0
        others = [j for j in range(m) if j != const]
        A = Z[:, others] * sw[:, None]
        b = (y - ybar) * sw
        alpha_max = float(np.max(np.abs(A.T @ b)) / n) if others else 0.0
        floor = 1e-14 * float(b @ b) + 1e-300
        self.history_ = []
        best = (np.inf, [const] if const is not None else [])
        gram = A.T @ A / n
        corr = A.T @ b / n
        beta = np.zeros(len(others))
        for alpha in alpha_max * np.geomspace(1.0, self.alpha_min_ratio, self.n_alphas):
            beta = _lasso_cd(gram, corr, alpha, beta.copy())
            survivors = [others[i] for i in np.flatnonzero(np.abs(beta) > 1e-12)]
            chosen = ([const] if const is not None and self.keep_constant else []) + survivors
            if not chosen or len(chosen) > (self.max_terms or m):
                continue
            coef, *_ = np.linalg.lstsq(Z[:, chosen] * sw[:, None], y * sw, rcond=None)
            r = y * sw - (Z[:, chosen] * sw[:, None]) @ coef
            value = n * np.log(max(float(r @ r), floor) / n) + pen * len(chosen)
            self.history_.append({"step": len(self.history_), "move": f"alpha={alpha:.4g}", "term": "",
                                  "n_terms": len(chosen), "rss": float(r @ r), self.criterion: value})
            if value < best[0]:
                best = (value, chosen)
        chosen = best[1] or [int(np.argmax(np.einsum("ij,ij->j", X, X)))]
        return self._finish(terms, X, y, w, chosen)


def forward_path(A: np.ndarray, b: np.ndarray, forced: Sequence[int], limit: int) -> list[list[int]]:
    """Forward selection: the supports after each addition of the column that lowers the RSS most (exact)."""
    chosen = list(forced)
    col2 = np.einsum("ij,ij->j", A, A)
    out = []
    while len(chosen) - len(forced) < limit:
        gain = addition_gains(A, b, chosen, col2)
        j = int(np.argmax(gain))
        if not gain[j] > 0:
            break
        chosen.append(j)
        out.append([c for c in chosen if c not in forced])
    return out


class ForwardPathScreen(PathScreen):
    """Forward stepwise least squares along the whole path; the size rule picks the support.

    Parameters
    ----------
    rule : {"cv", "bic_ess", "bic", "aic"}
        Size rule (:mod:`humanjoint.laws.base`): blocked cross-validation with
        the one-standard-error rule (default), or an information criterion.
    max_terms : int or None
        A cap applied after the size rule (:class:`humanjoint.laws.base.PathScreen`); None: none.
    keep_constant : bool
    """

    def path(self, A, b, const, limit):
        return forward_path(A, b, [const] if const is not None else [], limit)


class LassoPathScreen(PathScreen):
    """The survivor sets along a lasso path (as :class:`LassoScreen`); the size rule picks one.

    Parameters
    ----------
    rule, max_terms, keep_constant : as :class:`ForwardPathScreen`
    n_alphas : int
        Penalties on the path, geometric from the one that keeps only the constant.
    alpha_min_ratio : float
        Smallest penalty over the largest.
    """

    def __init__(self, rule: str = "cv", max_terms: int | None = None, keep_constant: bool = True,
                 n_alphas: int = 30, alpha_min_ratio: float = 1e-3) -> None:
        super().__init__(rule, max_terms, keep_constant)
        if not isinstance(n_alphas, int) or n_alphas < 2:
            raise ValueError(f"n_alphas must be an integer >= 2, got {n_alphas!r}")
        if not 0 < alpha_min_ratio < 1:
            raise ValueError(f"alpha_min_ratio must lie in (0, 1), got {alpha_min_ratio!r}")
        self.n_alphas, self.alpha_min_ratio = n_alphas, alpha_min_ratio

    def path(self, A, b, const, limit):
        n, m = A.shape
        others = [j for j in range(m) if j != const]
        bc = b - (A[:, const] * (A[:, const] @ b) / (A[:, const] @ A[:, const]) if const is not None else 0.0)
        Ao = A[:, others]
        gram, corr = Ao.T @ Ao / n, Ao.T @ bc / n
        alpha_max = float(np.max(np.abs(corr))) if others else 0.0
        beta = np.zeros(len(others))
        out = []
        for alpha in alpha_max * np.geomspace(1.0, self.alpha_min_ratio, self.n_alphas):
            beta = _lasso_cd(gram, corr, alpha, beta.copy())
            support = [others[i] for i in np.flatnonzero(np.abs(beta) > 1e-12)]
            if len(support) > limit:
                break
            out.append(support)
        return out


@njit(cache=True)
def _lasso_cd(gram, corr, alpha, beta, max_sweeps=2000, tol=1e-9):
    """Minimize ``0.5 b'G b - c'b + alpha |b|_1`` by cyclic coordinate descent (G: Gram matrix / n)."""
    m = beta.size
    grad = gram @ beta  # G b, kept up to date
    for _ in range(max_sweeps):
        biggest = 0.0
        for j in range(m):
            gjj = gram[j, j]
            if gjj <= 0.0:
                continue
            rho = corr[j] - grad[j] + gjj * beta[j]
            new = 0.0
            if rho > alpha:
                new = (rho - alpha) / gjj
            elif rho < -alpha:
                new = (rho + alpha) / gjj
            delta = new - beta[j]
            if delta != 0.0:
                for k in range(m):
                    grad[k] += gram[k, j] * delta
                beta[j] = new
                if abs(delta) > biggest:
                    biggest = abs(delta)
        if biggest < tol:
            break
    return beta
