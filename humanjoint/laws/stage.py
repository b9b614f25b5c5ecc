"""The law stage of the workflow: files in, files out (CONTRACT §4 ``results/models/{model}/``).

* :func:`run_model` (rule ``law_model``): one model's law from its training
  trials -> ``coefficients.csv``, ``law.json``, ``screen.csv``, ``prune.csv``, ``fit.json``;
* :func:`run_performance` (rule ``law_performance``): every model's law on every
  trial of every subject -> per model ``performance.csv`` (disturbance trials)
  and ``step.csv`` (step trials; also against the subject's constant-stiffness
  NMM of Fig. 2.5, ``sse_nmm``, ``ratio_nmm = sse_law / sse_nmm``). One job for all: a simulation costs ~2 ms,
  a job's start ~2 s.

Scoring (MODEL.md): ``improvement = 1 - SSE_law / SSE_const`` where
``SSE_const`` is the SSE of the trial's own optimized constant stiffness
(``results/constant/{subject}.csv``). The law runs with the subject's fitted
constants (``{subject}_nmm.json``) and replaces their K0. A law that diverges
on a trial gets no SSE (NaN) and status ``diverged``; one clipped to a
stiffness bound keeps its SSE (a diagnostic) with status ``pinned`` but no
improvement or ratio: only ``ok`` rows are scored (:mod:`humanjoint.status`).
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from .. import status as st
from ..fit.simulate import simulate_trial
from ..io.trial import Trial
from ..io.trials import read_table
from ..nmm import NMMParams, StiffnessLaw
from ..nmm.law import parse_term, term_unit
from ..nmm.params import K_MAX, K_MIN
from ..workflow.atomic import write_csv, write_json
from .library import Library
from .model import LawFit, ScreenSettings, TrainingTrial, fit_law
from .refit import law_status

COEFFICIENT_COLUMNS = ("term", "coefficient", "stderr", "unit", "drop_cost", "screen_coefficient", "screen_stderr",
                       "status")
EVALUATION_COLUMNS = ("model", "subject", "task", "trial", "train", "sse_const", "sse_law", "improvement", "status",
                      "n_pinned", "K_const", "sse_nmm")
PERFORMANCE_COLUMNS = ("subject", "trial", "train", "sse_const", "sse_law", "improvement", "status", "n_pinned")
STEP_COLUMNS = ("subject", "trial", "sse_const", "sse_law", "ratio", "sse_nmm", "ratio_nmm", "status", "n_pinned")


# ---- constants of a trial ------------------------------------------------------------

def constant_row(constant_csv, task: str, trial: int) -> dict:
    """The trial's optimized constant fit: ``K B sse status`` (NaN SSE unless ``ok``)."""
    table = pd.read_csv(constant_csv)
    row = table[(table.task == task) & (table.trial == trial)]
    if row.empty:
        return {"K": np.nan, "B": np.nan, "sse": np.nan, "status": st.FAILED}
    row = row.iloc[0]
    ok = row.status == st.OK
    return {"K": float(row.K), "B": float(row.B), "sse": float(row.sse) if ok else np.nan, "status": str(row.status)}


def constant_params(params: NMMParams, row: dict) -> NMMParams:
    """The subject's constants with the trial's optimized K (and B) -- the constant-stiffness NMM of the trial."""
    return params.replace(K0=row["K"], B0=row["B"]) if np.isfinite(row["K"]) else params


# ---- rule law_model ---------------------------------------------------------------------

def settings_from_config(laws_cfg: Mapping | None) -> dict:
    """Keyword arguments of :func:`fit_law` from config ``laws`` (defaults for what is missing)."""
    cfg = dict(laws_cfg or {})
    screen_cfg = dict(cfg.get("screen") or {})
    method = screen_cfg.pop("method", "stepwise")
    min_abs = float(screen_cfg.pop("min_abs_theta_rad", 0.05))
    skip = float(screen_cfg.pop("skip_s", 3.0))
    screen_cfg.pop("profile_method", None)
    options = {"criterion": "bic", "max_terms": 12, **screen_cfg}
    prune_cfg = dict(cfg.get("prune") or {})
    refit_cfg = dict(cfg.get("refit") or {})
    return {
        "library": Library.from_config(cfg.get("library")),
        "screen": ScreenSettings(method=method, min_abs_theta_rad=min_abs, skip_s=skip, options=options),
        "threshold": float(prune_cfg.get("threshold", 0.03)),
        "keep_constant": bool(prune_cfg.get("keep_constant", True)),
        "nfev_per_term": int(refit_cfg.get("nfev_per_term", 40)),
        "k_bounds": tuple(float(v) for v in cfg.get("k_bounds", (K_MIN, K_MAX))),
    }


