"""The weights of a penalized least-squares fit chosen by restricted maximum likelihood (REML).

A (linearized) Gaussian model of the data ``y`` (n samples)::

    y = A z + e,    e ~ N(0, sigma2 I),  sigma2 known (a sensor-noise estimate, :mod:`.noise`)

whose coefficients ``z`` fall into blocks: fixed ones (no penalty), and
penalized ones with a Gaussian (possibly improper) prior of precision
``lam_j S_j`` -- a smoothness penalty for a stiffness profile, a ridge for an
unknown torque. The fit minimizes::

    Q(z) = |y - A z|^2 / sigma2 + sum_j lam_j z_j' S_j z_j

and the weights ``lam_j`` are the values that maximize the restricted
likelihood of the data (Patterson and Thompson 1971; Wahba 1985 for
smoothing), whose ``-2 log`` is, up to a constant::

    n log sigma2 + Q(z_hat) + log det M - sum_j rank(S_j) log lam_j,
    M = A'A / sigma2 + sum_j lam_j S_j   (the Hessian of Q / 2; M^-1 is z's posterior covariance)

At its maximum every penalized block meets ``lam_j (z_j' S_j z_j + tr(M^-1 S_j)) = rank(S_j)``: the
penalty each block pays equals the degrees of freedom its prior allows less
those the data take -- the discrepancy principle's balance, with the scale of
every unknown component estimated from the data instead of given. The
maximum is found by Newton's method in ``log lam`` with the exact gradient
and Hessian (:func:`gradient_hessian`); where the Hessian is not positive
definite, a step of the Fellner-Schall fixed point (Wood and Fasiolo 2017),
``lam_j <- (rank_j - lam_j tr(M^-1 S_j)) / (z_j' S_j z_j)``, which raises the
likelihood, takes its place.

Everything here is linear algebra on arrays: the nonlinear profile fit
applies it to each Gauss-Newton linearization (:mod:`.penalized`), and a
profile problem that is linear in its unknowns applies it once.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import sparse
from scipy.linalg import cho_factor, cho_solve, lapack

#: log10 of the range the weights may take relative to their start: a block the
#: data do not support (its weight running to infinity) stops there
LOG10_WEIGHT_RANGE = 12.0


@dataclass
class Block:
    """A penalized block of coefficients: ``z[start:stop]`` with prior precision ``lam * S``.

    ``S`` is dense, symmetric, positive semi-definite, of rank ``rank``.
    """

    name: str
    start: int
    stop: int
    S: np.ndarray | sparse.spmatrix
    rank: int

    def __post_init__(self) -> None:
        m = self.stop - self.start
        if self.S.shape != (m, m):
            raise ValueError(f"block {self.name!r}: S must be {m} x {m}, got {self.S.shape}")
        if not 0 < self.rank <= m:
            raise ValueError(f"block {self.name!r}: rank must lie in (0, {m}], got {self.rank}")
        #: S as a sparse matrix for products, and dense to add into M
        self.S_sparse = sparse.csr_matrix(self.S)
        self.S_dense = self.S.toarray() if sparse.issparse(self.S) else np.asarray(self.S, dtype=float)


@dataclass
class Fit:
    """A penalized fit at given weights: the mode, the factor of M, and the REML criterion's parts."""

    z: np.ndarray
    factor: tuple
    lam: np.ndarray
    q: float
    logdet: float
    criterion: float
    cov: np.ndarray | None = field(default=None, repr=False)

    def covariance(self) -> np.ndarray:
        """``M^-1`` (the posterior covariance of z), computed once from the factor."""
        if self.cov is None:
            c, lower = self.factor
            inv, info = lapack.dpotri(c, lower=lower)
            if info != 0:
                raise np.linalg.LinAlgError("M is not positive definite")
            # dpotri fills one triangle; mirror it
            half = np.tril(inv) if lower else np.triu(inv)
            full = half + half.T
            full[np.diag_indices_from(full)] *= 0.5
            self.cov = full
        return self.cov


def gram(A: np.ndarray) -> np.ndarray:
    """The lower triangle of ``A'A`` (the strict upper one is 0), by one BLAS rank-k update: half the
    products of a matrix product. :func:`solve` reads only the lower triangle."""
    from scipy.linalg import blas

    return blas.dsyrk(1.0, np.asfortranarray(A), trans=1, lower=1)


def lower_inner(C: np.ndarray, G_lower: np.ndarray) -> float:
    """``sum(C * G)`` for a symmetric ``C`` and a symmetric ``G`` given by its lower triangle (0 above)."""
    return float(2.0 * np.sum(C * G_lower) - np.sum(np.diag(C) * np.diag(G_lower)))


