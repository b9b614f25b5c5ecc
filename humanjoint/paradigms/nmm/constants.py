"""Constant-parameter fits of the NMM to trials (thesis Sections 2.6, 3.2; docs/model.md, "Scores").

Two fits share one solver:

* :func:`fit_constant` - some NMM constants (by default the stiffness ``K0``)
  of one trial, the rest held: the "constant stiffness optimized for that same
  trial" whose SSE every later improvement is measured against (Section 5.4);
* :func:`fit_subject_constants` - a subject's constants (by default ``K0``,
  ``B0``, ``G``) fitted jointly to all of its step trials, so that the NMM
  matches the subject's step response (Section 2.6.1, Fig. 2.5).

Both minimize the SSE of Eq. 2.1, ``sum_i (theta_NMM(i) - theta_data(i))^2`` on
the analysis grid, with :func:`scipy.optimize.least_squares` (trust-region
reflective, bounded) on the residual ``theta_NMM - theta_data`` [rad]; one
residual costs one simulation (about 1 ms for a 20 s trial), the Jacobian is
taken by central differences.

Failure is reported, never hidden: :attr:`ConstantFit.status` is
``not_converged`` when the solver hit its evaluation limit, ``diverged`` when
the model at the returned constants leaves the plausible angle range,
``at_bound`` when a constant ended on a bound of its search range (the value
is the range's, not the data's), ``not_identifiable`` when the data do not
separate the free constants, ``failed`` when the solver could not run; only
``ok`` fits carry an SSE.

Delays: the simulator rounds ``tau_p`` and ``tau_v`` to whole simulation
steps (1 ms), so the SSE is piecewise constant in them and a gradient solver
cannot move them. A delay that is free is fitted by a **1-D profile search**
over the step grid -- every 20 ms across its range, then every 5 ms and every
1 ms around the best -- with the other constants held, alternating with the gradient fit of
the continuous constants until the delays stop moving (at most
:data:`DELAY_ROUNDS` rounds). Its standard error and its column of the
identifiability check come from a central difference of the residual over
:data:`DELAY_STEP_S` on each side.

Identifiability (:func:`identifiability`): the correlation matrix of the
estimates, ``cov / sqrt(diag cov diag cov')`` with ``cov = (J'J)^-1`` of the
residual's Jacobian at the fit. A pair correlated beyond
:data:`MAX_CORRELATION`, or a singular ``J'J``, means the data determine only
a combination of those constants: the fit is ``not_identifiable``.
:func:`humanjoint.paradigms.nmm.free.choose_free` uses the same test to decide which constants a subject's
data can identify, adding candidates one at a time.

Uncertainty: the standard errors are the usual Gauss-Newton ones at the
optimum, ``cov = s^2 (J^T J)^-1`` with ``s^2 = SSE / (n - p)`` and ``J`` the
Jacobian of the residual. They assume independent residuals; the residual of
a 50 Hz trial is strongly autocorrelated (and the model is only an
approximation of the subject), so they are a lower bound on the real
uncertainty and are best read relatively (which constant a trial pins down,
which it does not). A constant that ends on a bound has no standard error
(NaN).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ... import status as st
from ...io.trial import Trial
from ...nmm import NMMParams
from ...nmm.params import K_MAX, K_MIN, SIMULATION_DT
from ...nmm.simulator import THETA_LIMIT
from .delays import DELAY_COARSE_S, _delay_search, _delay_steps, step_search  # noqa: F401 (step_search: public here)
from .lsq import least_squares_fit, standard_errors
from .simulate import simulate_trial

#: Default search ranges of the constants a fit may free (NMMParams names, SI units).
#: K0: the stiffness bounds of thesis Eq. 4.3; G: the range Section 3.2.1 found
#: stable (0.25-40); the others: wide physical ranges, documented in config/README.md.
DEFAULT_BOUNDS: dict[str, tuple[float, float]] = {
    "K0": (K_MIN, K_MAX),
    "B0": (0.0, 10.0),
    "G": (0.25, 40.0),
    "Kp": (0.0, 100.0),
    "Ki": (0.0, 100.0),
    "Kd": (0.0, 10.0),
    "w_p": (0.0, 1.0),
    "w_v": (0.0, 1.0),
    "J0": (0.005, 1.0),
    # delays [s]: the proprioceptive and visual ranges of thesis Section 2.4.3 (140-200 ms,
    # 300-450 ms), widened by half on each side
    "tau_p": (0.07, 0.30),
    "tau_v": (0.15, 0.60),
}
#: Delays: rounded to whole simulation steps, fitted by a 1-D profile search (module docstring).
DELAYS = ("tau_p", "tau_v")
#: Constants a fit can free (body height and mass are measured, not fitted).
FITTABLE = tuple(DEFAULT_BOUNDS)
#: Largest |correlation| of two estimates that still counts as identified: r^2 = 0.99, a variance
#: inflation of 100, i.e. each standard error ten times what it would be were the other known.
MAX_CORRELATION = 0.995
#: Alternations of the gradient fit and the delay search at most (they stop when the delays do not move).
DELAY_ROUNDS = 3
#: Half-width of the central difference of the residual in a delay [s] (a few simulation steps).
DELAY_STEP_S = 0.005
#: Evaluation limit per free constant (the solver's ``max_nfev`` is this times p).
NFEV_PER_PARAMETER = 100


@dataclass(frozen=True)
class ConstantFit:
    """Outcome of a constant-parameter fit.

    Attributes
    ----------
    params : NMMParams
        The constants with the free ones at their fitted values.
    values : dict
        Free constant name -> fitted value (SI units, e.g. ``K0`` [N m/rad]).
    stderr : dict
        Free constant name -> standard error (NaN at a bound or when the
        Jacobian is singular; see the module docstring for what it assumes).
    sse : float
        Eq. 2.1 at the fitted constants [rad^2], summed over all trials fitted;
        NaN unless ``status == "ok"``.
    status : str
        A label of :mod:`humanjoint.status`: ``ok``, ``not_converged``,
        ``diverged`` or ``failed``.
    nfev : int
        Residual evaluations (simulations of every trial) the solver made,
        those of the finite-difference Jacobian included.
    message : str
        The solver's message, plus any bound the fit ended on.
    at_bound : tuple of str
        Free constants that ended on a bound of their search range.
    n_samples : int
        Residual length (analysis samples over all trials fitted).
    """

    params: NMMParams
    values: dict
    stderr: dict
    sse: float
    status: str
    nfev: int
    message: str
    at_bound: tuple[str, ...] = field(default=())
    n_samples: int = 0
    #: |correlation| matrix of the free constants' estimates (order of ``values``); NaN when singular
    correlation: np.ndarray | None = None

    @property
    def ok(self) -> bool:
        return self.status == st.OK


def resolve_bounds(free: Sequence[str], bounds: Mapping | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds of the free constants, ``bounds`` overriding :data:`DEFAULT_BOUNDS`.

    Raises
    ------
    ValueError
        For a constant that cannot be fitted, an empty or reversed range, or a
        stiffness range outside [K_MIN, K_MAX] (the simulator's bounds).
    """
    free = tuple(free)
    if not free:
        raise ValueError("free: name at least one NMM constant to fit")
    if len(set(free)) != len(free):
        raise ValueError(f"free: {list(free)} names a constant twice")
    bounds = dict(bounds or {})
    unknown = sorted(set(free) - set(FITTABLE))
    if unknown:
        raise ValueError(f"free: cannot fit {unknown}; fittable NMM constants are {list(FITTABLE)}")
    lo, hi = [], []
    for name in free:
        low, high = (float(v) for v in bounds.get(name, DEFAULT_BOUNDS[name]))
        if not low < high:
            raise ValueError(f"bounds.{name}: [{low}, {high}] is empty; give [lower, upper] with lower < upper")
        if name == "K0" and (low < K_MIN or high > K_MAX):
            raise ValueError(f"bounds.K0: [{low}, {high}] leaves the stiffness bounds [{K_MIN}, {K_MAX}] (Eq. 4.3)")
        lo.append(low)
        hi.append(high)
    return np.array(lo), np.array(hi)


