"""The intrinsic impedance of an imposed-position trial and its constant fit (docs/model.md, "Imposed-position trials").

Model (the torque the actuator applies, positive pushing θ positive)::

    D(t) = I α(t) + B ω(t) + K (θ(t) - θ_op(t)) + T0 [+ reflex torque]

with θ_op the operating angle (the trial's ``target`` column), ω and α the
derivatives of the measured angle, T0 the background torque (one per trial)
and I the inertia of joint plus attachment -- one per subject by default
(``inertia="subject"``: every trial of the subject fitted jointly, each with
its own K, B and T0) or one per trial. The model is linear in (K, B, I, T0),
so the fit is ordinary least squares, solved exactly; with the optional
reflex pathway (:mod:`.reflex`) its two gains join the linear parameters and
its delay, natural frequency and damping are fitted per trial (variable projection).

Standard errors: the sandwich ``(X'X)^-1 X' diag(s_j^2) X (X'X)^-1`` with one
residual variance ``s_j^2`` per trial. They assume independent samples; the
residual of a 200 Hz trial is autocorrelated (reflex torque, unmodelled
dynamics), so they are lower bounds, best read relatively.

The torque VAF [%] is ``100 (1 - var(D - D_model) / var(D))``, as the field reports it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ... import status as st
from ...io.trial import Trial

#: Parameters of the constant fit, in the order of their columns.
PARAMETERS = ("K", "B", "I", "T0")
#: Where the subject's inertia comes from.
INERTIA_CHOICES = ("subject", "trial")
#: The background torque of the constant fit: T0(t) a spline chosen by held-out prediction, or one constant.
BACKGROUND_CHOICES = ("auto", "constant")


def perturbation(trial: Trial) -> np.ndarray:
    """θ - θ_op [rad] (the trial's ``target`` column holds θ_op)."""
    return np.asarray(trial.theta, dtype=float) - np.asarray(trial.target, dtype=float)


def torque(trial: Trial) -> np.ndarray:
    """The measured torque D [N m]."""
    return np.asarray(trial.D, dtype=float)


def vaf(data: np.ndarray, model: np.ndarray) -> float:
    """Variance accounted for [%]: ``100 (1 - var(data - model) / var(data))``."""
    data = np.asarray(data, dtype=float)
    spread = float(np.var(data))
    return float(100.0 * (1.0 - np.var(data - np.asarray(model, dtype=float)) / spread)) if spread > 0 else np.nan


def design(trial: Trial) -> np.ndarray:
    """Columns ``p ω α 1`` of one trial, shape (N, 4), for (K, B, I, T0)."""
    one = np.ones(trial.n)
    return np.column_stack([perturbation(trial), trial.omega, trial.alpha, one])


@dataclass
class ImpedanceFit:
    """The constant fit of a subject's position trials.

    Attributes
    ----------
    trials : list of int                 trial numbers, in fit order
    values : list of dict                per trial ``K B I T0`` [SI] (I shared when ``inertia="subject"``)
    stderr : list of dict                their standard errors [SI]
    sse : list of float                  torque SSE per trial [N^2 m^2]
    vaf : list of float                  torque VAF per trial [%]
    n : list of int                      samples per trial
    reflex : list of dict or None        per trial the reflex pathway's delay, ωn, ζ and gains
    t0_knot_s : list of float            per trial T0(t)'s knot spacing [s] (inf: one constant)
    models : list of ndarray             the fitted torque per trial [N m]
    status : str
    message : str
    """

    trials: list
    values: list
    stderr: list
    sse: list
    vaf: list
    n: list
    reflex: list = field(default_factory=list)
    models: list = field(default_factory=list)
    status: str = st.OK
    #: per trial the knot spacing of T0(t) in the fit [s] (inf: one constant)
    t0_knot_s: list = field(default_factory=list)
    message: str = ""


def _solve(X: np.ndarray, y: np.ndarray, groups: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """OLS coefficients, their sandwich standard errors (one variance per group) and the residual."""
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    resid = y - X @ coef
    XtX_inv = np.linalg.pinv(X.T @ X)
    meat = np.zeros((X.shape[1], X.shape[1]))
    for g in np.unique(groups):
        rows = groups == g
        dof = max(int(rows.sum()) - int(np.count_nonzero(np.any(X[rows] != 0, axis=0))), 1)
        s2 = float(resid[rows] @ resid[rows]) / dof
        meat += s2 * (X[rows].T @ X[rows])
    cov = XtX_inv @ meat @ XtX_inv
    return coef, np.sqrt(np.maximum(np.diag(cov), 0.0)), resid


def _per_trial(reflex, m: int) -> list:
    """``reflex`` of :func:`fit_constants` as one spec (or None) per trial."""
    if reflex is None or not isinstance(reflex, (list, tuple)):
        return [reflex] * m
    if len(reflex) != m:
        raise ValueError(f"fit_constants: reflex gives {len(reflex)} pathways for {m} trials")
    return list(reflex)


def fit_constants(trials: Sequence[Trial], *, inertia: str = "subject", reflex=None,
                  background: str = "auto") -> ImpedanceFit:
    """Constant K, B, I, T0 of a subject's position trials by least squares (docs/model.md, "Imposed-position trials").

    Parameters
    ----------
    trials : sequence of Trial
        The subject's position trials (``target`` = θ_op, ``D`` = torque).
    inertia : str
        ``"subject"``: one I for all trials (the default); ``"trial"``: one per trial.
    reflex : ReflexSpec or sequence of (ReflexSpec or None), optional
        Adds the reflex pathway (:mod:`.reflex`): its delay, natural frequency and
        damping fitted per trial, its gains fitted with the rest. A sequence gives
        each trial its own (None: that trial without the pathway).
    background : str
        ``"auto"`` (the default): each trial's T0 becomes T0(t), a spline in time whose knots held-out
        prediction chooses as the profile's (:func:`.background.constant_fit_background`), and the fit is
        solved again with it, so that a background that moves is not taken up by I and B; T0 is then the
        trial's mean background. ``"constant"``: one T0 per trial (the model of the module docstring).

    Returns
    -------
    ImpedanceFit
        ``status`` ``failed`` (with no values) when the design is rank-deficient.
    """
    if inertia not in INERTIA_CHOICES:
        raise ValueError(f"inertia must be one of {INERTIA_CHOICES}, got {inertia!r}")
    if background not in BACKGROUND_CHOICES:
        raise ValueError(f"background must be one of {BACKGROUND_CHOICES}, got {background!r}")
    trials = list(trials)
    if not trials:
        raise ValueError("fit_constants: no trials")
    if inertia == "trial" and len(trials) > 1:
        parts = [fit_constants([t], inertia="subject", reflex=spec, background=background)
                 for t, spec in zip(trials, _per_trial(reflex, len(trials)))]
        merged = ImpedanceFit([], [], [], [], [], [], [], [])
        for part in parts:
            for name in ("trials", "values", "stderr", "sse", "vaf", "n", "reflex", "models", "t0_knot_s"):
                getattr(merged, name).extend(getattr(part, name))
        bad = [p for p in parts if p.status != st.OK]
        merged.status = bad[0].status if bad else st.OK
        merged.message = "; ".join(p.message for p in parts if p.message)
        return merged

    from .reflex import choose_reflex, pathway_columns

    specs = _per_trial(reflex, len(trials))
    pathways = [choose_reflex(t, spec) if spec is not None else None for t, spec in zip(trials, specs)]
    m = len(trials)
    # a trial without the pathway leaves its two gain columns zero: solved as 0, not counted in the rank
    n_extra = 2 if any(p is not None for p in pathways) else 0
    per_trial = 3 + n_extra  # K, B, T0 (and the two reflex gains) per trial; I shared
    n_total = sum(t.n for t in trials)
    X = np.zeros((n_total, per_trial * m + 1))
    y = np.zeros(n_total)
    groups = np.zeros(n_total, dtype=int)
    row = 0
    for j, (trial, pathway) in enumerate(zip(trials, pathways)):
        rows = slice(row, row + trial.n)
        base = design(trial)
        X[rows, per_trial * j + 0] = base[:, 0]
        X[rows, per_trial * j + 1] = base[:, 1]
        X[rows, per_trial * j + 2] = 1.0
        if pathway is not None:
            X[rows, per_trial * j + 3: per_trial * j + 5] = pathway_columns(trial, pathway)
        X[rows, -1] = base[:, 2]
        y[rows] = torque(trial)
        groups[rows] = j
        row += trial.n
    fit = ImpedanceFit([t.number for t in trials], [], [], [], [], [t.n for t in trials], [], [])
    unused = np.zeros(X.shape[1], dtype=bool)  # the gain columns of the trials without the pathway
    for j, pathway in enumerate(pathways):
        if n_extra and pathway is None:
            unused[per_trial * j + 3: per_trial * j + 5] = True
    if np.linalg.matrix_rank(X[:, ~unused]) < int(np.count_nonzero(~unused)):
        fit.status = st.FAILED
        fit.message = "the design is rank-deficient (no perturbation, or a constant angle): nothing to fit"
        return fit
    coef, se, resid = _solve(X, y, groups)
    i_col = per_trial * m  # I's column; T0(t)'s spline columns (background "auto") follow it
    knots = [math.inf] * m
    if background == "auto":
        from .background import constant_fit_background

        X, knots = constant_fit_background(X, y, coef, trials, per_trial, i_col)
        if X.shape[1] > i_col + 1:
            coef, se, resid = _solve(X, y, groups)
    fit.t0_knot_s = knots
    moving = [f"{number} ({h:g} s)" for number, h in zip(fit.trials, knots) if not math.isinf(h)]
    if moving:
        fit.message = ("T0(t) a cubic spline by held-out prediction on trial(s) " + ", ".join(moving)
                       + "; T0 is its mean")
    row = 0
    for j, (trial, pathway) in enumerate(zip(trials, pathways)):
        c = coef[per_trial * j: per_trial * (j + 1)]
        e = se[per_trial * j: per_trial * (j + 1)]
        fit.values.append({"K": float(c[0]), "B": float(c[1]), "I": float(coef[i_col]), "T0": float(c[2])})
        fit.stderr.append({"K": float(e[0]), "B": float(e[1]), "I": float(se[i_col]), "T0": float(e[2])})
        r = resid[row: row + trial.n]
        data = y[row: row + trial.n]
        fit.sse.append(float(r @ r))
        fit.vaf.append(vaf(data, data - r))
        fit.models.append(data - r)
        if pathway is not None:
            fit.reflex.append({**pathway, "gain_pos": float(c[3]), "gain_neg": float(c[4])})
        else:
            fit.reflex.append(None)
        row += trial.n
    return fit


def ols_fit(trial: Trial) -> dict:
    """Ordinary least squares of ``D = K p + B ω + I α + T0`` on one whole trial, every parameter free.

    The trial's own best constant model: ``sse_const`` of a position law's
    score (docs/results.md). Returns ``K B I T0`` [SI], ``sse`` and ``vaf`` [%].
    """
    X = design(trial)
    y = torque(trial)
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    model = X @ coef
    r = y - model
    return {**dict(zip(("K", "B", "I", "T0"), map(float, coef))), "sse": float(r @ r), "vaf": vaf(y, model)}


def window_lstsq(trial: Trial, window_steps: int) -> np.ndarray:
    """The plain baseline: ``numpy.linalg.lstsq`` of K, B, I, T0 on each window of ``window_steps`` samples.

    Returns
    -------
    ndarray, shape (n_windows, 4)
        K, B, I, T0 per window (a last, shorter window is dropped).
    """
    X = design(trial)
    y = torque(trial)
    out = []
    for start in range(0, trial.n - window_steps + 1, window_steps):
        rows = slice(start, start + window_steps)
        coef, *_ = np.linalg.lstsq(X[rows], y[rows], rcond=None)
        out.append(coef)
    return np.array(out).reshape(-1, 4)


#: Columns the position rows add to ``results/constant/{subject}.csv``.
POSITION_COLUMNS = ("subject", "task", "trial", "K", "B", "K_stderr", "B_stderr", "sse", "status", "nfev", "free",
                    "message", "I", "I_stderr", "T0", "T0_stderr", "vaf", "inertia", "reflex", "reflex_delay_s",
                    "reflex_wn_hz", "reflex_zeta", "reflex_gain_pos", "reflex_gain_neg", "reflex_at_bound")


def constants_table(subject: str, fit: ImpedanceFit, inertia: str, reflex: bool) -> pd.DataFrame:
    """The rows of ``constant/{subject}.csv`` for a subject's position trials (:data:`POSITION_COLUMNS`)."""
    rows = []
    for j, number in enumerate(fit.trials):
        ok = fit.status == st.OK
        v = fit.values[j] if ok else dict.fromkeys(PARAMETERS, np.nan)
        e = fit.stderr[j] if ok else dict.fromkeys(PARAMETERS, np.nan)
        path = fit.reflex[j] if ok and fit.reflex and fit.reflex[j] else {}
        rows.append({"subject": subject, "task": "position", "trial": number, "K": v["K"], "B": v["B"],
                     "K_stderr": e["K"], "B_stderr": e["B"], "sse": fit.sse[j] if ok else np.nan,
                     "status": fit.status, "nfev": 1, "free": "K B I T0" + (" reflex" if path else ""),
                     "message": fit.message, "I": v["I"], "I_stderr": e["I"], "T0": v["T0"], "T0_stderr": e["T0"],
                     "vaf": fit.vaf[j] if ok else np.nan, "inertia": inertia,
                     "reflex": bool(path) if fit.reflex else bool(reflex),
                     "reflex_delay_s": path.get("delay_s", np.nan), "reflex_wn_hz": path.get("wn_hz", np.nan),
                     "reflex_zeta": path.get("zeta", np.nan), "reflex_gain_pos": path.get("gain_pos", np.nan),
                     "reflex_gain_neg": path.get("gain_neg", np.nan),
                     # the parameters on a bound, and a fit that stopped unconverged, said where they are read
                     "reflex_at_bound": " ".join([*path.get("at_bound", ()),
                                                  *([] if path.get("converged", True) else ["not_converged"])])})
    return pd.DataFrame(rows, columns=list(POSITION_COLUMNS))
