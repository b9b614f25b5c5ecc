"""The contract every term-selection (screening) method shares (thesis Eq. 5.1).

A screen fits the optimized stiffness ``k(i)`` on candidate terms of the
signals one step earlier and keeps some of them. Every method is used the
same way, so that one is swapped for another by config (``laws.screen.method``,
:data:`humanjoint.laws.methods.SCREENS`)::

    screen = make_screen("stepwise", criterion="bic").fit(terms, X, y, weights)
    screen.terms_, screen.coef_, screen.stderr_

Fitted state lives in attributes ending in ``_`` (after :meth:`Screen.fit`):

``terms_`` : list of str
    Terms kept, in library order.
``coef_`` : ndarray
    Their least-squares coefficients in SI units (k in N m/rad).
``stderr_`` : ndarray
    Their standard errors from the final (weighted) OLS fit with statsmodels,
    SI units. They assume independent residuals; k(i) of neighbouring steps
    are not independent, so read them as lower bounds.
``result_`` : statsmodels RegressionResults
    The final OLS/WLS fit on the kept terms (SI columns).
``history_`` : list of dict
    One entry per step of the search (what was added or removed, criterion).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence

import numpy as np


class Screen(ABC):
    """Common contract of the selection methods; ``fit`` returns self."""

    @abstractmethod
    def fit(self, terms: Sequence[str], X: np.ndarray, y: np.ndarray, weights: np.ndarray | None = None) -> Screen:
        """Select terms.

        Parameters
        ----------
        terms : sequence of str
            Candidate term names (one per column of ``X``), aliases removed
            (:func:`humanjoint.laws.library.drop_aliases`).
        X : ndarray, shape (n, len(terms))
            Term values in SI units.
        y : ndarray, shape (n,)
            Optimized stiffness k(i) [N m/rad].
        weights : ndarray, shape (n,), optional
            Sample weights (WLS); all ones when omitted.
        """

    def _finish(self, terms: Sequence[str], X: np.ndarray, y: np.ndarray, w: np.ndarray, chosen: Sequence[int]):
        """Final statsmodels fit on the chosen columns (SI units) and the fitted attributes."""
        import statsmodels.api as sm  # here, not at import: the jobs that only read laws do not pay for it

        chosen = sorted(int(j) for j in chosen)
        result = sm.WLS(y, X[:, chosen], weights=w).fit()
        self.terms_ = [terms[j] for j in chosen]
        self.coef_ = np.asarray(result.params, dtype=float)
        self.stderr_ = np.asarray(result.bse, dtype=float)
        self.result_ = result
        return self

    def summary(self) -> list[dict]:
        """Rows ``term coefficient stderr`` of the screened law (SI units)."""
        return [{"term": t, "coefficient": float(c), "stderr": float(s)}
                for t, c, s in zip(self.terms_, self.coef_, self.stderr_)]


def as_weights(weights, n: int) -> np.ndarray:
    w = np.ones(n) if weights is None else np.asarray(weights, dtype=float)
    if w.shape != (n,) or not np.all(np.isfinite(w)) or np.any(w < 0) or not w.sum() > 0:
        raise ValueError(f"weights must be {n} finite non-negative numbers, not all zero")
    return w * (n / w.sum())  # mean 1: the criterion counts samples as n
