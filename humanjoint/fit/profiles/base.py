"""The k(t) / B profile problem of thesis Section 4.3 and the optimizers' shared contract.

Problem (Eq. 4.14 with the damping of Eq. 4.15)::

    min  sum_i (theta_NMM(i) - theta_data(i))^2
    s.t. k_min <= k(i) <= k_max                     (Eq. 4.3)
         |k(i) - k(i-1)| <= k'                       (Eq. 4.4)
         |k(i-1) - 2 k(i) + k(i+1)| <= k''           (Eq. 4.9)
         B_min <= B_j <= B_max, B piecewise constant over intervals (Eq. 4.15)

Every optimizer solves it by the same Gauss-Newton iteration with exact
Jacobians (:mod:`humanjoint.nmm.jacobian`) on a window of steps; they differ
in the windows (:class:`IntervalOptimizer`: the thesis's 1 s intervals one
after another, :class:`FullTrialOptimizer`: all steps at once).

Each Gauss-Newton step is a dense QP in the step of ``x = (k, B)`` of the
window under every bound and difference row
(:func:`~humanjoint.fit.profiles.qp.active_set_qp`). Its Hessian J'J is
formed on the causal structure of J (the angle at sample i depends only on the
k and B of earlier steps), about a third of the products of a dense J'J. Where
the linear model predicted the last step's decrease well, the next step keeps
the model's Jacobian and factorization and only refreshes the residual (a
chord step); convergence is only declared on a step from a fresh Jacobian.
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np
from scipy import sparse
from scipy.linalg import cho_factor

from ... import status as st
from ...io.trial import Trial
from ...nmm import NMMParams
from ...nmm.jacobian import simulate_jacobian
from ...nmm.kernel import STATUS_OK
from .qp import QPError, active_set_qp, stack_bounds, stack_rows


@dataclass(frozen=True)
class ProfileConstraints:
    """Bounds of the profile problem (thesis Sections 4.2-4.5; defaults from MODEL.md).

    Parameters
    ----------
    k_min, k_max : float
        Stiffness bounds [N m/rad] (Eq. 4.3).
    dk_max : float
        Largest change of k between analysis steps, k' [N m/rad] (Eq. 4.4).
    ddk_max : float
        Largest second difference of k, k'' [N m/rad] (Eq. 4.9).
    interval_steps : int
        Analysis steps per interval: 50 = 1 s at 50 Hz (Section 4.2.1); also
        the length over which B is constant (Eq. 4.15).
    optimize_damping : bool
        Optimize the per-interval B with k (Section 4.5); otherwise B stays at
        the subject's constant.
    B_min, B_max : float
        Damping bounds [N m s/rad].
    """

    k_min: float = -50.0
    k_max: float = 100.0
    dk_max: float = 200.0
    ddk_max: float = 2.0
    interval_steps: int = 50
    optimize_damping: bool = True
    B_min: float = 0.02
    B_max: float = 2.0

    def __post_init__(self) -> None:
        if not self.k_min < self.k_max:
            raise ValueError(f"k_min ({self.k_min}) must be below k_max ({self.k_max})")
        for name in ("dk_max", "ddk_max"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)!r}")
        if int(self.interval_steps) != self.interval_steps or self.interval_steps < 3:
            raise ValueError(f"interval_steps must be an integer >= 3, got {self.interval_steps!r}")
        if not 0 < self.B_min < self.B_max:
            raise ValueError(f"need 0 < B_min < B_max, got {self.B_min}, {self.B_max}")

    @property
    def dk_implied(self) -> bool:
        """The first-difference bound can never bind when k' >= k_max - k_min."""
        return self.dk_max >= self.k_max - self.k_min


