"""The impedance's window solve: banded Cholesky with the damping eliminated (Woodbury), and its ``H^-1``.

One window's penalized least squares in ``x = (k, B, c)``::

    min  |y - p k - ω B_j - F c|^2 + λ |L k|^2,   L the first difference (reaching back to the held k before it)

with ``F c`` the background torque's slow spline (:mod:`.background`; absent
when T0 is held), has the normal matrix ``H = [A C; C' S]``: ``A = diag(p^2)
+ λ L'L`` banded, ``C`` one entry ``p ω`` per step in its interval's column
and the (sparse) ``p F``, ``S`` small (diagonal in B, banded in c, their
coupling one row per interval). Eliminating k by one banded Cholesky
factorization of A (LAPACK ``pbtrf``/``pbtrs``) with the M interval and q
spline columns as extra right-hand sides leaves the (M + q) square Schur complement ``G = S - C'Z``, ``Z = A^-1 C``: O(N (M + q)) work
for N steps, M intervals and q spline coefficients, where a dense Hessian of a 2-minute trial at
200 Hz (24 000 k values) would need 4.6 GB. The same pieces give
``H^-1 = [A^-1 + Z G^-1 Z', -Z G^-1; -G^-1 Z', G^-1]`` (:class:`BandedInverse`),
which the shared QP works on, and its k diagonal (:func:`band_variance`):
the banded inverse's (Takahashi's recursion on the Cholesky factor) plus the
damping coupling's rank-M correction.
"""

from __future__ import annotations

import numpy as np

from ...profiles.linear import WindowSolve
from ...profiles.qp import HInverse


