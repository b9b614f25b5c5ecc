"""Closed-loop refit of a law's coefficients (thesis Section 5.3.3, the ``nlinfit`` on stacked errors).

The coefficients minimize the NMM's SSE (Eq. 2.1) summed over the training
trials, with the law running inside the simulation as docs/model.md says: it reads
the model's own theta, omega, alpha and the measured D, D', D'' one analysis
step old, and its output is clipped to the stiffness bounds. The solver is
:func:`scipy.optimize.least_squares` (trust-region reflective) on the stacked
residual ``theta_NMM - theta_data`` of all training trials, with a
finite-difference Jacobian (one simulation of every trial per coefficient per
iteration, about 1 ms each).

The coefficients are solved for in scaled form ``b_j = c_j s_j`` with ``s_j``
the RMS of term j over the training data, so that every unknown is "N m/rad of
stiffness swing" and the solver's steps are balanced across terms whose SI
coefficients differ by many orders of magnitude.

A law whose simulation leaves the angle range on a training trial is
``diverged``; one whose output sits on a stiffness bound for some steps is
``pinned``. Neither is ever reported as ``ok``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .. import signals as _signals
from .. import status as st
from ..fit.lsq import least_squares_fit, standard_errors
from ..io.trial import Trial
from ..nmm import NMMParams, StiffnessLaw
from ..nmm.kernel import STATUS_DIVERGED, simulate_kernel
from ..nmm.params import K_MAX, K_MIN, SIMULATION_DT
from ..nmm.simulator import THETA_LIMIT, law_arrays, substeps_per_step
from .library import design, lagged, trial_signals

#: Evaluation limit per coefficient (``max_nfev`` of the solver is this times p).
NFEV_PER_COEFFICIENT = 40


class ClosedLoop:
    """One trial prepared for many closed-loop runs of different laws.

    Exactly :func:`humanjoint.fit.simulate.simulate_trial` with a law (the
    shared convention: from rest at the first measured angle, the law reading
    the measured D, D', D'' one analysis step old, the subject's damping), with
    the inputs resampled to the simulation step once instead of on every run:
    a refit simulates the same trials hundreds of times, and the resampling is
    about 40 % of a run's time.
    """

    def __init__(self, params: NMMParams, trial: Trial, *, k_bounds: tuple[float, float] = (K_MIN, K_MAX),
                 h: float = SIMULATION_DT) -> None:
        self.params, self.trial = params, trial
        dt = trial.dt
        self.S = substeps_per_step(dt, h)
        self.h = h
        N = trial.n
        t_in = np.arange(N) * dt
        t_sub = np.arange(N * self.S) * h
        self.D_sub = np.ascontiguousarray(_signals.resample_linear(t_in, trial.D, t_sub))
        self.target_sub = np.ascontiguousarray(_signals.resample_hold(t_in, trial.target, t_sub))
        self.k_base = np.zeros(N)
        self.B_steps = np.full(N, float(params.B0))
        self.signals4 = np.zeros((N, 4))
        self.signals4[:, :3] = trial.law_signals
        self.signals4[:, 3] = _signals.resample_hold(t_in, trial.target, t_in)
        self.k_bounds = (float(k_bounds[0]), float(k_bounds[1]))
        self.N = N

    def run(self, law: StiffnessLaw) -> tuple[np.ndarray, bool, int]:
        """theta [rad] on the analysis grid (NaN after a divergence), ok, steps pinned to a bound."""
        p = self.params
        exps, coefs = law_arrays(law)
        out = [np.empty(self.N) for _ in range(5)]
        status, _, n_pinned = simulate_kernel(
            self.D_sub, self.target_sub, self.S, self.k_base, self.B_steps, exps, coefs, self.signals4, 1,
            p.J, p.Kp, p.Ki, p.Kd, p.G, p.w_p, p.w_v, int(round(p.tau_p / self.h)), int(round(p.tau_v / self.h)),
            self.h, float(self.trial.theta[0]), 0.0, self.k_bounds[0], self.k_bounds[1], float(THETA_LIMIT), *out)
        return out[0], status != STATUS_DIVERGED, int(n_pinned)


@dataclass(frozen=True)
class LawScore:
    """A law simulated on trials: per-trial SSE and the worst status among them."""

    sse: np.ndarray          # shape (n_trials,) [rad^2]; inf where diverged
    n_pinned: np.ndarray     # shape (n_trials,): steps on a stiffness bound
    status: str              # ok, pinned or diverged

    @property
    def total(self) -> float:
        return float(np.sum(self.sse))


def law_status(diverged: bool, n_pinned: int) -> str:
    """``diverged`` over ``pinned`` over ``ok``."""
    if diverged:
        return st.DIVERGED
    if n_pinned:
        return st.PINNED
    return st.OK


def _loops(cases, k_bounds=(K_MIN, K_MAX)) -> list[ClosedLoop]:
    return [c if isinstance(c, ClosedLoop) else ClosedLoop(*c, k_bounds=k_bounds) for c in cases]


def score_law(law: StiffnessLaw, cases) -> LawScore:
    """Simulate ``law`` on each (subject constants, trial) -- or :class:`ClosedLoop` -- and score it."""
    sse, pinned, diverged = [], [], False
    for loop in _loops(cases, (law.k_min, law.k_max)):
        theta, ok, n_pinned = loop.run(law)
        sse.append(float(np.sum((theta - loop.trial.theta) ** 2)) if ok else float("inf"))
        pinned.append(n_pinned)
        diverged |= not ok
    return LawScore(np.array(sse), np.array(pinned), law_status(diverged, int(np.sum(pinned))))


@dataclass(frozen=True)
class RefitResult:
    """Outcome of a closed-loop refit.

    Attributes
    ----------
    law : StiffnessLaw
        The refitted law (SI coefficients).
    stderr : ndarray
        Gauss-Newton standard errors of the SI coefficients (NaN if not
        identifiable); they assume independent residuals, so are lower bounds.
    score : LawScore
        Per-trial SSE of the refitted law.
    status : str
        ``ok``, ``pinned``, ``diverged``, ``not_converged`` or ``failed``.
    nfev : int
        Evaluations of the stacked residual (one simulation of every trial each).
    message : str
    """

    law: StiffnessLaw
    stderr: np.ndarray
    score: LawScore
    status: str
    nfev: int
    message: str = ""

    @property
    def sse(self) -> float:
        return self.score.total


def term_scales(terms: Sequence[str], cases) -> np.ndarray:
    """RMS of each term over the training trials (signals one step old); 1 for the constant."""
    trials = [c.trial if isinstance(c, ClosedLoop) else c[1] for c in cases]
    rows = np.vstack([lagged(trial.theta, trial_signals(trial))[1] for trial in trials])
    X = design(terms, rows)
    scale = np.sqrt(np.mean(X**2, axis=0))
    return np.where(scale > 0, scale, 1.0)


def refit(terms: Sequence[str], start: Sequence[float], cases: Sequence[tuple[NMMParams, Trial]], *,
          k_bounds: tuple[float, float] = (K_MIN, K_MAX), max_nfev: int | None = None) -> RefitResult:
    """Coefficients of ``terms`` minimizing the SSE summed over ``cases`` with the law in the loop.

    Parameters
    ----------
    terms : sequence of str
        The law's terms.
    start : sequence of float
        Starting SI coefficients, one per term.
    cases : sequence of (NMMParams, Trial) or of ClosedLoop
        Each training trial with its subject's constants (the damping B0 and
        every other constant; the law replaces the stiffness K0).
    k_bounds : (float, float)
        Bounds the law's output is clipped to [N m/rad] (Eq. 4.3).
    max_nfev : int, optional
        Residual evaluations allowed; ``NFEV_PER_COEFFICIENT * p`` by default.

    Returns
    -------
    RefitResult
    """
    terms = list(terms)
    cases = list(cases)
    if not cases:
        raise ValueError("refit: no training trials")
    p = len(terms)
    lo, hi = k_bounds
    cases = _loops(cases, k_bounds)
    scale = term_scales(terms, cases)
    x0 = np.asarray(start, dtype=float) * scale
    n = sum(loop.N for loop in cases)

    def law_of(x) -> StiffnessLaw:
        return StiffnessLaw(tuple(terms), tuple(np.asarray(x) / scale), lo, hi)

    def residual(x) -> np.ndarray:
        law = law_of(x)
        parts = []
        for loop in cases:
            r = loop.run(law)[0] - loop.trial.theta
            parts.append(np.where(np.isfinite(r), r, THETA_LIMIT))
        return np.concatenate(parts)

    fit = least_squares_fit(residual, x0, jac="2-point", x_scale=1.0, max_nfev=max_nfev or NFEV_PER_COEFFICIENT * max(p, 1))
    if fit.jac is None:  # the solver stopped on an error
        law = law_of(x0)
        return RefitResult(law, np.full(p, np.nan), score_law(law, cases), st.FAILED, 0, fit.message)
    law = law_of(fit.x)
    score = score_law(law, cases)
    status = score.status if score.status != st.OK else fit.status
    stderr = standard_errors(fit.jac, score.total, n) / scale if np.isfinite(score.total) else np.full(p, np.nan)
    return RefitResult(law, stderr, score, status, fit.nfev, fit.message)