@dataclass
class ProfileResult:
    """An optimized profile on the analysis grid.

    Attributes
    ----------
    k : ndarray, shape (N,)            stiffness per analysis step [N m/rad]
    B : ndarray, shape (n_intervals,)  damping per interval [N m s/rad]
    B_steps : ndarray, shape (N,)      damping per analysis step [N m s/rad]
    theta_model : ndarray, shape (N,)  NMM angle with this profile [rad]
    sse : float                        Eq. 4.1 over the whole trial [rad^2]
    status : str                       ``ok``, ``not_converged``, ``diverged`` or ``failed``
    iterations : int                   Gauss-Newton iterations (all windows)
    seconds : float                    wall time of the solve [s]
    message : str
    """

    k: np.ndarray
    B: np.ndarray
    B_steps: np.ndarray
    theta_model: np.ndarray
    sse: float
    status: str
    iterations: int
    seconds: float
    message: str = ""
    history: list = field(default_factory=list)


class ProfileOptimizer(ABC):
    """Common contract: ``fit(params, trial, k_start, B_start)`` returns self.

    Fitted state lives in attributes ending in ``_``: ``result_`` (a
    :class:`ProfileResult`), ``k_``, ``B_``, ``sse_``, ``status_``.
    """

    name = "base"

    def __init__(self, constraints: ProfileConstraints = ProfileConstraints(), *, max_iter: int = 40,
                 rtol: float = 1e-4, atol: float = 3e-7, min_damping: float = 1e-6, damping_floor: float = 1e-3,
                 h: float = 0.001, reuse_tol: float = 0.05, max_reuse: int = 8, exact_qp: bool = False):
        if not isinstance(constraints, ProfileConstraints):
            raise ValueError("constraints must be a ProfileConstraints")
        if int(max_iter) != max_iter or max_iter < 1:
            raise ValueError(f"max_iter must be a positive integer, got {max_iter!r}")
        if int(max_reuse) != max_reuse or max_reuse < 0:
            raise ValueError(f"max_reuse must be a non-negative integer, got {max_reuse!r}")
        for name, value in (("rtol", rtol), ("atol", atol), ("min_damping", min_damping),
                            ("damping_floor", damping_floor), ("reuse_tol", reuse_tol)):
            if not 0 < value < 1:
                raise ValueError(f"{name} must lie in (0, 1), got {value!r}")
        self.constraints = constraints
        self.max_iter = int(max_iter)
        #: stop when an iteration lowers the SSE by less than rtol of itself or
        #: atol of the whole trial's start SSE (the constant-stiffness fit); the
        #: same absolute threshold for every window and method
        self.rtol = float(rtol)
        self.atol = float(atol)
        #: smallest Levenberg damping, relative to mean(diag(J'J)); it keeps the
        #: steps of k where theta ~ 0 (which the data cannot see) short
        self.min_damping = float(min_damping)
        self.damping_floor = float(damping_floor)
        self.h = float(h)
        #: keep the Jacobian for the next step while the linear model's
        #: predicted decrease is within reuse_tol of the actual one, for at most
        #: max_reuse steps in a row (0: a fresh Jacobian every step)
        self.reuse_tol = float(reuse_tol)
        self.max_reuse = int(max_reuse)
        #: solve every step's QP to its KKT point (the dual method after the
        #: block rounds); otherwise a QP whose block rounds do not settle counts
        #: as a step too far and is retried with more damping
        self.exact_qp = bool(exact_qp)

    def fit(self, params: NMMParams, trial: Trial, k_start: float | None = None,
            B_start: float | None = None) -> ProfileOptimizer:
        """Optimize k(i) (and B per interval) for one trial.

        Parameters
        ----------
        params : NMMParams
            Subject constants (the profile replaces K0 and, if optimized, B0).
        trial : Trial
            The 50 Hz trial; its first ``N`` samples are fitted.
        k_start, B_start : float, optional
            Constant start values, e.g. the trial's optimized constant
            stiffness; default ``params.K0`` and ``params.B0``.
        """
        c = self.constraints
        N = trial.n
        n_groups = -(-N // c.interval_steps)
        k_start = params.K0 if k_start is None else float(k_start)
        B_start = params.B0 if B_start is None else float(B_start)
        problem = _Problem(params, trial, c, self.h, n_groups)
        problem.k[:] = problem.k_start = float(np.clip(k_start, c.k_min, c.k_max))
        problem.B[:] = float(np.clip(B_start, c.B_min, c.B_max))
        _warm_up(params)
        start = time.perf_counter()
        try:
            theta0, ok0 = problem.simulate()
            if not ok0:
                raise QPError("the start profile (constant stiffness) diverges")
            # the stopping tolerance of every window refers to this one SSE
            problem.f_ref = float(np.sum((theta0 - trial.theta) ** 2))
            iterations, converged, message = self._solve(problem)
            theta, ok = problem.simulate()
            status = st.OK if converged else st.NOT_CONVERGED
            if not ok:
                status, message = st.DIVERGED, f"the simulation with the final profile diverged; {message}"
        except QPError as exc:
            theta, ok = problem.simulate()
            iterations, status, message = 0, st.FAILED, str(exc)
        seconds = time.perf_counter() - start
        sse = float(np.sum((theta - trial.theta) ** 2)) if ok else float("inf")
        self.result_ = ProfileResult(
            k=problem.k.copy(), B=problem.B.copy(), B_steps=problem.B_steps(), theta_model=theta, sse=sse,
            status=status, iterations=iterations, seconds=seconds, message=message, history=problem.history,
        )
        self.k_, self.B_, self.sse_, self.status_ = self.result_.k, self.result_.B, sse, status
        return self

    @abstractmethod
    def _solve(self, problem: _Problem) -> tuple[int, bool, str]:
        """Optimize ``problem.k``/``problem.B`` in place; return (iterations, converged, message)."""

    def _gauss_newton(self, problem: _Problem, c0: int, c1: int, groups: tuple[int, int],
                      rows: tuple[int, int]) -> tuple[int, bool, str]:
        """Levenberg-damped Gauss-Newton on the steps ``[c0, c1)``.

        Stiffness outside the window is held; the objective is the SSE over the
        analysis samples ``[rows[0], rows[1])``. Each step solves the QP of the
        linearized problem under all constraints; a step that does not lower
        the SSE is retried with more damping (after a fresh Jacobian, if the
        step came from a kept one).
        """
        window = _Window(problem, c0, c1, groups, rows)
        window.start_feasibly(problem.k_start)
        x = window.x_from_profile()
        feasible = window.is_feasible(x)
        f, r, Jx = window.evaluate(x, jacobian=True)
        if not np.isfinite(f):
            return 0, False, f"the start profile diverges on steps {c0}-{c1}"
        # Levenberg damping lam * (diag H + floor * mean diag H): directions the
        # data cannot see (k while theta ~ 0) get short steps instead of wild ones
        lam = 1e-4
        active: list[int] = []
        model: _LinearModel | None = None
        kept = 0  # steps in a row from the current model without a fresh Jacobian
        for it in range(1, self.max_iter + 1):
            if Jx is not None:
                model, Jx, kept = _LinearModel(Jx, window.gram(Jx), self.damping_floor, self.exact_qp), None, 0
            g = model.J.T @ r
            b = window.constraint_bounds(x)
            step = None
            for _ in range(20):
                try:
                    d, mult = model.step(lam, g, window.A, b, active)
                except QPError:
                    d = None
                if d is not None:
                    f_new, r_new, _ = window.evaluate(x + d, jacobian=False)
                    if np.isfinite(f_new) and (f_new <= f or not feasible):
                        step = d
                        break
                if kept:
                    break  # re-linearize at x before damping harder
                lam = max(lam * 8.0, 1e-8)
            if step is None:
                if kept:
                    Jx = window.evaluate(x, jacobian=True)[2]
                    continue
                window.store(x)
                return it, False, f"no decrease on steps {c0}-{c1} (damping {lam:.1e})"
            Jd = model.J @ step
            # the model's decrease of sum r^2: -(2 r'Jd + |Jd|^2)
            predicted = -(2.0 * (r @ Jd) + Jd @ Jd)
            ratio = (f - f_new) / max(predicted, 1e-300)
            feasible = True
            active = list(np.flatnonzero(mult > 0))
            small = (f - f_new) <= max(self.rtol * f, self.atol * problem.f_ref)
            x, f_prev, f, r = x + step, f, f_new, r_new
            problem.history.append((c0, it, f))
            if small and not kept:
                window.store(x)
                return it, True, f"converged: relative decrease {(f_prev - f) / max(f_prev, 1e-300):.1e}"
            if not small and abs(ratio - 1.0) <= self.reuse_tol and kept < self.max_reuse:
                kept += 1  # the model predicted this step well: keep it for the next
            else:
                Jx = window.evaluate(x, jacobian=True)[2]
            # trust the model more above 3/8 of its predicted decrease, less below 1/8
            if ratio > 0.375:
                lam = max(lam / 3.0, self.min_damping)
            elif ratio < 0.125:
                lam *= 4.0
        window.store(x)
        return self.max_iter, False, f"stopped after {self.max_iter} iterations on steps {c0}-{c1}"


class _LinearModel:
    """One linearization of a window: J, the lower triangle of J'J, its damped factorizations.

    The factorization of ``J'J + lam * damping`` is kept until ``lam`` changes,
    together with the QP's ``H^-1 a`` columns (the rows A are the window's own).
    """

    def __init__(self, J: np.ndarray, H_lower: np.ndarray, damping_floor: float, exact: bool):
        self.J = J
        self.exact = exact
        self.H = H_lower
        diag = np.diag(H_lower).copy()
        # Marquardt scaling by each variable's own curvature, floored so that
        # variables the data cannot see (k while theta ~ 0) still get damped
        self.damping = diag + damping_floor * max(float(diag.mean()), 1e-300)
        self.lam: float | None = None
        self.factor = None
        self.cache: dict[int, np.ndarray] = {}

    def step(self, lam: float, g: np.ndarray, A, b: np.ndarray, start: list[int]):
        """The QP step ``(d, multipliers)`` with damping ``lam``; :class:`QPError` if none."""
        if lam != self.lam:
            self.lam = None
            Hm = self.H.copy()
            Hm[np.diag_indices_from(Hm)] += lam * self.damping
            try:
                self.factor = cho_factor(Hm, lower=True, check_finite=False)
            except np.linalg.LinAlgError as exc:
                raise QPError("QP Hessian is not positive definite") from exc
            self.lam, self.cache = lam, {}
        # exact: a few block rounds, then the dual method; otherwise up to 40
        # rounds, then a QPError (a step too far: the caller damps harder)
        d, mult, _ = active_set_qp(None, g, A, b, start=start, factor=self.factor, cache=self.cache,
                                   exact=self.exact, max_rounds=8 if self.exact else 40)
        return d, mult


def causal_gram(J: np.ndarray, first_rows: np.ndarray, blocks: list[int]) -> np.ndarray:
    """Lower triangle (and diagonal blocks) of J'J for a J whose column j is 0 above row ``first_rows[j]``.

    ``blocks`` are the column block boundaries ``[0, ..., n]``. Block rows of
    the result need only the rows of J from their block's first nonzero row:
    for a causal Jacobian (lower triangular in time) that is about a third of
    the products of a dense J'J. The strict upper triangle outside the diagonal
    blocks is left 0 (``cho_factor(..., lower=True)`` reads only the lower one).
    """
    n = J.shape[1]
    H = np.zeros((n, n))
    for b0, b1 in zip(blocks[:-1], blocks[1:]):
        r = int(first_rows[b0:b1].min())
        H[b0:b1, :b1] = J[r:, b0:b1].T @ J[r:, :b1]
    return H


_WARM = False


def _warm_up(params: NMMParams) -> None:
    """Load the compiled kernels once per process, so that solve times exclude it (~1 s)."""
    global _WARM
    if not _WARM:
        n = 3
        simulate_jacobian(params, np.zeros(n), None, np.full(n, params.K0), np.full(n, params.B0),
                          np.zeros(n, dtype=np.int64))
        _WARM = True


class _Problem:
    """One trial's profile problem: the data, the constants and the current profile."""

    def __init__(self, params: NMMParams, trial: Trial, constraints: ProfileConstraints, h: float, n_groups: int):
        self.params = params
        self.trial = trial
        self.c = constraints
        self.h = h
        N = trial.n
        self.N = N
        self.k = np.empty(N)
        self.B = np.empty(n_groups)
        self.groups = np.arange(N) // constraints.interval_steps
        self.f_ref = 1.0
        self.k_start = 0.0
        self.n_groups = n_groups
        self.history: list = []

    def B_steps(self) -> np.ndarray:
        return self.B[self.groups]

    def run(self, k, B_steps, n_steps, k_cols, g_cols):
        return simulate_jacobian(self.params, self.trial.D, self.trial.target, k, B_steps, self.groups,
                                 dt=self.trial.dt, h=self.h, theta0=float(self.trial.theta[0]), n_steps=n_steps,
                                 k_cols=k_cols, g_cols=g_cols)

    def simulate(self) -> tuple[np.ndarray, bool]:
        theta, _, status = self.run(self.k, self.B_steps(), self.N - 1, (0, 0), (0, 0))
        return theta[: self.N], status == STATUS_OK


class _Window:
    """The steps ``[c0, c1)`` of a problem: variables ``x = (k[c0:c1], B[g0:g1])``.

    Stiffness outside the window is held. Bounds on k and B are boxes on x;
    the second differences (and first differences, when the k bounds do not
    already imply them) that involve a window step are general rows, counting
    the held values before ``c0`` so that smoothness runs on across windows.
    """

    def __init__(self, problem: _Problem, c0: int, c1: int, groups: tuple[int, int], rows: tuple[int, int]):
        self.p = problem
        self.c0, self.c1 = c0, c1
        self.g0, self.g1 = groups if problem.c.optimize_damping else (0, 0)
        self.r0, self.r1 = rows
        self.n = c1 - c0
        self.nb = self.g1 - self.g0
        c = problem.c
        self.lo = np.concatenate([np.full(self.n, c.k_min), np.full(self.nb, c.B_min)])
        self.hi = np.concatenate([np.full(self.n, c.k_max), np.full(self.nb, c.B_max)])
        # the difference stencils: second differences centred at i (i-1 >= 0,
        # i+1 < c1, i+1 >= c0) and, unless implied, first differences ending at i
        self._stencils = [(np.arange(max(c0 - 1, 1), c1 - 1), (-1, 0, 1), (1.0, -2.0, 1.0), c.ddk_max)]
        if not c.dk_implied:
            self._stencils.append((np.arange(max(c0, 1), c1), (-1, 0), (-1.0, 1.0), c.dk_max))
        self._rows = self._difference_rows()
        # rows A d <= b of every constraint on the step d: the same matrix at every x
        C, bound = self._rows
        self.A, _ = stack_rows(self.n + self.nb, self.lo, self.hi, C, -bound, bound)
        # first analysis sample each variable moves: k(i) acts from step i on and
        # B_g from its interval's first step, so theta(i + 1) is the first to feel them
        first_sample = np.concatenate([np.arange(c0, c1), np.arange(self.g0, self.g1) * c.interval_steps]) + 1
        self.first_rows = np.maximum(first_sample - self.r0, 0)
        self.blocks = sorted(set(range(0, self.n, 64)) | {self.n, self.n + self.nb})

    def _difference_rows(self):
        """Sparse rows of the difference constraints over the window and their bounds."""
        rows, cols, vals, bound = [], [], [], []
        r = 0
        for centres, offsets, weights, limit in self._stencils:
            for i in centres:
                for o, w in zip(offsets, weights):
                    if i + o >= self.c0:
                        rows.append(r)
                        cols.append(i + o - self.c0)
                        vals.append(w)
                bound.append(limit)
                r += 1
        C = sparse.csr_matrix((vals, (rows, cols)), shape=(r, self.n + self.nb))
        return C, np.array(bound)

    def x_from_profile(self) -> np.ndarray:
        return np.concatenate([self.p.k[self.c0:self.c1], self.p.B[self.g0:self.g1]])

    def box(self, x: np.ndarray):
        return self.lo - x, self.hi - x

    def general_rows(self, x: np.ndarray):
        """Rows ``cl <= C d <= cu`` for the step d, given the current x."""
        C, bound = self._rows
        k = self.p.k.copy()
        k[self.c0:self.c1] = x[: self.n]
        value = np.concatenate([sum(w * k[centres + o] for o, w in zip(offsets, weights))
                                for centres, offsets, weights, _ in self._stencils])
        return C, -bound - value, bound - value

    def evaluate(self, x: np.ndarray, *, jacobian: bool):
        """SSE over the window's rows, residual and Jacobian w.r.t. x."""
        p = self.p
        k = p.k.copy()
        k[self.c0:self.c1] = x[: self.n]
        B = p.B.copy()
        B[self.g0:self.g1] = x[self.n:]
        n_steps = min(self.r1, p.N) - 1  # theta up to the last fitted sample
        cols_k = (self.c0, self.c1) if jacobian else (0, 0)
        cols_g = (self.g0, self.g1) if jacobian else (0, 0)
        theta, jac, status = p.run(k, B[p.groups], n_steps, cols_k, cols_g)
        if status != STATUS_OK:
            return float("inf"), None, None
        r1 = min(self.r1, theta.size)
        r = theta[self.r0:r1] - p.trial.theta[self.r0:r1]
        f = float(r @ r)
        if not jacobian:
            return f, r, None
        return f, r, jac[self.r0:r1]

    def constraint_bounds(self, x: np.ndarray) -> np.ndarray:
        """Right-hand sides b of the rows ``self.A d <= b`` on the step d, given the current x."""
        lo, hi = self.box(x)
        _, cl, cu = self.general_rows(x)
        return stack_bounds(lo, hi, cl, cu)

    def constraint_rows(self, x: np.ndarray):
        """All constraints on the step d as one-sided rows ``A d <= b``."""
        return self.A, self.constraint_bounds(x)

    def is_feasible(self, x: np.ndarray, tol: float = 1e-9) -> bool:
        return bool(np.all(self.constraint_bounds(x) >= -tol))

    def gram(self, J: np.ndarray) -> np.ndarray:
        """Lower triangle of J'J for this window's causal Jacobian (:func:`causal_gram`)."""
        return causal_gram(J, self.first_rows, self.blocks)

    def start_feasibly(self, level_goal: float) -> None:
        """Start the window from where the held stiffness before it leaves off.

        k returns towards ``level_goal`` (the trial's constant stiffness) along
        the fastest path whose second differences stay within k'' (a braking
        curve), so the start meets the difference rows across the boundary and
        a wild last value of the previous window is not carried on.
        """
        c0 = self.c0
        if c0 < 2:
            return
        c = self.p.c
        k = self.p.k
        level, slope = k[c0 - 1], k[c0 - 1] - k[c0 - 2]
        for j in range(c0, self.c1):
            gap = level_goal - level
            wanted = np.sign(gap) * np.sqrt(2.0 * c.ddk_max * abs(gap))
            slope += np.clip(wanted - slope, -c.ddk_max, c.ddk_max)
            level = float(np.clip(level + slope, c.k_min, c.k_max))
            k[j] = level

    def store(self, x: np.ndarray) -> None:
        self.p.k[self.c0:self.c1] = x[: self.n]
        self.p.B[self.g0:self.g1] = x[self.n:]