def difference_band(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Diagonals 0, 1, 2 of ``L'L`` for the first-difference operator L on n points (the third is zero)."""
    d0 = np.full(n, 2.0)
    d1 = np.full(max(n - 1, 0), -1.0)
    d2 = np.zeros(max(n - 2, 0))
    if n >= 2:
        d0[[0, -1]] = 1.0
    else:
        d0[:] = 0.0
    return d0, d1, d2


def banded_inverse_diagonal(cb: np.ndarray) -> np.ndarray:
    """``diag(A^-1)`` from the upper banded Cholesky factor of A (bandwidth 2), Takahashi's recursion."""
    from .compiled import takahashi_diagonal

    u0 = np.ascontiguousarray(cb[2], dtype=float)
    u1 = np.concatenate([cb[1, 1:], [0.0]]).astype(float)   # U[i, i+1]
    u2 = np.concatenate([cb[0, 2:], [0.0, 0.0]]).astype(float)  # U[i, i+2]
    return takahashi_diagonal(u0, u1[: u0.size], u2[: u0.size])  # the recursion compiled (.compiled)


class BandedInverse(HInverse):
    """``H^-1`` of a window from A's banded Cholesky factor ``cb`` and, with damping, ``Z = A^-1 C`` and ``G``."""

    def __init__(self, cb: np.ndarray, Z: np.ndarray | None = None, G: np.ndarray | None = None):
        self.cb, self.Z, self.G = cb, Z, G
        self.nk = cb.shape[1]
        self.m = 0 if Z is None else Z.shape[1]
        self.n = self.nk + self.m
        self._G = None  # G's Cholesky factor, made at the first solve: the λ search's windows never ask

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        from scipy.linalg import cho_factor, cho_solve, cho_solve_banded
        from scipy.linalg.lapack import dpbtrs, dpotrs

        # the LAPACK calls cho_solve_banded and cho_solve make (check_finite=False), made directly: the QP asks
        # ~1500 times per interval profile, and their wrappers cost more than these small solves; the wrappers
        # where a call is not of that kind (empty, not float64) or fails, to give their answer or error
        u = rhs[: self.nk]
        Au, info = (dpbtrs(self.cb, u, lower=0) if u.size and u.dtype == np.float64 and self.cb.dtype == np.float64
                    else (None, -1))
        if info != 0:
            Au = cho_solve_banded((self.cb, False), u, check_finite=False)
        if not self.m:
            return Au
        if self._G is None:
            self._G = cho_factor(self.G, lower=True, check_finite=False)
        b = self.Z.T @ u - rhs[self.nk:]
        t, info = dpotrs(self._G[0], b, lower=1) if b.size and b.dtype == np.float64 else (None, -1)
        if info != 0:
            t = cho_solve(self._G, b, check_finite=False)
        return np.concatenate([Au + self.Z @ t, -t], axis=0)


def band_variance(cb: np.ndarray, Z: np.ndarray | None, G: np.ndarray | None) -> np.ndarray:
    """``diag((H^-1)_kk)``: the banded inverse plus the B coupling (Woodbury)."""
    var = banded_inverse_diagonal(cb)
    if Z is not None and Z.size:
        from scipy.linalg import solve

        W = solve(G, Z.T, assume_a="pos")  # G^-1 Z'
        var = var + np.einsum("ij,ji->i", Z, W)
    return np.maximum(var, 0.0)


def solve_window(p: np.ndarray, omega: np.ndarray, y: np.ndarray, lam: float, groups: np.ndarray | None,
                 prev: float | None = None, basis=None) -> WindowSolve:
    """The unconstrained minimizer of one window's penalized least squares (module docstring).

    Parameters
    ----------
    p, omega, y : ndarray (n,)
        Perturbation [rad], angular velocity [rad/s], torque less the held parts [N m].
    lam : float
        Smoothness weight λ [N^2 m^2 / (N m/rad)^2].
    groups : ndarray of int (n,) or None
        The interval of each step (B_j), 0..M-1; None: B held (already in ``y``).
    prev : float, optional
        The held k value before the window: the penalty's difference ``k[0] - k[-1]`` spans the window's start.
    basis : sparse matrix (n, q), optional
        The background torque's basis (:func:`.background.spline_basis`): its q coefficients c, unpenalized
        but for :func:`.background.ridge`, join the eliminated unknowns beside B; ``y - F c`` is then fitted
        and the solve's ``free`` holds c (``offset_of(c) = F c`` [N m]).
    """
    from scipy.linalg import cho_solve_banded, cholesky_banded
    from scipy.sparse import bmat, csc_matrix, csr_matrix, diags

    n = p.size
    d0, d1, d2 = difference_band(n)
    ab = np.zeros((3, n))
    ab[2] = p * p + lam * d0
    ab[1, 1:] = lam * d1
    ab[0, 2:] = lam * d2
    rhs_k = p * y
    if prev is not None:
        # λ (k0 - k[-1])^2: A[0, 0] += λ, b[0] += λ k[-1]
        ab[2, 0] += lam
        rhs_k = rhs_k.copy()
        rhs_k[0] += lam * prev
    # a step with no perturbation and no penalty would leave A singular; a ridge far below the data's keeps it defined
    ab[2] += 1e-12 * (float(np.mean(p * p)) or 1.0)
    cb = cholesky_banded(ab, lower=False)

    def hessian_k():
        return diags([ab[2], ab[1, 1:], ab[0, 2:]], [0, 1, 2], shape=(n, n), format="csc")

    if groups is None and basis is None:
        k = cho_solve_banded((cb, False), rhs_k)
        return WindowSolve(k, np.zeros(0), BandedInverse(cb), lambda: _symmetric(hessian_k()),
                           lambda: band_variance(cb, None, None))
    # the eliminated unknowns e = (B_0..B_{M-1}, c_0..c_{q-1}): H = [A C; C' S]
    m = 0 if groups is None else int(groups.max()) + 1
    F = None if basis is None else csr_matrix(basis)
    q = 0 if F is None else F.shape[1]
    pw = p * omega
    pF = None if F is None else csr_matrix(diags(p) @ F)
    starts = np.flatnonzero(np.concatenate(([True], groups[1:] != groups[:-1]))) if m else None
    S = np.zeros((m + q, m + q))
    b_e = np.zeros(m + q)
    if m:
        S[:m, :m] = np.diag(np.bincount(groups, weights=omega * omega, minlength=m))
        b_e[:m] = np.bincount(groups, weights=omega * y, minlength=m)
    if q:
        from .background import ridge

        FtF = (F.T @ F).toarray()
        S[m:, m:] = FtF + ridge(FtF)
        b_e[m:] = F.T @ y
        if m:
            wF = (diags(omega) @ F).toarray()
            S[:m, m:] = np.add.reduceat(wF, starts, axis=0)
            S[m:, :m] = S[:m, m:].T
    # the right-hand sides [rhs_k, C] written straight into one Fortran array, which the solve overwrites:
    # C's B columns hold one entry p ω per step (in its interval's column), its spline columns p F
    R = np.zeros((n, 1 + m + q), order="F")
    R[:, 0] = rhs_k
    if m:
        R[np.arange(n), 1 + groups] = pw
    if q:
        R[:, 1 + m:] = pF.toarray()
    sol = _solve_many(ab, cb, R)
    z, Z = sol[:, 0], sol[:, 1:]
    # C'Z and C'z: the B columns have one entry per row over contiguous intervals (a sum per interval), F's are sparse
    CtZ = np.zeros((m + q, m + q))
    Ctz = np.zeros(m + q)
    if m:
        CtZ[:m] = np.add.reduceat(pw[:, None] * Z, starts, axis=0)
        Ctz[:m] = np.bincount(groups, weights=pw * z, minlength=m)
    if q:
        CtZ[m:] = pF.T @ Z
        Ctz[m:] = pF.T @ z
    G = S - CtZ
    G = 0.5 * (G + G.T)
    r_e = b_e - Ctz
    e = _solve_pos(G, r_e) if m + q else np.zeros(0)
    k = z - Z @ e

    def hessian():
        blocks = []
        if m:
            blocks.append(csc_matrix((pw, (np.arange(n), groups)), shape=(n, m)))
        if q:
            blocks.append(pF.tocsc())
        from scipy.sparse import hstack

        coupling = hstack(blocks, format="csc")
        return _symmetric(bmat([[hessian_k(), coupling], [None, csc_matrix(np.triu(S))]], format="csc"))

    return WindowSolve(k, e[:m], BandedInverse(cb, Z, G), hessian, lambda: band_variance(cb, Z, G),
                       free=e[m:], offset_of=(lambda c: F @ c) if q else None)


def _solve_pos(G: np.ndarray, r: np.ndarray) -> np.ndarray:
    """``scipy.linalg.solve(G, r, assume_a="pos")``, to the bit; a small G (an interval window's one to three
    dampings, 2550 of them in an interval profile's λ search) directly as that solves it -- one damping by a
    division, a few by LAPACK's ``posv`` -- since its checks cost ten times the solve; without its warning of an
    ill-conditioned G of two or more."""
    from scipy.linalg import solve

    if G.shape[0] == 1 and G.shape[1] == 1 and r.shape == (1,):
        g = G[0, 0]
        if g != 0.0 and np.isfinite(g) and np.isfinite(r[0]):
            return r / g
    elif 2 <= G.shape[0] <= 8 and np.isfinite(G).all() and np.isfinite(r).all():
        from scipy.linalg.lapack import dposv

        _, x, info = dposv(G, r, lower=0)
        if info == 0:
            return x
    return solve(G, r, assume_a="pos")  # a large G, or the error a zero, non-finite or indefinite G raises


def _solve_many(ab: np.ndarray, cb: np.ndarray, R: np.ndarray) -> np.ndarray:
    """``A^-1 R`` for the many right-hand sides of :func:`solve_window`.

    A is tridiagonal (the first difference's L'L has no third diagonal), so
    LAPACK's tridiagonal ``pttrf`` factors it and ``pttrs``'s recurrences solve
    it, about three times faster than the bandwidth-2 ``pbtrs`` with 150
    right-hand sides (the same result to ~1e-14 relative); ``pbtrs`` on the
    Cholesky factor otherwise. ``R`` (Fortran order) is overwritten: the
    recurrences run in :func:`.compiled.pttrs_rows`, which gives
    ``pttrs``'s bits in a third of its time.
    """
    if ab[0].any():
        from scipy.linalg import cho_solve_banded

        return cho_solve_banded((cb, False), R, check_finite=False)
    from scipy.linalg.lapack import dpttrf, dpttrs

    d, e, info = dpttrf(ab[2], ab[1, 1:])
    if info != 0:  # cholesky_banded accepted A, so this is round-off at the edge of definiteness: the safe path
        from scipy.linalg import cho_solve_banded

        return cho_solve_banded((cb, False), R, check_finite=False)
    if R.shape[0] >= 2 and R.shape[1] >= 16 and R.flags.f_contiguous and R.dtype == np.float64:
        from .compiled import pttrs_rows

        # pttrs's arithmetic, to the bit, a row of a block of columns at a time (.compiled); a window of a few
        # columns (the interval method's) is left to pttrs, whose call costs less than the kernel's
        pttrs_rows(d, e, R)
        return R
    sol, info = dpttrs(d, e, R, overwrite_b=True)
    if info != 0:
        raise np.linalg.LinAlgError(f"pttrs: illegal argument {-info}")
    return sol


def _symmetric(upper):
    """Both triangles of a matrix given by its upper one (and diagonal)."""
    from scipy.sparse import triu

    U = triu(upper, format="csc")
    return (U + triu(U, 1, format="csc").T).tocsc()