def penalty_matrix(n: int, blocks: list[Block], lam: np.ndarray) -> np.ndarray:
    """The full ``n x n`` ``sum_j lam_j S_j``."""
    out = np.zeros((n, n))
    for b, w in zip(blocks, lam):
        out[b.start:b.stop, b.start:b.stop] += w * b.S_dense
    return out


def solve(AtA: np.ndarray, Aty: np.ndarray, yty: float, sigma2: float, blocks: list[Block], lam,
          offset: np.ndarray | None = None) -> Fit:
    """The minimizer of ``Q`` at weights ``lam`` and the REML criterion there.

    Parameters
    ----------
    AtA, Aty, yty : the Gram matrix ``A'A`` (only its lower triangle is read), ``A'y`` and ``y'y``.
    sigma2 : float
        The noise variance of one sample.
    blocks : list of Block
    lam : array_like
        One weight per block.
    offset : ndarray, optional
        A linear term ``2 o'z`` of the penalty (held values next to a window), added to ``Q``.

    Raises ``numpy.linalg.LinAlgError`` when M is not positive definite (the fixed
    coefficients are not determined by the data).
    """
    lam = np.asarray(lam, dtype=float)
    M = AtA / sigma2
    for b, w in zip(blocks, lam):
        M[b.start:b.stop, b.start:b.stop] += w * b.S_dense
    factor = cho_factor(M, lower=True, check_finite=False)
    rhs = Aty / sigma2 - (offset if offset is not None else 0.0)
    z = cho_solve(factor, rhs, check_finite=False)
    # Q(z_hat) = y'y / sigma2 - z_hat' rhs (M z_hat = rhs)
    q = float(yty / sigma2 - z @ rhs)
    logdet = 2.0 * float(np.sum(np.log(np.diag(factor[0]))))
    criterion = q + logdet - float(sum(b.rank * np.log(w) for b, w in zip(blocks, lam)))
    return Fit(z=z, factor=factor, lam=lam.copy(), q=q, logdet=logdet, criterion=criterion)