def load_training(trial_paths: Sequence, profile_paths: Sequence, nmm_paths: Sequence,
                  constant_paths: Sequence) -> list[TrainingTrial]:
    """The training trials of a model; the four lists are aligned (one entry per training trial)."""
    out = []
    for trial_path, profile_path, nmm_path, constant_path in zip(trial_paths, profile_paths, nmm_paths,
                                                                  constant_paths, strict=True):
        trial = Trial.load(trial_path)
        profile, meta = read_table(profile_path, required=("t", "k"))
        if meta.get("status") not in (None, st.OK):
            logging.getLogger(__name__).warning("%s: profile status %s; its k(t) is screened anyway",
                                                profile_path, meta.get("status"))
        params = NMMParams.load(nmm_path)
        row = constant_row(constant_path, "disturbance", trial.number)
        out.append(TrainingTrial(params, trial, profile.k.to_numpy(dtype=float),
                                 row["K"] if np.isfinite(row["K"]) else params.K0))
    return out


def coefficient_table(fit: LawFit) -> pd.DataFrame:
    """``coefficients.csv``: the final law's terms, SI coefficients, standard errors, units, drop costs."""
    law = fit.final.law
    screened = dict(zip(fit.screen.terms_, zip(fit.screen.coef_, fit.screen.stderr_)))
    rows = []
    for term, coef, se in zip(law.terms, law.coefficients, fit.final.stderr):
        sc, sse_ = screened.get(term, (np.nan, np.nan))
        rows.append({"term": term, "coefficient": coef, "stderr": float(se), "unit": term_unit(parse_term(term)),
                     "drop_cost": fit.pruned.costs.get(term, np.nan), "screen_coefficient": float(sc),
                     "screen_stderr": float(sse_), "status": fit.status})
    return pd.DataFrame(rows, columns=list(COEFFICIENT_COLUMNS))


def run_model(name: str, train: Sequence[Mapping], trial_paths, profile_paths, nmm_paths, constant_paths,
              laws_cfg: Mapping | None, outputs: Mapping, log: logging.Logger | None = None) -> LawFit:
    """Rule ``law_model``: fit one model and write its files.

    Parameters
    ----------
    name : str
        Model name (config ``models``).
    train : sequence of mapping
        ``{subject, trial}`` of each training trial (for the record).
    trial_paths, profile_paths, nmm_paths, constant_paths : sequence of path
        Aligned per training trial: 50 Hz trial, its Chapter 4 profile, its
        subject's constants and constant-fit table.
    laws_cfg : mapping
        Config ``laws``.
    outputs : mapping
        Paths ``coefficients``, ``law``, ``screen``, ``prune``, ``fit``.
    """
    log = log or logging.getLogger(__name__)
    training = load_training(trial_paths, profile_paths, nmm_paths, constant_paths)
    settings = settings_from_config(laws_cfg)
    fit = fit_law(training, **settings)
    law = fit.final.law
    write_csv(coefficient_table(fit), outputs["coefficients"])
    write_json(law.to_dict(), outputs["law"])
    screen = pd.DataFrame(fit.screen.summary())
    screen["unit"] = [term_unit(parse_term(t)) for t in screen.term]
    write_csv(screen, outputs["screen"])
    write_csv(pd.DataFrame(fit.pruned.history, columns=["round", "term", "cost", "status", "sse", "sse_before",
                                                       "dropped"]), outputs["prune"])
    const_sse = [constant_row(p, "disturbance", item.trial.number)["sse"] for p, item in zip(constant_paths, training)]
    sse = fit.final.score.sse
    summary = {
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
        "screen": {"method": settings["screen"].method, **settings["screen"].options,
                   "min_abs_theta_rad": settings["screen"].min_abs_theta_rad, "skip_s": settings["screen"].skip_s,
                   "n_samples": fit.n_samples, "n_candidates": len(settings["library"].terms),
                   "n_aliases": len(fit.aliases), "terms": list(fit.screen.terms_)},
        "refit_start": {"status": fit.start.status, "sse": fit.start.sse, "terms": list(fit.start.law.terms)},
        "threshold": settings["threshold"],
        "seconds": fit.seconds,
    }
    write_json(summary, outputs["fit"])
    log.info("model %s: %s, improvement on its training trials %s", name, fit.status,
             ", ".join(f"{v:.3f}" if v is not None else "n/a" for v in summary["improvement"]))
    return fit


