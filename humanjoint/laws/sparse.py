"""Sparse regressors of PySINDy and SysIdentPy's FROLS as screens (thesis Eq. 5.1), behind the one interface.

Each is a :class:`humanjoint.laws.base.PathScreen`: it proposes supports of
growing size from the standardized library, and the shared size rule
(blocked cross-validation, or an effective-sample-size BIC) picks one, so
that no method is tuned by hand:

* :class:`STLSQScreen` -- PySINDy's sequentially thresholded least squares
  (``pysindy.STLSQ``), one support per threshold of a geometric grid;
* :class:`SR3Screen` -- PySINDy's sparse relaxed regularized regression with
  an L0 penalty (``pysindy.SR3``), the same grid (the L0 weight set so that its
  hard threshold equals the grid's threshold, ``lambda = t^2 / (2 nu)``);
* :class:`SSRScreen` -- PySINDy's stepwise sparse regression
  (``pysindy.SSR``): backward elimination of the smallest coefficient, each
  step of its history a support;
* :class:`FROLSScreen` -- SysIdentPy's forward regression orthogonal least
  squares: terms in the order of their error reduction ratio
  (``FROLS.error_reduction_ratio``), the first p for every p.

PySINDy's MIOSR needs the commercial Gurobi solver and is not offered.

The estimators run on the constant-free, centred columns (the constant is
kept and not penalized) reduced to an m-row system with the same
least-squares solutions (:func:`humanjoint.laws.base.reduced_system`), which
is exact for their objectives and makes them cost m instead of n rows.
"""

from __future__ import annotations

import warnings

import numpy as np

from .base import PathScreen, reduced_system


def _centred(A: np.ndarray, b: np.ndarray, const: int | None) -> tuple[list[int], np.ndarray, np.ndarray]:
    """Non-constant columns and the target with the constant's part projected out."""
    others = [j for j in range(A.shape[1]) if j != const]
    if const is not None:
        c = A[:, const]
        b = b - c * (c @ b) / (c @ c)
    return others, A[:, others], b


class _ThresholdPath(PathScreen):
    """Supports of an estimator fitted once per threshold of a geometric grid."""

    def __init__(self, rule: str = "cv", max_terms: int | None = None, keep_constant: bool = True,
                 n_thresholds: int = 30, threshold_min_ratio: float = 1e-3, max_iter: int = 20) -> None:
        super().__init__(rule, max_terms, keep_constant)
        if not isinstance(n_thresholds, int) or n_thresholds < 2:
            raise ValueError(f"n_thresholds must be an integer >= 2, got {n_thresholds!r}")
        if not 0 < threshold_min_ratio < 1:
            raise ValueError(f"threshold_min_ratio must lie in (0, 1), got {threshold_min_ratio!r}")
        self.n_thresholds, self.threshold_min_ratio, self.max_iter = n_thresholds, threshold_min_ratio, max_iter

    def estimator(self, threshold: float):  # pragma: no cover - abstract
        raise NotImplementedError

    def path(self, A, b, const, limit):
        others, Ao, bc = _centred(A, b, const)
        if not others:
            return []
        R, qb = reduced_system(Ao, bc)
        norms = np.einsum("ij,ij->j", Ao, Ao)
        # the largest coefficient a single column would get: above it every term is cut
        top = float(np.max(np.abs(Ao.T @ bc) / np.maximum(norms, 1e-300)))
        out = []
        for threshold in top * np.geomspace(1.0, self.threshold_min_ratio, self.n_thresholds):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # convergence chatter of the inner solvers
                coef = np.asarray(self.estimator(float(threshold)).fit(R, qb.reshape(-1, 1)).coef_).ravel()
            support = [others[i] for i in np.flatnonzero(np.abs(coef) > 1e-12)]
            out.append(support)
        return [s for s in out if len(s) <= limit]


class STLSQScreen(_ThresholdPath):
    """PySINDy's STLSQ along a threshold grid; the size rule picks the support.

    Parameters
    ----------
    rule : {"cv", "bic_ess", "bic", "aic"}
    max_terms : int or None
    keep_constant : bool
    n_thresholds : int
        Thresholds on the grid (geometric, from the largest single-column coefficient down).
    threshold_min_ratio : float
        Smallest threshold over the largest.
    max_iter : int
        STLSQ iterations per threshold.
    """

    def estimator(self, threshold):
        import pysindy as ps

        return ps.STLSQ(threshold=threshold, alpha=1e-9, max_iter=self.max_iter)


class SR3Screen(_ThresholdPath):
    """PySINDy's SR3 with an L0 penalty along the threshold grid; the size rule picks the support.

    Parameters as :class:`STLSQScreen`; ``nu`` is SR3's relaxation coefficient.
    """

    nu = 1.0

    def estimator(self, threshold):
        import pysindy as ps

        return ps.SR3(reg_weight_lam=threshold**2 / (2.0 * self.nu), regularizer="L0", relax_coeff_nu=self.nu,
                      max_iter=max(self.max_iter, 30))


class SSRScreen(PathScreen):
    """PySINDy's SSR (backward elimination of the smallest coefficient); every step is a support.

    Parameters
    ----------
    rule, max_terms, keep_constant : as :class:`STLSQScreen`
    """

    def path(self, A, b, const, limit):
        import pysindy as ps

        others, Ao, bc = _centred(A, b, const)
        if not others:
            return []
        R, qb = reduced_system(Ao, bc)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            fit = ps.SSR(alpha=1e-9, max_iter=len(others), criteria="coefficient_value").fit(R, qb.reshape(-1, 1))
        out = []
        for coef in fit.history_:
            support = [others[i] for i in np.flatnonzero(np.abs(np.asarray(coef).ravel()) > 1e-12)]
            if len(support) <= limit:
                out.append(support)
        return out


class FROLSScreen(PathScreen):
    """SysIdentPy's FROLS: terms by error reduction ratio, the first p of them for every p.

    Parameters
    ----------
    rule, max_terms, keep_constant : as :class:`STLSQScreen`
    """

    def path(self, A, b, const, limit):
        from sysidentpy.model_structure_selection import FROLS

        others, Ao, bc = _centred(A, b, const)
        if not others or limit < 1:
            return []
        R, qb = reduced_system(Ao, bc)
        frols = FROLS(order_selection=False, n_terms=min(limit, len(others)))
        frols.max_lag = 0  # a static regression: no lagged rows to skip
        _, piv, _ = frols.error_reduction_ratio(R, qb.reshape(-1, 1), min(limit, len(others)))
        order = [others[int(i)] for i in np.asarray(piv)[:limit]]
        return [order[:p] for p in range(1, len(order) + 1)]
