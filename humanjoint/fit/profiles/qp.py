"""Dense convex QPs for the Gauss-Newton steps of the profile fits.

``min 1/2 d'Hd + g'd  s.t.  A d <= b`` with H dense positive definite and A
sparse (the difference rows of thesis Eqs. 4.4-4.9 and the bounds of Eq. 4.3).

:func:`active_set_qp` is a range-space active-set method: H is factorized once
(Cholesky); constraints enter and leave a working set W, and each working-set
solve needs only triangular solves for the rows new to W and a |W| x |W| dense
system. It suits the profile problem, where few rows are active compared
with the ~2000 rows there are. Its answer is checked against the KKT
conditions; if they do not hold it raises :class:`QPError` and the caller
shortens the step instead.
"""

from __future__ import annotations

import numpy as np
from scipy import sparse
from scipy.linalg import cho_factor, cho_solve


class QPError(RuntimeError):
    """The QP could not be solved (H not positive definite, or no KKT point found)."""


def stack_rows(n: int, lo=None, hi=None, C=None, cl=None, cu=None):
    """One-sided form ``A d <= b`` of ``lo <= d <= hi`` and ``cl <= C d <= cu``."""
    blocks, bounds = [], []
    eye = sparse.identity(n, format="csr")
    if hi is not None:
        finite = np.isfinite(hi)
        blocks.append(eye[finite])
        bounds.append(hi[finite])
    if lo is not None:
        finite = np.isfinite(lo)
        blocks.append(-eye[finite])
        bounds.append(-lo[finite])
    if C is not None and C.shape[0]:
        C = sparse.csr_matrix(C)
        blocks += [C, -C]
        bounds += [cu, -cl]
    if not blocks:
        return sparse.csr_matrix((0, n)), np.zeros(0)
    return sparse.vstack(blocks, format="csr"), np.concatenate(bounds)


def active_set_qp(H: np.ndarray, g: np.ndarray, A, b: np.ndarray, *, tol: float = 1e-10,
                  max_rounds: int = 40, max_add: int = 32, max_work: int = 400, factor=None, start=None):
    """Solve ``min 1/2 d'Hd + g'd s.t. A d <= b`` (A sparse, H positive definite).

    Primal-dual active-set rounds: solve the equality-constrained QP on the
    working set W, then drop every row of W with a negative multiplier and
    add every violated row, until W no longer changes (the KKT conditions
    then hold). ``start`` (row indices, e.g. the previous Gauss-Newton step's
    active rows) warm-starts W. If the rounds cycle, rows are changed one at a
    time, which terminates.

    Returns ``(d, lam, rounds)`` with the multipliers ``lam >= 0`` of all rows.
    Raises :class:`QPError` when H is not positive definite or no KKT point is
    reached.
    """
    if factor is None:
        try:
            factor = cho_factor(H, lower=True, check_finite=False)
        except np.linalg.LinAlgError as exc:
            raise QPError("QP Hessian is not positive definite") from exc
    A = sparse.csr_matrix(A)
    m = A.shape[0]
    d_u = -cho_solve(factor, g, check_finite=False)
    if m == 0:
        return d_u, np.zeros(0), 0
    scale = max(1.0, float(np.max(np.abs(b))))
    cache: dict[int, np.ndarray] = {}  # row -> H^-1 a_row

    def solve_on(work: list[int]):
        if not work:
            return d_u, np.zeros(0)
        missing = [j for j in work if j not in cache]
        if missing:
            cols = cho_solve(factor, A[missing].toarray().T, check_finite=False)
            for j, col in zip(missing, cols.T):
                cache[j] = col
        Z = np.column_stack([cache[j] for j in work])
        Aw = A[work]
        S = np.asarray(Aw @ Z)
        rhs = Aw @ d_u - b[work]
        # S is positive semi-definite; dependent rows in W (a bound and a
        # difference row over the same steps) make it singular, then take the
        # minimum-norm multipliers
        try:
            chol = cho_factor(S, lower=True, check_finite=False)
            pivots = np.abs(np.diag(chol[0]))
            # (max/min Cholesky pivot)^2 estimates the condition number of S
            if pivots.min() <= 1e-6 * pivots.max():
                raise np.linalg.LinAlgError
            lam_w = cho_solve(chol, rhs, check_finite=False)
        except np.linalg.LinAlgError:
            lam_w = np.linalg.lstsq(S, rhs, rcond=1e-12)[0]
        return d_u - Z @ lam_w, lam_w

    work = sorted(set(int(j) for j in (start if start is not None else [])))
    one_at_a_time = False
    seen: set[tuple[int, ...]] = set()
    for rounds in range(1, max_rounds + 1):
        d, lam_w = solve_on(work)
        viol = A @ d - b
        lam_tol = tol * max(1.0, float(np.max(np.abs(lam_w), initial=0.0)))
        negative = [j for j, lw in zip(work, lam_w) if lw < -lam_tol]
        in_w = set(work)
        violated = [int(j) for j in np.flatnonzero(viol > tol * scale) if j not in in_w]
        if not negative and not violated:
            if np.max(viol) > 1e3 * tol * scale:
                # dependent working rows with no common solution (e.g. three
                # box rows and the difference row over the same steps)
                raise QPError("active-set QP: the working set cannot be met together")
            lam = np.zeros(m)
            lam[work] = np.maximum(lam_w, 0.0)
            return d, lam, rounds
        key = tuple(work)
        if key in seen:
            one_at_a_time = True
        seen.add(key)
        if one_at_a_time:
            if negative:
                worst = work[int(np.argmin(lam_w))]
                work = [j for j in work if j != worst]
            else:
                worst = int(np.argmax(viol))
                work = sorted(work + [worst])
        else:
            # the most violated rows first, a bounded number per round: a step
            # far outside the rows is better shortened by the caller than solved
            violated.sort(key=lambda j: -viol[j])
            drop = set(negative)
            work = sorted([j for j in work if j not in drop] + violated[:max_add])
        if len(work) > max_work:
            raise QPError(f"active-set QP working set exceeds {max_work} rows; shorten the step")
    raise QPError(f"active-set QP reached no KKT point in {max_rounds} rounds")


def kkt_residuals(H, g, A, b, d, lam) -> dict[str, float]:
    """Stationarity, primal and dual feasibility, complementarity (for tests and checks)."""
    A = sparse.csr_matrix(A)
    slack = b - A @ d
    return {
        "stationarity": float(np.max(np.abs(H @ d + g + A.T @ lam), initial=0.0)),
        "primal": float(np.max(-slack, initial=0.0)),
        "dual": float(np.max(-lam, initial=0.0)),
        "complementarity": float(np.max(np.abs(lam * slack), initial=0.0)),
    }
