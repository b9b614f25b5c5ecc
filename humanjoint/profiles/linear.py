"""Profile problems linear in k and B: each window one penalized least-squares solve, a QP where it breaks a row.

A paradigm whose prediction is linear in the profile (the impedance's torque
``p k + ω B + held parts``; docs/methods/position.md) poses, per window::

    min  |y - p k - ω B_j|^2 + λ |L k|^2      s.t. the Chapter 4 rows (:mod:`.constraints`)

and gives only its window solve (:meth:`LinearProfileProblem.solve_window`):
the unconstrained minimizer and its inverse curvature (an
:class:`~.qp.HInverse`). The rest is written here once for every such
paradigm: the schedule's windows (:mod:`.schedules`, state carried across
them), the constraints -- where the unconstrained minimizer already meets
them it is the answer, untouched; else the QP in the step from it on the same
``H^-1`` by the method's backend (:data:`~.backends.BACKENDS`), then
:data:`FALLBACK_BACKEND` if that fails -- the SSE the regularizations search
on, and the band ``k ± z σ sqrt(f diag (H^-1)_kk)`` (:func:`~.base.band`), the
posterior SD under the Gaussian reading of the penalty with the noise variance
widened by ``f``, the long-run variance factor of the score ``p x residual``
(:mod:`.longrun`; ``f = 1`` with the smoothing's ``band="white"``). It ignores
active constraints and the uncertainty of the parts the problem holds fixed. A window may also carry coefficients no constraint bounds
(:attr:`WindowSolve.free`, the impedance's background spline), which add
``offset_of(free)`` to the prediction: they join x in the QP with columns but
no rows, and the run returns what they add (``offset``).
"""

from __future__ import annotations

import math
import time
from abc import abstractmethod
from dataclasses import dataclass, field

import numpy as np

from .. import status as st
from .backends import BACKENDS
from .base import ProfileProblem, ProfileResult, Smoothing, band
from .constraints import WindowRows, violations
from .qp import HInverse, QPError
from .schedules import Window, interval_groups

#: Who solves a window's QP when the method's backend fails (one of :data:`~.backends.BACKENDS`).
FALLBACK_BACKEND = "osqp"


@dataclass
class WindowSolve:
    """One window's solution: ``x = (k, B)`` of its steps and intervals and the curvature it was solved with.

    Attributes
    ----------
    k : ndarray (n,)               the window's stiffness [N m/rad]
    B : ndarray (nb,)              its intervals' damping [N m s/rad] (empty when B is held)
    inverse : HInverse             ``H^-1`` over x = (k, B, free) of the window's objective (its normal matrix)
    free : ndarray (nf,)           unconstrained coefficients beside k and B (the impedance's background spline)
    offset_of : callable or None   ``free -> (n,)``: what they add to the window's prediction [signal unit]
    """

    k: np.ndarray
    B: np.ndarray
    inverse: HInverse
    #: the normal matrix itself, sparse or dense, for the solver libraries (``hessian()``)
    hessian_of: object = None
    #: a variance of k per step, ``diag((H^-1)_kk)`` (``k_variance()``)
    variance_of: object = None
    extra: dict = field(default_factory=dict)
    free: np.ndarray = field(default_factory=lambda: np.zeros(0))
    offset_of: object = None

    def offset(self, free: np.ndarray | None = None) -> np.ndarray:
        """What the free coefficients (default the solve's) add to the prediction on the window's steps."""
        if self.offset_of is None:
            return np.zeros(self.k.size)
        return np.asarray(self.offset_of(self.free if free is None else free), dtype=float)

    def k_variance(self) -> np.ndarray:
        return self.variance_of()


class _WindowQP:
    """The model a QP backend solves (:class:`humanjoint.profiles.qp.ActiveSet`): the window's own ``H``."""

    exact = True

    def __init__(self, solved: WindowSolve):
        self.solved = solved
        self.state: dict = {}
        self.x0 = None  # the step from the unconstrained minimizer starts at 0

    def inverse(self, lam: float) -> HInverse:
        return self.solved.inverse

    def hessian(self, lam: float):
        return self.solved.hessian_of()