def _start(params: NMMParams, free: Sequence[str], lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The constants of ``params`` as a start, moved just inside the bounds."""
    x0 = np.array([getattr(params, name) for name in free], dtype=float)
    margin = 1e-3 * (hi - lo)
    return np.clip(x0, lo + margin, hi - margin)


def _residual_function(params: NMMParams, trials: Sequence[Trial], free: Sequence[str], law=None, held=None):
    """theta_NMM - theta_data [rad] over all trials; a diverged stretch counts pi per sample.

    With ``law`` (a :class:`~humanjoint.nmm.StiffnessLaw`) the stiffness follows it instead of ``K0``; with
    ``held`` (per trial None or the ``stiffness``/``damping`` arrays of a profile, per analysis step) that
    trial's stiffness and damping are held there instead of ``K0`` and ``B0``.

    The fixed penalty keeps the residual finite where the model leaves the
    angle range, larger than any residual of a run that stays in it, so the
    solver is pushed back into the stable region.
    """
    data = [np.asarray(trial.theta) for trial in trials]
    held = _check_held(trials, held, law)

    def residual(x: np.ndarray) -> np.ndarray:
        p = params.replace(**dict(zip(free, map(float, x))))
        parts = []
        for trial, theta, kw in zip(trials, data, held):
            r = simulate_trial(p, trial, law=law, **kw).theta - theta
            parts.append(np.where(np.isfinite(r), r, THETA_LIMIT))
        return np.concatenate(parts)

    return residual


def _check_held(trials: Sequence[Trial], held, law) -> list[dict]:
    """``held`` as one keyword dict per trial (empty where nothing is held)."""
    if held is None:
        return [{} for _ in trials]
    held = [dict(h or {}) for h in held]
    if len(held) != len(trials):
        raise ValueError(f"held: {len(held)} entries for {len(trials)} trials; give one (or None) per trial")
    if law is not None and any(held):
        raise ValueError("held: a held stiffness and a law cannot both drive a trial")
    return held


def fit_trials(params: NMMParams, trials: Sequence[Trial], *, free: Sequence[str] = ("K0",),
               bounds: Mapping | None = None, max_nfev: int | None = None, law=None,
               max_correlation: float = MAX_CORRELATION, held=None, delay_rounds: int = DELAY_ROUNDS) -> ConstantFit:
    """Fit constants ``free`` of ``params`` jointly to ``trials`` (Eq. 2.1 summed over them).

    With ``law`` the stiffness law runs in the loop (it replaces ``K0``); the
    other constants are fitted around it (cross-subject validation, thesis
    Section 5.4). Delays among ``free`` are fitted by the profile search of the
    module docstring, alternating with the gradient fit of the others.

    Parameters
    ----------
    params : NMMParams
        Start and fixed values of all constants.
    trials : sequence of Trial
        50 Hz trials, each simulated from rest at its first angle
        (:func:`humanjoint.paradigms.nmm.simulate.simulate_trial`).
    free : sequence of str
        NMMParams names to fit (see :data:`FITTABLE`).
    bounds : mapping, optional
        Name -> (lower, upper) search range; :data:`DEFAULT_BOUNDS` otherwise.
    max_nfev : int, optional
        Evaluation limit of each gradient fit; ``NFEV_PER_PARAMETER`` times the
        continuous constants by default (a finite-difference Jacobian costs
        ``2 p`` evaluations on top).
    law : StiffnessLaw, optional
    max_correlation : float
        Identifiability limit (:data:`MAX_CORRELATION`).
    held : sequence, optional
        Per trial None or ``{"stiffness": k, "damping": B}`` per analysis step: a profile held while the
        controller's constants are fitted around it (:mod:`.controller`).
    delay_rounds : int
        Alternations of the gradient fit and the delay search at most (:data:`DELAY_ROUNDS`).

    Returns
    -------
    ConstantFit
    """
    free = tuple(free)
    trials = list(trials)
    if not trials:
        raise ValueError("fit: no trials to fit")
    lo, hi = resolve_bounds(free, bounds)
    n = sum(trial.n for trial in trials)
    continuous = tuple(f for f in free if f not in DELAYS)
    delays = tuple(f for f in free if f in DELAYS)
    current = params.replace(**dict(zip(free, _start(params, free, lo, hi))))
    ranges = dict(zip(free, zip(lo, hi)))
    calls, message, fit = 0, "", None
    moved = True
    for _ in range(delay_rounds if delays else 1):
        if continuous:
            c_lo = np.array([ranges[k][0] for k in continuous])
            c_hi = np.array([ranges[k][1] for k in continuous])
            x0 = _start(current, continuous, c_lo, c_hi)
            residual = _residual_function(current, trials, continuous, law, held)
            fit = least_squares_fit(residual, x0, bounds=(c_lo, c_hi), jac="3-point", x_scale="jac",
                                    max_nfev=max_nfev or NFEV_PER_PARAMETER * len(continuous))
            calls += fit.calls
            if fit.status == st.FAILED and fit.jac is None:
                return ConstantFit(params=params, values={k: float("nan") for k in free},
                                   stderr={k: float("nan") for k in free}, sse=float("nan"), status=st.FAILED,
                                   nfev=calls, message=fit.message, n_samples=n)
            current = current.replace(**dict(zip(continuous, map(float, fit.x))))
            message = fit.message
        if not delays:
            break
        moved = False
        for name in delays:
            value, used = _delay_search(current, trials, name, ranges[name], law, held=held)
            calls += used
            if _delay_steps(value, SIMULATION_DT) != _delay_steps(getattr(current, name), SIMULATION_DT):
                moved = True
            current = current.replace(**{name: value})
        if not moved:
            break
    if delays:
        message = (message + "; " if message else "") + (
            "delays by profile search" + ("" if not moved else f", still moving after {delay_rounds} rounds"))
    values = {name: float(getattr(current, name)) for name in free}
    fitted = current
    jac, r = _jacobian(fitted, trials, free, law, ranges, held)
    calls += 2 * len(free) + 1
    sse = float(r @ r)
    tol = 1e-6 * (hi - lo)
    at_bound = tuple(name for name in free if values[name] <= ranges[name][0] + max(tol[free.index(name)], 1e-9)
                     or values[name] >= ranges[name][1] - max(tol[free.index(name)], 1e-9))
    if fit is not None:  # the solver's own verdict on the continuous constants
        at_bound = tuple(dict.fromkeys([*at_bound, *(k for k, a in zip(continuous, fit.active) if a)]))
    diverged = any(not simulate_trial(fitted, trial, law=law, **kw).ok for trial, kw in zip(trials, _check_held(trials, held, law)))
    corr = identifiability(jac)
    worst = float(np.nanmax(np.where(np.eye(len(free), dtype=bool), 0.0, corr))) if len(free) > 1 else 0.0
    singular = len(free) > 0 and not np.all(np.isfinite(corr))
    status = st.DIVERGED if diverged else (fit.status if fit is not None else st.OK)
    if status == st.OK and at_bound:
        status = st.AT_BOUND
    if status == st.OK and (singular or worst > max_correlation):
        status = st.NOT_IDENTIFIABLE
    active = np.array([name in at_bound for name in free])
    stderr = standard_errors(jac, sse, n, active) if status == st.OK else np.full(len(free), np.nan)
    if at_bound:
        message += f"; ended on a bound: {', '.join(at_bound)}"
    if status == st.NOT_IDENTIFIABLE:
        message += f"; not identifiable: {_correlated_pairs(free, corr, max_correlation)}"
    if diverged:
        message += "; the model diverges at the returned constants"
    return ConstantFit(
        params=fitted,
        values=values,
        stderr={name: float(v) for name, v in zip(free, stderr)},
        sse=sse if status == st.OK else float("nan"),
        status=status,
        nfev=calls,
        message=message.strip("; "),
        at_bound=at_bound,
        n_samples=n,
        correlation=corr,
    )


def _jacobian(params: NMMParams, trials: Sequence[Trial], free: Sequence[str], law, ranges,
              held=None) -> tuple[np.ndarray, np.ndarray]:
    """Residual at ``params`` and its Jacobian in the free constants by central differences.

    A delay's difference spans :data:`DELAY_STEP_S` on each side (whole simulation steps); a continuous
    constant's a relative step of 1e-4 of its range, kept inside the range.
    """
    base = _residual_function(params, trials, (), law, held)(np.zeros(0))
    cols = []
    for name in free:
        value = float(getattr(params, name))
        lo, hi = ranges[name]
        step = DELAY_STEP_S if name in DELAYS else 1e-4 * (hi - lo)
        a, b = max(lo, value - step), min(hi, value + step)
        if name in DELAYS:
            a, b = _delay_steps(a, SIMULATION_DT) * SIMULATION_DT, _delay_steps(b, SIMULATION_DT) * SIMULATION_DT
        if not b > a:
            cols.append(np.zeros_like(base))
            continue
        up = _residual_function(params.replace(**{name: b}), trials, (), law, held)(np.zeros(0))
        down = _residual_function(params.replace(**{name: a}), trials, (), law, held)(np.zeros(0))
        cols.append((up - down) / (b - a))
    jac = np.column_stack(cols) if cols else np.zeros((base.size, 0))
    return jac, base


def identifiability(jac: np.ndarray) -> np.ndarray:
    """|correlation| matrix of the estimates from a residual Jacobian, ``cov = (J'J)^-1``; all NaN when singular."""
    p = jac.shape[1]
    if p == 0:
        return np.zeros((0, 0))
    if not np.all(np.isfinite(jac)):
        return np.full((p, p), np.nan)
    norms = np.linalg.norm(jac, axis=0)
    if np.any(norms == 0):
        return np.full((p, p), np.nan)
    _, s, vt = np.linalg.svd(jac / norms, full_matrices=False)
    if s[-1] <= s[0] * 1e-10:
        return np.full((p, p), np.nan)
    cov = (vt.T / s**2) @ vt
    d = np.sqrt(np.diag(cov))
    return np.abs(cov / np.outer(d, d))


def _correlated_pairs(free: Sequence[str], corr: np.ndarray, limit: float) -> str:
    if not np.all(np.isfinite(corr)):
        return f"the Jacobian in {', '.join(free)} is singular"
    pairs = [f"{free[i]}~{free[j]} {corr[i, j]:.4f}" for i in range(len(free)) for j in range(i + 1, len(free))
             if corr[i, j] > limit]
    return ", ".join(pairs)


def fit_constant(params: NMMParams, trial: Trial, *, free: Sequence[str] = ("K0",),
                 bounds: dict | None = None) -> ConstantFit:
    """Constant NMM parameters of one trial minimizing Eq. 2.1 (thesis Sections 3.2, 5.4).

    Parameters
    ----------
    params : NMMParams
        The subject's constants: start of the free ones, value of the rest.
    trial : Trial
        One 50 Hz trial.
    free : sequence of str
        NMMParams names to fit; by default the stiffness ``K0`` alone, as the
        thesis optimized it per trial.
    bounds : dict, optional
        Name -> (lower, upper); :data:`DEFAULT_BOUNDS` for the others.

    Returns
    -------
    ConstantFit
        ``sse`` is the trial's SSE at the fitted constants [rad^2] (the
        ``sse_const`` of docs/results.md), NaN unless the fit is ``ok``.
    """
    return fit_trials(params, [trial], free=free, bounds=bounds)


def fit_subject_constants(params: NMMParams, step_trials: list[Trial], *,
                          free: Sequence[str] = ("K0", "B0", "G"), bounds: dict | None = None) -> ConstantFit:
    """A subject's NMM constants fitted jointly to all its step trials (thesis Section 2.6.1, Fig. 2.5).

    Without a disturbance the forward model is exact and the loop is
    ``theta/theta_ref = G (Kp s + Ki) / (J s^3 + (B + G Kd) s^2 + (K + G Kp) s + G Ki)``
    behind the visual delay, so the step responses identify K, B and G together
    (with J from height and mass, Kp, Ki, Kd held).

    Parameters
    ----------
    params : NMMParams
        Start values (e.g. :func:`humanjoint.config.subject_nmm`).
    step_trials : list of Trial
        The subject's step trials; the SSE is summed over them.
    free : sequence of str
        NMMParams names to fit.
    bounds : dict, optional
        Name -> (lower, upper); :data:`DEFAULT_BOUNDS` for the others.

    Returns
    -------
    ConstantFit
        ``sse`` summed over the step trials [rad^2].
    """
    if not step_trials:
        raise ValueError("fit_subject_constants: no step trials")
    return fit_trials(params, step_trials, free=free, bounds=bounds)


# ---- the per-trial table of the stage (docs/results.md) ------------------------

#: Columns of ``results/constant/{subject}.csv``; K and B are the trial's
#: stiffness K0 [N m/rad] and damping B0 [N m s/rad], fitted or held.
TRIAL_COLUMNS = ("subject", "task", "trial", "K", "B", "K_stderr", "B_stderr", "sse", "status", "nfev",
                 "free", "message")


def trial_constants(params: NMMParams, trials: Sequence[Trial], *, free: Sequence[str] = ("K0",),
                    bounds: Mapping | None = None) -> pd.DataFrame:
    """One constant fit per trial (:func:`fit_constant`), as the rows of the stage's table.

    Parameters
    ----------
    params : NMMParams
        The subject's fitted constants (start of the free ones, value of the rest).
    trials : sequence of Trial
    free : sequence of str
        Constants fitted per trial (``K0`` and/or ``B0``).
    bounds : mapping, optional

    Returns
    -------
    DataFrame with :data:`TRIAL_COLUMNS`, sorted by task and trial.
    """
    rows = []
    for trial in trials:
        fit = fit_constant(params, trial, free=free, bounds=bounds)
        rows.append({
            "subject": trial.subject, "task": trial.task, "trial": trial.number,
            "K": fit.params.K0, "B": fit.params.B0,
            "K_stderr": fit.stderr.get("K0", np.nan), "B_stderr": fit.stderr.get("B0", np.nan),
            "sse": fit.sse, "status": fit.status, "nfev": fit.nfev, "free": " ".join(free),
            "message": fit.message,
        })
    table = pd.DataFrame(rows, columns=list(TRIAL_COLUMNS))
    return table.sort_values(["task", "trial"], ignore_index=True)

