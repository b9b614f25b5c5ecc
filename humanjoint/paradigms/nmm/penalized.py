"""The regularized profile problem: Gauss-Newton on a window with a smoothness penalty and a noise model.

Chosen by the ``reml`` regularization (:mod:`.regularization`), every window
minimizes, instead of the plain SSE of thesis Eq. 4.1::

    Q = |theta_data - theta_NMM(k, B, w)|^2 / sigma2 + lam_k |D2 k|^2 + lam_w |v|^2

under the thesis's own constraints (Eqs. 4.3-4.15, unchanged), where

* ``sigma2`` is the sensor noise per sample, estimated from the trial's own
  spectrum above the ingest filter's cut-off (:mod:`.noise`), at its level in
  the filter's pass band;
* ``D2 k`` are the second differences of k(i) (the stencil of Eq. 4.9, as a
  penalty rather than a bound): the smoothness prior of the profile;
* ``w = Phi_w v`` is an unknown torque on the plant, which the subject's
  forward model does not know (like D): motor noise and whatever else moves
  the arm that no stiffness explains, given a ridge prior of variance
  ``1 / lam_w`` on its spline coefficients. Without it, k(t) would have to
  explain that torque as stiffness (``-w / theta``), worst where theta is small.

The weights ``lam_k, lam_w`` are those of restricted maximum likelihood
(:mod:`.reml`): estimated by a pilot on the whole trial's linearization at
the start, checked again (and moved) when a whole-trial fit (the ``full``
method) has nearly settled, and held at the pilot's values by the
``interval`` method's short windows. The profile's pointwise band comes
from the same curvature: the posterior covariance ``M^-1`` at the solution.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import sparse
from scipy.linalg import cho_solve

from ...profiles import reml
from ...profiles.constraints import window_stencils
from ...profiles.noise import SensorNoise
from ...profiles.qp import QPError, active_set_qp, stack_bounds, stack_rows
from .problem import Problem, Window


@dataclass
class NoiseModel:
    """The noise model and weights a regularized fit works with, and what it reports back.

    Attributes
    ----------
    sensor : SensorNoise
        The trial's sensor-noise estimate; ``sigma2 = sensor.band_var`` [rad^2].
    basis_k : sparse (N, m_k)
        Spline basis of k(i) on the whole trial (identity for one value per step).
    basis_w : sparse (N, m_w)
        Spline basis of the unknown torque.
    lam : ndarray, shape (2,)
        ``lam_k`` [(N m/rad)^-2] and ``lam_w`` [(N m)^-2], the current weights.
    lam_start : ndarray, shape (2,)
        Their data-free start (the pilot's).
    level : float
        Coverage of the pointwise band.
    hyper_steps, hyper_tol : int, float
        Newton steps of the weights per check, and the relative precision to
        which REML's balance must hold for the weights to count as settled.
    pilot_steps : int
        Newton steps the pilot may take from the data-free start.
    estimate : bool
        Estimate the weights; False holds ``lam`` as given.
    held : tuple of bool, optional
        One flag per weight: a held weight keeps its value of ``lam`` while REML
        moves the others (the unknown torque's, at the subject's level).
    band_sd, info
        Set by a whole-trial fit: the posterior SD of k(i) [N m/rad], and the
        weights, the SSEs of the noise model and the effective degrees of freedom.
    """

    sensor: SensorNoise
    basis_k: sparse.csr_matrix
    basis_w: sparse.csr_matrix
    lam: np.ndarray
    lam_start: np.ndarray
    level: float = 0.95
    hyper_steps: int = 2
    hyper_tol: float = 0.01
    pilot_steps: int = 30
    estimate: bool = True
    band_sd: np.ndarray | None = None
    info: dict = field(default_factory=dict)
    held: tuple | None = None

    @property
    def sigma2(self) -> float:
        return float(self.sensor.band_var)

    @property
    def w_starts(self) -> np.ndarray:
        """First step each torque coefficient moves (its support's start)."""
        B = sparse.csc_matrix(self.basis_w)
        return np.array([B.indices[B.indptr[j]:B.indptr[j + 1]].min() if B.indptr[j + 1] > B.indptr[j]
                         else B.shape[0] for j in range(B.shape[1])])

    def lam_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The range the weights may take: ``LOG10_WEIGHT_RANGE`` decades either side of their data-free start."""
        span = 10.0**reml.LOG10_WEIGHT_RANGE
        return self.lam_start / span, self.lam_start * span


class PenalizedWindow:
    """The steps ``[c0, c1)`` of a regularized problem: variables ``z = (c, B[g0:g1], v_own)``.

    A whole-trial window represents k by the trial's spline basis (``k = Phi c``);
    a shorter one has one value per step. Its torque coefficients are those
    whose support starts within the window (the first ones by the first
    window), so that no window moves the torque of an earlier one. Held values
    outside the window enter the penalty and the difference rows as constants.
    """

    def __init__(self, problem: Problem, c0: int, c1: int, groups: tuple[int, int], rows: tuple[int, int]):
        p, reg, c = problem, problem.reg, problem.c
        self.p, self.reg = p, reg
        N = p.N
        self.c0, self.c1 = c0, c1
        self.whole = c0 == 0 and c1 == N
        self.g0, self.g1 = groups if c.optimize_damping else (0, 0)
        self.r0, self.r1 = rows[0], min(rows[1], N)
        n = c1 - c0
        self.Phi = sparse.csr_matrix(reg.basis_k) if self.whole else sparse.identity(n, format="csr")
        self.mk = self.Phi.shape[1]
        self.nb = self.g1 - self.g0
        starts = np.maximum(reg.w_starts, 0)
        own = np.flatnonzero((starts >= c0) & (starts < c1)) if c0 > 0 else np.flatnonzero(starts < c1)
        self.own = own
        self.mv = own.size
        # the owned coefficients' torque columns, over all steps (rows before their support are empty)
        self.Phi_w = sparse.csr_matrix(reg.basis_w[:, own]) if own.size else None
        self.n = self.mk + self.nb + self.mv
        # ---- the difference rows the window owns (held values as constants; profiles.constraints)
        self.stencils = window_stencils(c, c0, c1)
        D = self.stencils[0].matrix(N)
        self.D_win = D[:, c0:c1] @ self.Phi
        held = np.ones(N, dtype=bool)
        held[c0:c1] = False
        self.D_held = D[:, held]
        self.held = held
        self.S_k = sparse.csr_matrix(self.D_win.T @ self.D_win)
        self.blocks = [reml.Block("k", 0, self.mk, self.S_k, max(self.mk - 2, 1) if self.whole else self.mk)]
        if self.mv:
            self.blocks.append(reml.Block("w", self.mk + self.nb, self.n, sparse.identity(self.mv, format="csr"),
                                          self.mv))
        # ---- the thesis's rows on the step of z: k bounds, second (and first) differences, B bounds
        rows_k = [self.Phi, self.D_win]
        if not c.dk_implied:
            F = self.stencils[1].matrix(N)
            self.F_win, self.F_held = F[:, c0:c1] @ self.Phi, F[:, held]
            rows_k.append(self.F_win)
        C = sparse.hstack([sparse.vstack(rows_k), sparse.csr_matrix((sum(r.shape[0] for r in rows_k),
                                                                     self.nb + self.mv))], format="csr")
        if self.nb:
            CB = sparse.hstack([sparse.csr_matrix((self.nb, self.mk)), sparse.identity(self.nb),
                                sparse.csr_matrix((self.nb, self.mv))], format="csr")
            C = sparse.vstack([C, CB], format="csr")
        self.C = C
        self.A_qp, _ = stack_rows(self.n, None, None, C, np.zeros(C.shape[0]), np.zeros(C.shape[0]))
        self._last = None

    # ---- the variables and the profile
    def z_from_problem(self) -> np.ndarray:
        p = self.p
        k = p.k[self.c0:self.c1]
        if self.whole:
            # the least-squares coefficients of the current k (exact for a constant: a partition of unity)
            from scipy.sparse.linalg import lsqr

            c = lsqr(self.Phi, k, atol=1e-12, btol=1e-12)[0]
        else:
            c = k.copy()
        return np.concatenate([c, p.B[self.g0:self.g1], p.v[self.own]])

    def profile(self, z: np.ndarray):
        """(k, B, torque coefficients) of the whole trial at z; the last is kept (z repeats in a line search)."""
        if self._last is not None and self._last[0].shape == z.shape and np.array_equal(self._last[0], z):
            return self._last[1]
        p = self.p
        k = p.k.copy()
        k[self.c0:self.c1] = self.Phi @ z[: self.mk]
        B = p.B.copy()
        B[self.g0:self.g1] = z[self.mk:self.mk + self.nb]
        v = p.v.copy()
        v[self.own] = z[self.mk + self.nb:]
        self._last = (z.copy(), (k, B, v))
        return k, B, v

    def store(self, z: np.ndarray) -> None:
        k, B, v = (a.copy() for a in self.profile(z))
        self.p.k[:], self.p.B[:], self.p.v[:] = k, B, v
        self._last = None
        self.p.w[:] = self.reg.basis_w @ v

    # ---- objective
    def penalty_offset(self) -> np.ndarray:
        """``o`` of the penalty's linear term ``2 o'c`` from the held values (zero for a whole window)."""
        p_held = self.D_held @ self.p.k[self.held]
        out = np.zeros(self.n)
        out[: self.mk] = self.D_win.T @ p_held
        return out

    def penalty(self, z: np.ndarray, lam: np.ndarray) -> float:
        k, _, _ = self.profile(z)
        d2 = np.diff(k, 2)
        centres = self.stencils[0].centres
        pen = lam[0] * float(np.sum(d2[centres - 1] ** 2))
        if self.mv:
            v = z[self.mk + self.nb:]
            pen += lam[1] * float(v @ v)
        return pen

    def evaluate(self, z: np.ndarray, *, jacobian: bool):
        """SSE over the window's rows, residual, and the Jacobian ``A`` w.r.t. z (None unless asked)."""
        p = self.p
        k, B, v = self.profile(z)
        w = self.reg.basis_w @ v
        n_steps = self.r1 - 1
        if jacobian:
            # columns for z directly: the kernel contracts each step's derivative with the bases
            theta, jac, status = p.run(k, B[p.groups], n_steps, (self.c0, self.c1), (self.g0, self.g1), torque=w,
                                       k_basis=self.Phi if self.whole else None,
                                       w_basis=self.Phi_w if self.mv else None)
        else:
            theta, jac, status = p.run(k, B[p.groups], n_steps, (0, 0), (0, 0), torque=w)
        if status != 0:
            return float("inf"), None, None
        r = theta[self.r0:self.r1] - p.trial.theta[self.r0:self.r1]
        f = float(r @ r)
        if not jacobian:
            return f, r, None
        return f, r, jac[self.r0:self.r1]

    def constraint_bounds(self, z: np.ndarray) -> np.ndarray:
        """Right-hand sides b of ``A_qp d <= b`` at z (the thesis's rows, Eqs. 4.3-4.15)."""
        c = self.p.c
        k, B, _ = self.profile(z)
        kw = k[self.c0:self.c1]
        lo, hi = [c.k_min - kw], [c.k_max - kw]
        dd = self.D_win @ z[: self.mk] + self.D_held @ k[self.held]
        lo.append(-c.ddk_max - dd)
        hi.append(c.ddk_max - dd)
        if not c.dk_implied:
            d1 = self.F_win @ z[: self.mk] + self.F_held @ k[self.held]
            lo.append(-c.dk_max - d1)
            hi.append(c.dk_max - d1)
        if self.nb:
            Bw = B[self.g0:self.g1]
            lo.append(c.B_min - Bw)
            hi.append(c.B_max - Bw)
        return stack_bounds(None, None, np.concatenate(lo), np.concatenate(hi))

    def is_feasible(self, z: np.ndarray, tol: float = 1e-9) -> bool:
        return bool(np.all(self.constraint_bounds(z) >= -tol))


def penalized_gauss_newton(method, problem: Problem, c0: int, c1: int, groups: tuple[int, int],
                           rows: tuple[int, int]) -> tuple[int, bool, str]:
    """Optimize the regularized window ``[c0, c1)`` in place (Gauss-Newton with a backtracking line search).

    Each iteration takes the penalized least-squares step of the NMM's linear
    model (its QP under the thesis's rows when the plain step leaves them).
    Where the model predicted the last step's decrease of Q to within
    ``method.reuse_tol``, the next step keeps the Jacobian and the
    factorization and refreshes only the residual (a chord step, at most
    ``method.max_reuse`` in a row). A whole-trial window also checks its
    weights: once an iteration lowers Q by less than ``sqrt(method.rtol)`` of
    itself, REML's balance is tested on a fresh linearization and, where it
    does not hold to ``reg.hyper_tol``, Newton steps move the weights.
    Converged when a step from a fresh linearization lowers Q by less than
    ``method.rtol`` of itself at weights found balanced since they last moved;
    the band is that linearization's.
    """
    reg = problem.reg
    if not (c0 == 0 and c1 == problem.N) and c0 >= 2:
        Window(problem, c0, c1, groups, rows).start_feasibly(problem.k_start)
    win = PenalizedWindow(problem, c0, c1, groups, rows)
    z = win.z_from_problem()
    f, r, A = win.evaluate(z, jacobian=True)
    if not np.isfinite(f):
        return 0, False, f"the start profile diverges on steps {c0}-{c1}"
    lam = reg.lam.copy()
    offset0 = win.penalty_offset()
    sigma2 = reg.sigma2
    bounds = reg.lam_bounds()
    loose = np.sqrt(method.rtol)
    balanced = not (win.whole and reg.estimate)  # a short window holds the trial's weights
    check, fresh, kept = False, True, 0
    G = fit = offset = None
    for it in range(1, method.max_iter + 1):
        if fresh:
            G = reml.gram(A)
            offset = offset0.copy()
            offset[: win.mk] *= lam[0]
        y = A @ z - r
        Aty = A.T @ y
        try:
            if fresh:
                fit = reml.solve(G, Aty, float(y @ y), sigma2, win.blocks, lam, offset)
                if check:
                    # the profile has nearly settled at these weights: are they REML's at this linearization?
                    fit, steps = reml.choose_weights(G, Aty, float(y @ y), sigma2, win.blocks, lam,
                                                     max_steps=reg.hyper_steps, tol=reg.hyper_tol, offset=offset,
                                                     lam_range=bounds, start=fit, held=_held(reg, win.blocks))
                    balanced, lam, check = steps == 0, fit.lam.copy(), False
                    offset = offset0.copy()
                    offset[: win.mk] *= lam[0]
                z_hat = fit.z
            else:
                z_hat = cho_solve(fit.factor, Aty / sigma2 - offset, check_finite=False)
        except np.linalg.LinAlgError:
            win.store(z)
            return it, False, f"the penalized Gauss-Newton matrix is singular on steps {c0}-{c1}"
        Q = f / sigma2 + win.penalty(z, lam)
        d = z_hat - z
        if not win.is_feasible(z + d):
            g = -(Aty / sigma2 - offset) + _apply(fit, z)
            try:
                d, _, _ = active_set_qp(None, g, win.A_qp, win.constraint_bounds(z), factor=fit.factor, exact=True)
            except QPError as exc:
                win.store(z)
                return it, False, f"no feasible step on steps {c0}-{c1}: {exc}"
        t = 1.0
        for _ in range(12):
            zn = z + t * d
            f_new, r_new, _ = win.evaluate(zn, jacobian=False)
            Q_new = f_new / sigma2 + win.penalty(zn, lam)
            if np.isfinite(Q_new) and Q_new <= Q:
                break
            t *= 0.25
        else:
            if not fresh:  # the kept model has gone stale: re-linearize at z
                A, fresh = win.evaluate(z, jacobian=True)[2], True
                continue
            win.store(z)
            return it, False, f"no decrease on steps {c0}-{c1}"
        rl = r + A @ (t * d)
        predicted = Q - (float(rl @ rl) / sigma2 + win.penalty(zn, lam))
        z, f, r = zn, f_new, r_new
        problem.history.append((c0, it, f))
        decrease = (Q - Q_new) / max(Q_new, 1.0)
        if fresh and decrease <= method.rtol and balanced:
            win.store(z)
            if win.whole:
                _finish(reg, win, fit, lam, A, G)
                return it, True, (f"converged: Q {Q_new:.4g}, lam_k {lam[0]:.3g}, "
                                  f"sigma_w {1.0 / np.sqrt(lam[1]) if len(lam) > 1 else 0.0:.3g} N m")
            return it, True, f"converged: Q {Q_new:.4g}"
        check = win.whole and not balanced and decrease <= loose
        ratio = (Q - Q_new) / max(predicted, 1e-300)
        if (not check and decrease > method.rtol and abs(ratio - 1.0) <= method.reuse_tol
                and kept < method.max_reuse):
            fresh, kept = False, kept + 1
        else:
            A = win.evaluate(z, jacobian=True)[2]
            fresh, kept = True, 0
            if A is None:
                win.store(z)
                return it, False, f"the Jacobian's simulation diverged on steps {c0}-{c1}"
    win.store(z)
    if win.whole:
        if not fresh:
            A = win.evaluate(z, jacobian=True)[2]
        G = reml.gram(A)
        y = A @ z - r
        _finish(reg, win, reml.solve(G, A.T @ y, float(y @ y), sigma2, win.blocks, lam), lam, A, G)
    return method.max_iter, False, f"stopped after {method.max_iter} iterations on steps {c0}-{c1}"


def _held(reg: NoiseModel, blocks) -> tuple | None:
    """The noise model's held flags where they name this window's blocks (a window without the unknown torque
    has only k's)."""
    if reg.held is None or len(reg.held) != len(blocks):
        return None
    return tuple(reg.held)


def _apply(fit: reml.Fit, z: np.ndarray) -> np.ndarray:
    """``M z`` from the lower Cholesky factor of M (its strict upper triangle holds leftovers of M)."""
    from scipy.linalg import blas

    c = fit.factor[0]
    u = blas.dtrmv(c, z, lower=1, trans=1)
    return blas.dtrmv(c, u, lower=1, trans=0)


def _finish(reg: NoiseModel, win: PenalizedWindow, fit: reml.Fit, lam: np.ndarray, A: np.ndarray,
            G: np.ndarray) -> None:
    """A whole-trial window's band and figures: posterior SD of k, weights, the noise SSE the fit aims at."""
    reg.lam = lam.copy()
    cov = fit.covariance()
    reg.band_sd = reml.pointwise_sd(win.Phi, cov[: win.mk, : win.mk])
    n_rows = win.r1 - win.r0
    torque_sse = 0.0
    if win.mv:
        Aw = A[:, win.mk + win.nb:]
        torque_sse = float(np.sum(Aw * Aw)) / lam[1]
    edf = reml.lower_inner(cov, G) / reg.sigma2
    reg.info = {"reml_criterion": float(fit.criterion), "lam_k": float(lam[0]), "sigma_w_nm": float(1.0 / np.sqrt(lam[1])) if win.mv else 0.0,
                "sensor_sse": n_rows * float(reg.sensor.grid_var), "torque_sse": torque_sse,
                "sse_noise": n_rows * float(reg.sensor.grid_var) + torque_sse, "edf": edf,
                "n_rows": int(n_rows)}


def pilot(problem: Problem) -> tuple[np.ndarray, int]:
    """The trial's weights by REML on the whole-trial linearization at the start profile (Newton's method to
    convergence); the start of the ``full`` method's own estimate and the weights of every ``interval`` window."""
    reg = problem.reg
    if not reg.estimate:
        return reg.lam.copy(), 0
    win = PenalizedWindow(problem, 0, problem.N, (0, problem.n_groups), (1, problem.N))
    z = win.z_from_problem()
    f, r, A = win.evaluate(z, jacobian=True)
    if not np.isfinite(f):
        raise QPError("the start profile (constant stiffness) diverges")
    y = A @ z - r
    G, Aty, yty = reml.gram(A), A.T @ y, float(y @ y)
    fit, steps = reml.choose_weights(G, Aty, yty, reg.sigma2, win.blocks, reg.lam, max_steps=reg.pilot_steps,
                                     tol=reg.hyper_tol, lam_range=reg.lam_bounds(), held=_held(reg, win.blocks))
    return fit.lam, steps