class LinearProfileProblem(ProfileProblem):
    """A profile problem linear in k and B: the paradigm-free part of the impedance's and of any such paradigm's.

    A subclass sets ``N``, ``c`` (per-step constraints), ``dt``, ``B0`` (the
    damping held when B is not optimized) and implements :meth:`solve_window`,
    :meth:`residual` and :meth:`model`.
    """

    capabilities = frozenset({"noise_variance", "weighted_sse"})
    B0: float = 0.0

    @abstractmethod
    def solve_window(self, window: Window, lam: float, held: tuple[float, ...]) -> WindowSolve:
        """The unconstrained minimizer of the window's penalized least squares at weight ``lam``; ``held`` the
        (up to two) k values before it, which the penalty reaches back to."""

    @abstractmethod
    def residual(self, k: np.ndarray, B_steps: np.ndarray) -> np.ndarray:
        """Data less prediction over the whole trial for the profile ``k``, ``B_steps`` [signal unit]."""

    @abstractmethod
    def model(self, resid: np.ndarray) -> np.ndarray:
        """The prediction of the measured signal given the residual (data - residual) [signal unit]."""

    def stiffness_input(self) -> np.ndarray | None:
        """The signal k multiplies in the prediction, per step (the impedance's perturbation p): the score of
        the band's long-run variance factor is it times the residual (:mod:`.longrun`). None (a problem that
        does not say): the band takes the noise as white, and its message says so."""
        return None

    # ---- the windows ------------------------------------------------------------------
    def groups(self) -> np.ndarray:
        """The interval of every step (read-only); kept, since every window solve of the interval method asks."""
        key = (self.N, self.c.interval_steps)
        cached = getattr(self, "_groups", None)
        if cached is None or cached[0] != key:
            groups = interval_groups(*key)
            groups.setflags(write=False)
            object.__setattr__(self, "_groups", cached := (key, groups))
        return cached[1]

    def _enforce(self, solved: WindowSolve, w: Window, k: np.ndarray, held, backend: str):
        """The window's QP from its unconstrained minimizer: (k, B, free, status, message)."""
        c = self.c
        rows = WindowRows(c, w.c0, w.c1, solved.B.size, solved.free.size)
        x = np.concatenate([solved.k, solved.B, solved.free])
        nk, nkb = solved.k.size, solved.k.size + solved.B.size
        full = k.copy()
        full[w.c0:w.c1] = solved.k
        b = rows.bounds(full, x)
        zero = np.zeros(x.size)
        failures = []
        for name in dict.fromkeys([backend, FALLBACK_BACKEND]):
            try:
                d, _ = BACKENDS.create(name).solve(_WindowQP(solved), 0.0, zero, rows.A, b, [])
            except QPError as exc:
                failures.append(f"{name}: {exc}")
                continue
            xn = x + d
            kn, Bn, fn = xn[:nk], xn[nk:nkb], xn[nkb:]
            if not violations(kn, Bn, c, held, tol=1e-7):
                note = name.replace("_", " ")
                return kn, Bn, fn, st.OK, note if not failures else f"{note} ({'; '.join(failures)})"
            failures.append(f"{name}: a solution off the constraints")
        return (solved.k, solved.B, solved.free, st.FAILED,
                "no QP backend met the constraints: " + "; ".join(failures))

    def run(self, method, lam: float, *, enforce: bool = False, keep: bool = False) -> dict:
        """The profile at weight ``lam`` by ``method``'s schedule; constraints enforced with ``enforce``, the
        band's variance kept with ``keep``. Returns ``k B B_steps offset model sse status message solves
        free [var]``, ``offset`` what the windows' free coefficients add to the prediction (zero without any),
        ``free`` those coefficients, a vector per window."""
        c, n = self.c, self.N
        windows = method.schedule.windows(n, c.interval_steps, self.lag)
        k, B_steps, offset = np.empty(n), np.empty(n), np.zeros(n)
        var = np.empty(n) if keep else None
        Bs, statuses, messages, frees = [], [], [], []
        for w in windows:
            held = tuple(float(v) for v in k[max(w.c0 - 2, 0):w.c0])
            solved = self.solve_window(w, lam, held)
            kw, Bw, fw, status, message = solved.k, solved.B, solved.free, st.OK, ""
            if enforce and violations(kw, Bw, c, held):
                kw, Bw, fw, status, message = self._enforce(solved, w, k, held, method.qp_backend)
            k[w.steps] = kw
            offset[w.steps] = solved.offset(fw)
            frees.append(np.asarray(fw, dtype=float))
            B_steps[w.steps] = Bw[self.groups()[w.steps] - w.groups[0]] if Bw.size else self.B0
            Bs += list(Bw) if Bw.size else [self.B0]
            statuses.append(status)
            if message:
                messages.append(message)
            if keep:
                var[w.steps] = solved.k_variance()
        resid = self.residual(k, B_steps) - offset
        worst = next((s for s in (st.FAILED, st.NOT_CONVERGED) if s in statuses), st.OK)
        if method.schedule.whole:
            message = messages[0] if messages else ""
        else:
            message = f"{len(messages)} window(s) constrained: {messages[0]}" if messages else ""
        out = {"k": k, "B": np.array(Bs), "B_steps": B_steps, "offset": offset, "model": self.model(resid), "resid": resid,
               "sse": float(resid @ resid), "status": worst, "message": message, "solves": len(windows),
               "free": frees}
        if keep:
            out["var"] = var
        return out

    def extras(self, out: dict) -> dict:
        """What the problem adds to its :class:`~.base.ProfileResult` from a :meth:`run` (``ProfileResult.extras``)."""
        return {}

    # ---- what the regularizations ask -----------------------------------------------------
    def sse(self, method, weight: float) -> float:
        return self.run(method, weight)["sse"]

    def fit(self, method, smoothing: Smoothing | None = None) -> ProfileResult:
        """The profile at the chosen weight, constraints enforced, with its band at the smoothing's level."""
        smoothing = smoothing or Smoothing(weight=0.0, started=time.perf_counter())
        lam = float(smoothing.weight or 0.0)
        out = self.run(method, lam, enforce=True, keep=True)
        noise_var = float(smoothing.noise_var)
        band_note, noise = "", {}
        if math.isfinite(noise_var):
            factor = 1.0
            x = self.stiffness_input() if smoothing.band == "long_run" else None
            score = None if x is None else np.asarray(x, dtype=float) * out["resid"]
            if score is not None and np.ptp(score) > 0:
                from .longrun import long_run_factor

                long_run = long_run_factor(score)
                factor, band_note = long_run.factor, "band: " + long_run.describe()
                noise = {"band_factor": long_run.factor, "band_lags": long_run.lags}
            elif smoothing.band == "long_run":
                why = "the problem names no stiffness input" if x is None else "the residual leaves no score"
                band_note = f"band: the noise taken as white ({why})"
            k_lo, k_hi = band(out["k"], np.sqrt(out["var"]), smoothing.level, self.c,
                              sigma=math.sqrt(max(noise_var * factor, 0.0)))
        else:
            k_lo = k_hi = None
        msg = "; ".join(m for m in (smoothing.message, out["message"], band_note) if m)
        return ProfileResult(k=out["k"], B=out["B"], B_steps=out["B_steps"], model=out["model"], sse=out["sse"],
                             status=out["status"], iterations=smoothing.solves + 1,
                             seconds=time.perf_counter() - smoothing.started, message=msg, k_lo=k_lo, k_hi=k_hi,
                             lam=lam, noise_var=noise_var, extras=self.extras(out), noise=noise)
