"""Scoring laws on trials and the tables of a fitted model (thesis Sections 5.3-5.4).

Scoring: ``improvement = 1 - SSE_law / SSE_const`` where ``SSE_const`` is the
SSE of the trial's own optimized constant stiffness (the per-trial constant
fits of Chapters 2-3). The law runs with the subject's fitted constants and
replaces their K0. A law that diverges on a trial gets no SSE (NaN) and
status ``diverged``; one clipped to a stiffness bound keeps its SSE (a
diagnostic) with status ``pinned`` but no improvement or ratio: only ``ok``
rows are scored (:mod:`humanjoint.status`). The step trials are also scored
against the subject's constant-stiffness NMM of Fig. 2.5 (``sse_nmm``,
``ratio_nmm = sse_law / sse_nmm``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from .. import status as st
from ..io.trial import Trial
from ..nmm import NMMParams, StiffnessLaw
from ..nmm.law import NMM_SIGNAL_SET
from ..nmm.params import K_MAX, K_MIN
from ..paradigms.nmm.simulate import simulate_trial
from ..terms import SignalSet
from .closed_loop import law_status
from .library import Library
from .methods import SCREENS, SELECTORS, screen_options, selector_options
from .model import ControllerSettings, LawFit, ScreenSettings
from .samples import MIN_ABS_THETA_RAD, SKIP_S
from .uncertainty import from_config

#: ``stderr`` and ``screen_stderr`` are by the method ``se_method`` (config ``laws.se``); ``stderr_iid`` and
#: ``screen_stderr_iid`` the independent-residual ones, for comparison (docs/methods/standard-errors.md)
COEFFICIENT_COLUMNS = ("term", "coefficient", "stderr", "unit", "drop_cost", "screen_coefficient", "screen_stderr",
                       "status", "stderr_iid", "screen_stderr_iid", "se_method")
EVALUATION_COLUMNS = ("model", "subject", "task", "trial", "train", "sse_const", "sse_law", "improvement", "status",
                      "n_pinned", "K_const", "sse_nmm")
PERFORMANCE_COLUMNS = ("subject", "trial", "train", "sse_const", "sse_law", "improvement", "status", "n_pinned")
STEP_COLUMNS = ("subject", "trial", "sse_const", "sse_law", "ratio", "sse_nmm", "ratio_nmm", "status", "n_pinned")
PRUNE_COLUMNS = ("round", "term", "cost", "status", "sse", "sse_before", "dropped")


# ---- constants of a trial ------------------------------------------------------------

def constant_row(table: pd.DataFrame, task: str, trial: int) -> dict:
    """The trial's optimized constant fit in a subject's constant-fit table: ``K B sse status`` (NaN SSE unless ``ok``)."""
    row = table[(table.task == task) & (table.trial == trial)]
    if row.empty:
        return {"K": np.nan, "B": np.nan, "sse": np.nan, "status": st.FAILED}
    row = row.iloc[0]
    ok = row.status == st.OK
    return {"K": float(row.K), "B": float(row.B), "sse": float(row.sse) if ok else np.nan, "status": str(row.status)}


def constant_params(params: NMMParams, row: dict) -> NMMParams:
    """The subject's constants with the trial's optimized K (and B) -- the constant-stiffness NMM of the trial."""
    return params.replace(K0=row["K"], B0=row["B"]) if np.isfinite(row["K"]) else params


# ---- a model's settings and tables ---------------------------------------------------

def settings_from_config(laws_cfg: Mapping | None) -> dict:
    """Keyword arguments of :func:`fit_law` from config ``laws`` (defaults for what is missing)."""
    cfg = dict(laws_cfg or {})
    screen_cfg = dict(cfg.get("screen") or {})
    method = screen_cfg.pop("method", None) or SCREENS.default()
    min_abs = float(screen_cfg.pop("min_abs_theta_rad", MIN_ABS_THETA_RAD))
    skip = float(screen_cfg.pop("skip_s", SKIP_S))
    samples = str(screen_cfg.pop("samples", "abs_theta"))  # the workflow's validated config always names it
    screen_cfg.pop("profile_method", None)
    decide = {k: list(v) for k, v in dict(screen_cfg.pop("decide", None) or {}).items() if v}
    options = screen_options(method, screen_cfg)
    prune_cfg = dict(cfg.get("prune") or {})
    refit_cfg = dict(cfg.get("refit") or {})
    controller_cfg = dict(cfg.get("controller") or {})
    free = controller_cfg.get("free", "auto")
    controller = ControllerSettings(free=free if free == "auto" else tuple(free),
                                    skip_s=float(controller_cfg.get("skip_s", skip)),
                                    bounds=dict(controller_cfg.get("bounds") or {}),
                                    decide=bool(controller_cfg.get("decide", True)))
    return {
        "se": from_config(cfg.get("se")),
        "controller": controller,
        "library": Library.from_config(cfg.get("library")),
        "screen": ScreenSettings(method=method, min_abs_theta_rad=min_abs, skip_s=skip, options=options,
                                 samples=samples),
        "threshold": float(prune_cfg.get("threshold", 0.03)),
        "selector": str(prune_cfg.get("method") or SELECTORS.default()),
        "selector_options": selector_options(str(prune_cfg.get("method") or SELECTORS.default()), prune_cfg),
        "keep_constant": bool(prune_cfg.get("keep_constant", True)),
        "nfev_per_term": int(refit_cfg.get("nfev_per_term", 40)),
        "k_bounds": tuple(float(v) for v in cfg.get("k_bounds", (K_MIN, K_MAX))),
        "decide_samples": decide,
    }


def coefficient_table(fit: LawFit, over: SignalSet = NMM_SIGNAL_SET) -> pd.DataFrame:
    """``coefficients.csv``: the final law's terms, SI coefficients, standard errors, units, drop costs.

    ``fit``: a :class:`LawFit`, or any fit of that shape (a position model's); ``over``: its law's signals.
    """
    law = fit.final.law
    screen_iid = getattr(fit.screen, "stderr_iid_", fit.screen.stderr_)
    screened = dict(zip(fit.screen.terms_, zip(fit.screen.coef_, fit.screen.stderr_, screen_iid)))
    final_iid = getattr(fit.final, "stderr_iid", None)
    final_iid = fit.final.stderr if final_iid is None else final_iid
    method = getattr(fit.final, "se_method", "") or "iid"
    rows = []
    for term, coef, se, se_iid in zip(law.terms, law.coefficients, fit.final.stderr, final_iid):
        sc, sse_, sse_iid = screened.get(term, (np.nan, np.nan, np.nan))
        rows.append({"term": term, "coefficient": coef, "stderr": float(se), "unit": over.unit(term),
                     "drop_cost": fit.pruned.costs.get(term, np.nan), "screen_coefficient": float(sc),
                     "screen_stderr": float(sse_), "status": fit.status, "stderr_iid": float(se_iid),
                     "screen_stderr_iid": float(sse_iid), "se_method": method})
    return pd.DataFrame(rows, columns=list(COEFFICIENT_COLUMNS))



def screen_table(fit: LawFit, over: SignalSet = NMM_SIGNAL_SET) -> pd.DataFrame:
    """``screen.csv``: the screened terms, their OLS coefficients and standard errors, units (SI)."""
    screen = pd.DataFrame(fit.screen.summary())
    screen["unit"] = [over.unit(t) for t in screen.term]
    return screen


def prune_table(fit: LawFit) -> pd.DataFrame:
    """``prune.csv``: every drop the 3 % rule weighed."""
    return pd.DataFrame(fit.pruned.history, columns=list(PRUNE_COLUMNS))


def model_summary(name: str, train: Sequence[Mapping], fit: LawFit, settings: Mapping, const_sse: Sequence[float]) -> dict:
    """``fit.json``: the model's status, terms, per-training-trial SSEs and improvements, screen and timings."""
    law = fit.final.law
    sse = fit.final.score.sse
    used = getattr(fit, "screen_settings", None) or settings["screen"]
    return {
        "model": name,
        "train": [dict(t) for t in train],
        "status": fit.status,
        "message": fit.final.message,
        "terms": list(law.terms),
        "sse_law": [float(v) if np.isfinite(v) else None for v in sse],
        "sse_const": [float(v) if np.isfinite(v) else None for v in const_sse],
        "improvement": [float(1 - a / b) if np.isfinite(a) and np.isfinite(b) else None
                        for a, b in zip(sse, const_sse)],
        "n_pinned": [int(v) for v in fit.final.score.n_pinned],
        "screen": {"method": used.method, **used.options,
                   "min_abs_theta_rad": used.min_abs_theta_rad, "skip_s": used.skip_s, "samples": used.samples,
                   "n_samples": fit.n_samples, "n_candidates": len(settings["library"].terms),
                   "n_aliases": len(fit.aliases), "terms": list(fit.screen.terms_)},
        "refit_start": {"status": fit.start.status, "sse": fit.start.sse, "terms": list(fit.start.law.terms)},
        "threshold": settings["threshold"],
        "se": se_summary(settings.get("se"), fit.final),
        "verdict": fit.verdict_reason,
        "controller": controller_summary(fit),
        "seconds": fit.seconds,
    }


CONTROLLER_COLUMNS = ("subject", "constant", "value", "stderr", "chosen", "status", "start", "stderr_iid",
                      "se_method")


def se_summary(se, final=None) -> dict:
    """``fit.json``'s ``se``: the standard-error method, its settings, and (``used``) the lags or block
    length its data rule chose on the final refit's residual."""
    if se is None:
        return {"method": "iid"}
    out = {"method": se.name, **{k: v for k, v in vars(se).items() if not k.endswith("_")}}
    if final is not None and getattr(final, "jac", None) is not None:
        se.standard_errors(final.jac, final.residual, final.segments)
        out["used"] = {k.rstrip("_"): v for k, v in vars(se).items() if k.endswith("_") and v is not None}
    return out


def controller_summary(fit: LawFit) -> dict:
    """``fit.json``'s ``controller``: the joint refit's status and its subject's constants (all of them)."""
    joint = fit.joint
    if joint is None and fit.params is None:
        return {"status": "", "subject": "", "params": {}, "free": {}, "choice": fit.controller_rows}
    used = fit.params is not None
    last_ok = joint is not None and joint.status == st.OK
    return {"status": st.OK if used else joint.status,
            "message": joint.message if joint is not None else "",
            "final_refit": joint.status if joint is not None else "",
            "params": fit.params.to_dict() if used else {},
            "free": {k: {"value": v, "stderr": joint.stderr.get(k, float("nan"))} for k, v in joint.values.items()}
            if last_ok else {k: {"value": float(getattr(fit.params, k)), "stderr": float("nan")}
                             for k in (r["constant"] for r in fit.controller_rows if r["chosen"])} if used else {},
            "choice": fit.controller_rows}


def controller_table(fit: LawFit, subject: str, start: NMMParams) -> pd.DataFrame:
    """``controller.csv``: each candidate constant of the joint refit, its value, standard error, whether the
    identifiability check freed it, and a status.

    When the last joint refit is ``ok``: its values and standard errors, the
    status of the check. When it is not (``pinned``, ...) but the model keeps
    the constants its cut law was fitted with: those values, no standard error,
    and the status of the last fit that ran with them (the joint refit's, or
    the cut law's when there was none) on every freed constant, so that no row
    says ``ok`` of a value the last fit did not confirm.
    """
    joint = fit.joint
    last_ok = joint is not None and joint.status == st.OK
    method = getattr(getattr(joint, "refit", None), "se_method", "") or "iid"
    rows = []
    for row in fit.controller_rows:
        name = row["constant"]
        value, stderr, stderr_iid, status = np.nan, np.nan, np.nan, row["status"]
        if last_ok and name in joint.values:
            value, stderr = joint.values[name], joint.stderr.get(name, np.nan)
            stderr_iid = getattr(joint, "stderr_iid", {}).get(name, np.nan)
        elif row["chosen"] and (joint is not None or fit.params is not None):
            # the last fit that ran with these constants was not ok: the joint refit, or else the cut law's
            status = joint.status if joint is not None else fit.final.status
            if fit.params is not None:
                value = float(getattr(fit.params, name))
        rows.append({"subject": subject, "constant": name, "value": value, "stderr": stderr,
                     "chosen": bool(row["chosen"]), "status": status, "start": float(getattr(start, name)),
                     "stderr_iid": stderr_iid, "se_method": method})
    return pd.DataFrame(rows, columns=list(CONTROLLER_COLUMNS))


# ---- a law on trials ----------------------------------------------------------------

def evaluate_law(law: StiffnessLaw, params: NMMParams, trial: Trial, const: dict) -> dict:
    """One law on one trial against the trial's optimized constant stiffness.

    A trial whose constant fit is not ``ok`` (``at_bound``, ...) has no yardstick: its row carries that
    status and no improvement.
    """
    result = simulate_trial(params, trial, law=law)
    status = law_status(not result.ok, result.n_pinned)
    if status == st.OK and const.get("status", st.OK) != st.OK:
        status = const["status"]
    sse_law = result.sse(trial.theta) if result.ok else np.nan
    sse_const = const["sse"]
    scored = status == st.OK and np.isfinite(sse_law) and np.isfinite(sse_const)
    improvement = 1.0 - sse_law / sse_const if scored else np.nan
    return {"sse_const": sse_const, "sse_law": sse_law, "improvement": improvement, "status": status,
            "n_pinned": int(result.n_pinned), "K_const": const["K"]}


def evaluate_subject(subject: str, models: Mapping[str, Sequence[Mapping]], laws: Mapping[str, StiffnessLaw],
                     trials: Sequence[Trial], params: NMMParams, constants: pd.DataFrame,
                     fits: Mapping[str, Mapping] | None = None) -> pd.DataFrame:
    """Every model's law on every trial of one subject (rows of :data:`EVALUATION_COLUMNS`).

    ``params`` are the subject's fitted constants, ``constants`` its per-trial constant-fit table.
    ``fits`` (model -> its ``fit.json``): a model whose law was refitted with this subject's
    controller constants (its training subject) runs with them; a model whose status is not
    ``ok`` (e.g. ``degenerate``) gives its rows that status and no score.
    """
    fits = fits or {}
    rows = []
    for trial in trials:
        const = constant_row(constants, trial.task, trial.number)
        sse_nmm = simulate_trial(params, trial).sse(trial.theta)  # the subject's constant-stiffness NMM (Fig. 2.5)
        for name, law in laws.items():
            train = trial.task == "disturbance" and any(
                ref["subject"] == subject and int(ref["trial"]) == trial.number for ref in models[name])
            row = evaluate_law(law, model_params(fits.get(name), subject, params, models[name]), trial, const)
            model_status = (fits.get(name) or {}).get("status", st.OK)
            if model_status != st.OK and row["status"] == st.OK:
                row.update(status=model_status, improvement=np.nan)
            rows.append({"model": name, "subject": subject, "task": trial.task, "trial": trial.number,
                         "train": train, **row, "sse_nmm": sse_nmm})
    return pd.DataFrame(rows, columns=list(EVALUATION_COLUMNS))


def model_params(fit: Mapping | None, subject: str, params: NMMParams, train: Sequence[Mapping]) -> NMMParams:
    """The constants a model's law runs with on ``subject``: its joint refit's, when the model was trained on
    that subject alone and the refit is ``ok``; the subject's own otherwise."""
    controller = (fit or {}).get("controller") or {}
    subjects = {ref["subject"] for ref in train}
    if controller.get("status") == st.OK and subjects == {subject} and controller.get("params"):
        return NMMParams.from_mapping(controller["params"], source=f"fit.json of a model of {subject}")
    return params

def performance_tables(table: pd.DataFrame, model: str) -> tuple[pd.DataFrame, pd.DataFrame]:
    """One model's ``performance.csv`` (disturbance trials) and ``step.csv`` from :func:`evaluate_subject` rows."""
    mine = table[table.model == model]
    dist = mine[mine.task == "disturbance"].sort_values(["subject", "trial"], ignore_index=True)
    step = mine[mine.task == "step"].sort_values(["subject", "trial"], ignore_index=True).copy()
    scored = step.status == st.OK
    step["ratio"] = (step.sse_law / step.sse_const).where(scored)
    step["ratio_nmm"] = (step.sse_law / step.sse_nmm).where(scored)
    return dist[list(PERFORMANCE_COLUMNS)], step[list(STEP_COLUMNS)]