def fellner_schall(fit: Fit, blocks: list[Block], lam_range: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
    """One Fellner-Schall step of the weights from a fit: ``lam_j (rank_j - lam_j tr(M^-1 S_j)) / (lam_j z_j'S_j z_j)``.

    ``lam_range`` (low, high) clips the result: a block whose data carry no
    evidence of it (``z_j`` -> 0) would otherwise run its weight to infinity.
    """
    cov = fit.covariance()
    new = np.empty(len(blocks))
    for j, (b, w) in enumerate(zip(blocks, fit.lam)):
        zj = fit.z[b.start:b.stop]
        pen = float(zj @ (b.S_sparse @ zj))
        tr = float(np.sum(cov[b.start:b.stop, b.start:b.stop] * b.S_dense))
        free = max(b.rank - w * tr, 1e-9 * b.rank)  # the prior's degrees of freedom the data leave
        new[j] = free / max(pen, 1e-300)
    if lam_range is not None:
        new = np.clip(new, lam_range[0], lam_range[1])
    return new


def gradient_hessian(fit: Fit, blocks: list[Block]) -> tuple[np.ndarray, np.ndarray]:
    """Gradient and Hessian of the REML criterion (``-2 log`` likelihood) in ``rho = log lam``.

    ``g_j = lam_j (z_j'S_j z_j + tr(M^-1 S_j)) - rank_j`` and
    ``H_jl = delta_jl (g_j + rank_j) - lam_j lam_l (2 z'S_j M^-1 S_l z + tr(M^-1 S_j M^-1 S_l))``
    (the derivatives of ``z_hat`` by the envelope theorem and ``dz/drho_l = -lam_l M^-1 S_l z``).
    """
    cov = fit.covariance()
    m = len(blocks)
    CS, Sz = [], []  # M^-1 S_j (n x n_j: S_j's columns) and S_j z_j embedded
    g = np.empty(m)
    for j, (b, w) in enumerate(zip(blocks, fit.lam)):
        zj = fit.z[b.start:b.stop]
        cs = np.asarray((b.S_sparse @ cov[b.start:b.stop, :]).T)  # S symmetric: (S cov_j.)' = cov_.j S
        CS.append(cs)
        sz = np.zeros(fit.z.size)
        sz[b.start:b.stop] = b.S_sparse @ zj
        Sz.append(sz)
        g[j] = w * (float(zj @ sz[b.start:b.stop]) + float(np.trace(cs[b.start:b.stop]))) - b.rank
    H = np.empty((m, m))
    for j, bj in enumerate(blocks):
        for i, bi in enumerate(blocks):
            # tr(M^-1 S_j M^-1 S_i) = sum over the blocks' rows and columns
            tr = float(np.sum(CS[j][bi.start:bi.stop] * CS[i][bj.start:bj.stop].T))
            quad = float(Sz[j] @ (cov @ Sz[i]))
            H[j, i] = -fit.lam[j] * fit.lam[i] * (2.0 * quad + tr)
        H[j, j] += g[j] + bj.rank
    return g, H


def choose_weights(AtA: np.ndarray, Aty: np.ndarray, yty: float, sigma2: float, blocks: list[Block], lam0,
                   *, max_steps: int = 30, tol: float = 0.01, offset: np.ndarray | None = None,
                   lam_range: tuple[np.ndarray, np.ndarray] | None = None, start: Fit | None = None,
                   held=None) -> tuple[Fit, int]:
    """The REML weights of a linear model, from ``lam0``, by Newton's method in ``log lam``.

    A Newton step that does not lower the criterion is halved; where the
    Hessian is not positive definite the step is the Fellner-Schall one
    (which always raises the likelihood). Stops when every block's balance
    ``lam_j (z_j'S_j z_j + tr(M^-1 S_j)) = rank_j`` holds to ``tol`` (relative).
    Returns the fit at the last weights and the steps taken. ``start``: the fit at ``lam0``, if made already.
    ``held``: one flag per block; a held block keeps its weight of ``lam0`` (the others' REML given it).
    """
    lam = np.asarray(lam0, dtype=float)
    if lam_range is None:
        span = 10.0**LOG10_WEIGHT_RANGE
        lam_range = (lam / span, lam * span)
    free = np.ones(len(blocks), dtype=bool) if held is None else ~np.asarray(held, dtype=bool)
    if free.size != len(blocks):
        raise ValueError(f"held: {free.size} flags for {len(blocks)} blocks")
    fit = start if start is not None else solve(AtA, Aty, yty, sigma2, blocks, lam, offset)
    if not free.any():
        return fit, 0
    lo, hi = np.log(lam_range[0]), np.log(lam_range[1])
    ranks = np.array([b.rank for b in blocks], dtype=float)
    for step in range(1, max_steps + 1):
        g, H = gradient_hessian(fit, blocks)
        if np.max(np.abs(g[free]) / ranks[free]) < tol:
            return fit, step - 1
        rho = np.log(lam)
        d = np.zeros(len(blocks))
        Hf = H[np.ix_(free, free)]
        try:
            np.linalg.cholesky(Hf)
            d[free] = -np.linalg.solve(Hf, g[free])
        except np.linalg.LinAlgError:
            d[free] = (np.log(fellner_schall(fit, blocks, lam_range)) - rho)[free]
        d = np.clip(d, -5.0, 5.0)  # at most a factor e^5 per step
        for _ in range(8):
            step_lam = np.where(free, np.exp(np.clip(rho + d, lo, hi)), lam)  # a held weight exactly as given
            trial = solve(AtA, Aty, yty, sigma2, blocks, step_lam, offset)
            if trial.criterion <= fit.criterion + 1e-9 * abs(fit.criterion):
                break
            d *= 0.5
        fit, lam = trial, trial.lam
    return fit, max_steps


def spline_basis(n: int, spacing: int) -> sparse.csr_matrix:
    """Cubic B-splines on the steps ``0 .. n-1`` with knots every ``spacing`` steps, shape ``(n, m)``.

    ``spacing == 1`` gives the identity (one coefficient per step). The basis is
    a partition of unity, so a constant profile has all coefficients equal.
    """
    if int(spacing) != spacing or spacing < 1:
        raise ValueError(f"knot spacing must be a positive integer of steps, got {spacing!r}")
    if spacing == 1:
        return sparse.identity(n, format="csr")
    from scipy.interpolate import BSpline

    span = n - 1
    n_inner = max(int(np.ceil(span / spacing)), 1)
    knots = np.arange(-3, n_inner + 4) * float(spacing)
    x = np.arange(n, dtype=float)
    design = BSpline.design_matrix(x, knots, 3)
    return sparse.csr_matrix(design)


def second_difference(n: int) -> sparse.csr_matrix:
    """``(n - 2) x n`` second differences ``k(i-1) - 2 k(i) + k(i+1)`` (thesis Eq. 4.9's stencil)."""
    return sparse.diags([1.0, -2.0, 1.0], [0, 1, 2], shape=(max(n - 2, 0), n), format="csr")


def pointwise_sd(basis: sparse.spmatrix, cov: np.ndarray) -> np.ndarray:
    """Standard deviations of ``basis @ z`` for ``z`` of covariance ``cov`` (the diagonal of ``B cov B'``)."""
    basis = sparse.csr_matrix(basis)
    BC = basis @ cov
    return np.sqrt(np.maximum(np.asarray(basis.multiply(BC).sum(axis=1)).ravel(), 0.0))


@dataclass
class LinearProfile:
    """A profile fitted by :func:`linear_profile`: k(t) per sample with its band, the fixed coefficients.

    Attributes
    ----------
    k, k_lo, k_hi : ndarray, shape (n,)
        The profile and its pointwise band at ``level`` [unit of k].
    k_sd : ndarray, shape (n,)
        Its posterior standard deviation.
    fixed : ndarray, shape (p,)
        The unpenalized coefficients (e.g. inertia, damping, offset), and ``fixed_sd`` their SDs.
    lam : ndarray
        The weights (smoothness of k; and the process block's precision, when there is one).
    fit : Fit
        The underlying fit (mode, factor, criterion).
    """

    k: np.ndarray
    k_lo: np.ndarray
    k_hi: np.ndarray
    k_sd: np.ndarray
    fixed: np.ndarray
    fixed_sd: np.ndarray
    lam: np.ndarray
    fit: Fit
    steps: int


def linear_profile(x: np.ndarray, fixed: np.ndarray, y: np.ndarray, sigma2: float, *, knot_steps: int = 3,
                   process: sparse.spmatrix | None = None, level: float = 0.95, lam0=None,
                   tol: float = 0.01) -> LinearProfile:
    """A time-varying coefficient k(t) of a model linear in its unknowns, by the same principle as the NMM's profiles.

    Model (one row per analysis sample i)::

        y_i = x_i k(i) + fixed_i . beta + (process @ v)_i + e_i,   e ~ N(0, sigma2)

    e.g. an imposed-position trial's torque, ``y = tau``, ``x = theta - theta_op``,
    ``fixed = [alpha, omega, 1]`` for inertia, damping and offset. k is a
    cubic spline with knots every ``knot_steps`` samples under the second-
    difference smoothness penalty of the profiles (thesis Eq. 4.9's stencil);
    ``process`` (n x m, optional) is the design of a random process the model
    does not explain (a spline basis of an unknown torque), with a ridge prior.
    ``sigma2`` is the sensor noise per sample (:func:`humanjoint.profiles.noise.sensor_noise`,
    its ``band_var``). The weights maximize the restricted likelihood
    (:func:`choose_weights`); the band is the posterior's pointwise
    ``level`` interval.
    """
    from scipy.stats import norm

    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    fixed = np.atleast_2d(np.asarray(fixed, dtype=float))
    if fixed.shape[0] != x.size:
        fixed = fixed.T
    n = x.size
    if y.size != n or fixed.shape[0] != n:
        raise ValueError(f"x, fixed and y must have one row per sample ({n}); got {y.size} and {fixed.shape[0]}")
    if not (np.isfinite(sigma2) and sigma2 > 0):
        raise ValueError(f"sigma2 must be a positive noise variance, got {sigma2!r}")
    Phi = spline_basis(n, knot_steps)
    mk = Phi.shape[1]
    parts = [Phi.multiply(x[:, None]).toarray(), fixed]
    D2 = second_difference(n) @ Phi
    blocks = [Block("k", 0, mk, sparse.csr_matrix(D2.T @ D2), mk - 2)]
    if process is not None:
        process = sparse.csr_matrix(process)
        start = mk + fixed.shape[1]
        parts.append(process.toarray())
        blocks.append(Block("process", start, start + process.shape[1], sparse.identity(process.shape[1]),
                            process.shape[1]))
    A = np.hstack(parts)
    lam0 = np.ones(len(blocks)) if lam0 is None else np.asarray(lam0, dtype=float)
    fit, steps = choose_weights(gram(A), A.T @ y, float(y @ y), sigma2, blocks, lam0, tol=tol)
    cov = fit.covariance()
    sd = pointwise_sd(Phi, cov[:mk, :mk])
    k = Phi @ fit.z[:mk]
    half = float(norm.ppf(0.5 + 0.5 * level)) * sd
    p = fixed.shape[1]
    return LinearProfile(k=k, k_lo=k - half, k_hi=k + half, k_sd=sd, fixed=fit.z[mk:mk + p],
                         fixed_sd=np.sqrt(np.diag(cov)[mk:mk + p]), lam=fit.lam, fit=fit, steps=steps)