# ---- rule law_performance -------------------------------------------------------------

def evaluate_law(law: StiffnessLaw, params: NMMParams, trial: Trial, const: dict) -> dict:
    """One law on one trial against the trial's optimized constant stiffness."""
    result = simulate_trial(params, trial, law=law)
    status = law_status(not result.ok, result.n_pinned)
    sse_law = result.sse(trial.theta) if result.ok else np.nan
    sse_const = const["sse"]
    scored = status == st.OK and np.isfinite(sse_law) and np.isfinite(sse_const)
    improvement = 1.0 - sse_law / sse_const if scored else np.nan
    return {"sse_const": sse_const, "sse_law": sse_law, "improvement": improvement, "status": status,
            "n_pinned": int(result.n_pinned), "K_const": const["K"]}


def evaluate_subject(subject: str, models: Mapping[str, Sequence[Mapping]], laws: Mapping[str, StiffnessLaw],
                     trial_paths: Sequence, nmm_path, constant_path) -> pd.DataFrame:
    """Every model's law on every trial of one subject (rows of :data:`EVALUATION_COLUMNS`)."""
    params = NMMParams.load(nmm_path)
    rows = []
    for path in trial_paths:
        trial = Trial.load(path)
        const = constant_row(constant_path, trial.task, trial.number)
        sse_nmm = simulate_trial(params, trial).sse(trial.theta)  # the subject's constant-stiffness NMM (Fig. 2.5)
        for name, law in laws.items():
            train = trial.task == "disturbance" and any(
                ref["subject"] == subject and int(ref["trial"]) == trial.number for ref in models[name])
            rows.append({"model": name, "subject": subject, "task": trial.task, "trial": trial.number,
                         "train": train, **evaluate_law(law, params, trial, const), "sse_nmm": sse_nmm})
    return pd.DataFrame(rows, columns=list(EVALUATION_COLUMNS))


def run_performance(models: Mapping[str, Sequence[Mapping]], law_paths: Sequence, subjects: Sequence[str],
                    trial_paths: Sequence, nmm_paths: Sequence, constant_paths: Sequence, outputs: Mapping,
                    log: logging.Logger | None = None) -> pd.DataFrame:
    """Rule ``law_performance``: every model on every trial of every subject (CONTRACT §3).

    ``law_paths`` is aligned with ``models``; ``nmm_paths`` and
    ``constant_paths`` with ``subjects``; ``trial_paths`` holds every subject's
    50 Hz trials (``results/trials/{subject}/...``). ``outputs`` maps each model
    to its ``(performance.csv, step.csv)``.
    """
    log = log or logging.getLogger(__name__)
    laws = {name: StiffnessLaw.load(path, k_min=K_MIN, k_max=K_MAX) for name, path in zip(models, law_paths,
                                                                                             strict=True)}
    by_subject = {s: [p for p in trial_paths if Path(p).parts[-3] == s] for s in subjects}
    frames = [evaluate_subject(s, models, laws, by_subject[s], nmm, const)
              for s, nmm, const in zip(subjects, nmm_paths, constant_paths, strict=True)]
    table = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=list(EVALUATION_COLUMNS))
    for model, (out_performance, out_step) in outputs.items():
        mine = table[table.model == model]
        dist = mine[mine.task == "disturbance"].sort_values(["subject", "trial"], ignore_index=True)
        step = mine[mine.task == "step"].sort_values(["subject", "trial"], ignore_index=True).copy()
        scored = step.status == st.OK
        step["ratio"] = (step.sse_law / step.sse_const).where(scored)
        step["ratio_nmm"] = (step.sse_law / step.sse_nmm).where(scored)
        write_csv(dist[list(PERFORMANCE_COLUMNS)], out_performance)
        write_csv(step[list(STEP_COLUMNS)], out_step)
        for (subject, train), group in dist.groupby(["subject", "train"]):
            log.info("%s, %s %s trials: median improvement %.3f (%d trials, statuses %s)", model, subject,
                     "training" if train else "other", group.improvement.median(), len(group),
                     group.status.value_counts().to_dict())
        if len(step):
            for subject, group in step.groupby("subject"):
                log.info("%s on %s's %d step trials: SSE law / trial's constant K median %.3f (%.3f-%.3f), "
                         "law / subject's NMM median %.3f (%.3f-%.3f), statuses %s", model, subject, len(group),
                         group.ratio.median(), group.ratio.min(), group.ratio.max(), group.ratio_nmm.median(),
                         group.ratio_nmm.min(), group.ratio_nmm.max(), group.status.value_counts().to_dict())
    return table

