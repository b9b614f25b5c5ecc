"""The k(t) / B profile problem of thesis Section 4.3 and the optimizers' shared contract.

Problem (Eq. 4.14 with the damping of Eq. 4.15)::

    min  sum_i (theta_NMM(i) - theta_data(i))^2
    s.t. k_min <= k(i) <= k_max                     (Eq. 4.3)
         |k(i) - k(i-1)| <= k'                       (Eq. 4.4)
         |k(i-1) - 2 k(i) + k(i+1)| <= k''           (Eq. 4.9)
         B_min <= B_j <= B_max, B piecewise constant over intervals (Eq. 4.15)

Every optimizer solves it by the same Gauss-Newton iteration with exact
Jacobians (:mod:`humanjoint.nmm.sensitivity`) on a window of steps; they differ
in the windows (:class:`IntervalOptimizer`: the thesis's 1 s intervals one
after another, :class:`FullTrialOptimizer`: all steps at once).

The Gauss-Newton step is a QP in the variables ``z = (k_0, k_1 - k_0,
second differences, B)``: in them the second-difference and damping bounds are
boxes, handled exactly by projected Newton; the k bounds (and the first-
difference bounds when they are not implied by the k bounds) are general rows,
handled by an augmented Lagrangian that stays idle while they are slack.
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np
from scipy import sparse

from ... import status as st
from ...nmm import NMMParams
from ...nmm.kernel import STATUS_OK
from ...nmm.sensitivity import simulate_jacobian
from ..trial import Trial
from .qp import QPError, active_set_qp, stack_rows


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
                 h: float = 0.001):
        if not isinstance(constraints, ProfileConstraints):
            raise ValueError("constraints must be a ProfileConstraints")
        if int(max_iter) != max_iter or max_iter < 1:
            raise ValueError(f"max_iter must be a positive integer, got {max_iter!r}")
        for name, value in (("rtol", rtol), ("atol", atol), ("min_damping", min_damping),
                            ("damping_floor", damping_floor)):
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
        the SSE is retried with more damping.
        """
        window = _Window(problem, c0, c1, groups, rows)
        window.start_feasibly(problem.k_start)
        x = window.x_from_profile()
        feasible = window.is_feasible(x)
        f, r, Jx = window.evaluate(x, jacobian=True)
        if not np.isfinite(f):
            return 0, False, f"the start profile diverges on steps {c0}-{c1}"
        # Levenberg damping lam * mean(diag H) * I: directions the data cannot see
        # (k while theta ~ 0) get short steps instead of wild ones
        lam = 1e-4
        n = x.size
        active: list[int] = []
        for it in range(1, self.max_iter + 1):
            g = Jx.T @ r
            H = Jx.T @ Jx
            diag = np.diag(H).copy()
            # Marquardt scaling by each variable's own curvature, floored so that
            # variables the data cannot see (k while theta ~ 0) still get damped
            damping = diag + self.damping_floor * max(float(diag.mean()), 1e-300)
            A, b = window.constraint_rows(x)
            accepted = False
            for _ in range(20):
                Hm = H.copy()
                Hm[np.diag_indices(n)] += lam * damping
                try:
                    d, mult, _ = active_set_qp(Hm, g, A, b, start=active)
                except QPError:
                    lam = max(lam * 8.0, 1e-8)
                    continue
                predicted = -(g @ d + 0.5 * d @ (H @ d))
                x_new = x + d
                f_new = window.evaluate(x_new, jacobian=False)[0]
                if np.isfinite(f_new) and (f_new <= f or not feasible):
                    ratio = (f - f_new) / max(predicted, 1e-300)
                    accepted = True
                    break
                lam = max(lam * 8.0, 1e-8)
            if not accepted:
                window.store(x)
                return it, False, f"no decrease on steps {c0}-{c1} (damping {lam:.1e})"
            feasible = True
            active = list(np.flatnonzero(mult > 0))
            done = (f - f_new) <= max(self.rtol * f, self.atol * problem.f_ref)
            x, f_prev = x_new, f
            f, r, Jx = window.evaluate(x, jacobian=not done)
            problem.history.append((c0, it, f))
            if ratio > 0.75:
                lam = max(lam / 3.0, self.min_damping)
            elif ratio < 0.25:
                lam *= 4.0
            if done:
                window.store(x)
                return it, True, f"converged: relative decrease {(f_prev - f) / max(f_prev, 1e-300):.1e}"
        window.store(x)
        return self.max_iter, False, f"stopped after {self.max_iter} iterations on steps {c0}-{c1}"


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
        self._rows = self._difference_rows()

    def _difference_rows(self):
        """Sparse rows of the difference constraints over the window and their bounds."""
        c = self.p.c
        c0, c1, n = self.c0, self.c1, self.n
        rows, cols, vals, bound = [], [], [], []
        r = 0
        # second differences centred at i, needing i-1 >= 0 and i+1 < c1, with i+1 >= c0
        for i in range(max(c0 - 1, 1), c1 - 1):
            for j, w in ((i - 1, 1.0), (i, -2.0), (i + 1, 1.0)):
                if j >= c0:
                    rows.append(r)
                    cols.append(j - c0)
                    vals.append(w)
            bound.append(c.ddk_max)
            r += 1
        self._dd_centres = np.arange(max(c0 - 1, 1), c1 - 1)
        if not c.dk_implied:
            for i in range(max(c0, 1), c1):
                for j, w in ((i - 1, -1.0), (i, 1.0)):
                    if j >= c0:
                        rows.append(r)
                        cols.append(j - c0)
                        vals.append(w)
                bound.append(c.dk_max)
                r += 1
        C = sparse.csr_matrix((vals, (rows, cols)), shape=(r, n + self.nb))
        return C, np.array(bound)

    def x_from_profile(self) -> np.ndarray:
        return np.concatenate([self.p.k[self.c0:self.c1], self.p.B[self.g0:self.g1]])

    def box(self, x: np.ndarray):
        return self.lo - x, self.hi - x

    def general_rows(self, x: np.ndarray):
        """Rows ``cl <= C d <= cu`` for the step d, given the current x."""
        c = self.p.c
        C, bound = self._rows
        k = self.p.k.copy()
        k[self.c0:self.c1] = x[: self.n]
        i = self._dd_centres
        values = [k[i - 1] - 2 * k[i] + k[i + 1]]
        if not c.dk_implied:
            j = np.arange(max(self.c0, 1), self.c1)
            values.append(k[j] - k[j - 1])
        value = np.concatenate(values)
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

    def constraint_rows(self, x: np.ndarray):
        """All constraints on the step d as one-sided rows ``A d <= b``."""
        lo, hi = self.box(x)
        C, cl, cu = self.general_rows(x)
        return stack_rows(x.size, lo, hi, C, cl, cu)

    def is_feasible(self, x: np.ndarray, tol: float = 1e-9) -> bool:
        A, b = self.constraint_rows(x)
        return bool(np.all(A @ np.zeros(x.size) <= b + tol))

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
