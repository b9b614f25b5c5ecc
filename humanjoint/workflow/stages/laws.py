"""Stage ``laws``: each model's law, every law on every trial, recovery of hidden laws, Tables 5.1-5.5 (Chapter 5).

* :func:`run_model` (rule ``law_model``): one model's law from its training
  trials -> ``coefficients.csv``, ``law.json``, ``screen.csv``, ``prune.csv``, ``fit.json``;
* :func:`run_performance` (rule ``law_performance``): every model's law on every
  trial of every subject -> per model ``performance.csv`` and ``step.csv``
  (one job for all: a simulation costs milliseconds, a job's start seconds);
* :func:`run_recovery` (rule ``law_recovery``): each model against the hidden
  law of its synthetic training subjects -> ``recovery.csv``;
* :func:`write_tables` (rule ``law_tables``): Tables 5.1-5.5 as CSV and Markdown;
* :func:`run_position_law_recovery` (rule ``position_law_recovery``): each imposed-position
  model against its synthetic subjects' hidden k(θ_op).

A model's task decides its paradigm: a ``position`` model's law is found and
scored by the torque of the impedance model (:mod:`humanjoint.laws.position`,
:mod:`humanjoint.paradigms.impedance.law`), the others' by the NMM in closed loop.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from ... import status as st
from ...io.trial import Trial
from ...io.trials import read_table
from ...laws import position
from ...laws.decisions import decision_table, screen_decisions
from ...laws.evaluate import (
    CONTROLLER_COLUMNS,
    EVALUATION_COLUMNS,
    STEP_COLUMNS,
    coefficient_table,
    constant_row,
    controller_table,
    evaluate_subject,
    model_params,
    model_summary,
    performance_tables,
    prune_table,
    screen_table,
    settings_from_config,
)
from ...laws.model import LawFit, TrainingTrial, fit_law
from ...laws.position import PositionLawFit
from ...laws.recovery import hidden_law, recovery_table
from ...laws.tables import law_tables
from ...nmm import NMMParams, StiffnessLaw
from ...nmm.params import K_MAX, K_MIN
from ...paradigms.impedance.law import POSITION_SIGNAL_SET, PositionLaw, PositionTraining
from ...paradigms.impedance.law import score_law as score_position
from ..atomic import write_csv, write_json, write_text
from ..truth import truth_subject
from .position import constants_of, with_reflex


def by_subject(trial_paths: Sequence, subjects) -> dict[str, list]:
    """Trial files ``results/trials/{subject}/{task}/trial{NN}.parquet`` grouped by subject."""
    return {s: [p for p in trial_paths if Path(p).parts[-3] == s] for s in subjects}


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
        row = constant_row(pd.read_csv(constant_path), "disturbance", trial.number)
        identifiable, band = profile_band(profile)
        out.append(TrainingTrial(params, trial, profile.k.to_numpy(dtype=float),
                                 row["K"] if np.isfinite(row["K"]) else params.K0, identifiable, band,
                                 row["status"]))
    return out


def profile_band(profile: pd.DataFrame) -> tuple[np.ndarray | None, np.ndarray | None]:
    """A profile table's ``identifiable`` mask and 95 % band ``(k_lo, k_hi)`` [N m/rad], shape (N,), (N, 2).

    A profile without a band (columns missing or all NaN: no noise model, or a
    failed fit) gives neither: its ``identifiable`` column then holds the
    |theta| fallback of Chapter 4, and a sample rule that reads the band must
    refuse the profile by name instead of screening that fallback.
    """
    band = profile[["k_lo", "k_hi"]].to_numpy(dtype=float) if {"k_lo", "k_hi"} <= set(profile) else None
    if band is None or not np.isfinite(band).any():
        return None, None
    identifiable = profile["identifiable"].to_numpy(dtype=bool) if "identifiable" in profile else None
    return identifiable, band


def run_model(name: str, train: Sequence[Mapping], trial_paths, profile_paths, nmm_paths, constant_paths,
              laws_cfg: Mapping | None, outputs: Mapping, log: logging.Logger | None = None, *,
              step_paths: Sequence = (), task: str = "disturbance", position: Mapping | None = None) -> LawFit:
    """Rule ``law_model``: fit one model and write its files.

    Parameters
    ----------
    name : str
        Model name (config ``models``).
    train : sequence of mapping
        ``{subject, trial}`` of each training trial (for the record).
    trial_paths, profile_paths, nmm_paths, constant_paths : sequence of path
        Aligned per training trial: analysis trial, its Chapter 4 profile, its
        subject's constants and constant-fit table.
    laws_cfg : mapping
        Config ``laws``.
    outputs : mapping
        Paths ``coefficients``, ``law``, ``screen``, ``prune``, ``fit``, ``controller``, ``decisions``
        (each choice the law depends on and how the held-out data decided it, :mod:`humanjoint.laws.decisions`).
    step_paths : sequence of path
        The training subjects' step trials (evidence of the joint refit with the controller).
    task : str
        The model's task: a ``position`` model is fitted on the torque
        (:func:`run_position_model`, config ``position``); its ``controller``
        table is empty (the impedance model has no controller).
    """
    log = log or logging.getLogger(__name__)
    if task == "position":
        fit = run_position_model(name, train, trial_paths, profile_paths, constant_paths, position or {},
                                 laws_cfg or {}, outputs, log)
        if "controller" in outputs:
            write_csv(pd.DataFrame(columns=list(CONTROLLER_COLUMNS)), outputs["controller"])
        if "decisions" in outputs:
            write_csv(decision_table([*getattr(fit, "decisions", []),
                                      *screen_decisions(fit.screen, getattr(fit.screen, "rule", ""))]),
                      outputs["decisions"])
        return fit
    training = load_training(trial_paths, profile_paths, nmm_paths, constant_paths)
    settings = settings_from_config(laws_cfg)
    steps = [Trial.load(p) for p in step_paths]
    fit = fit_law(training, **settings, steps=steps)
    if "controller" in outputs:
        write_csv(controller_table(fit, training[0].trial.subject, training[0].params), outputs["controller"])
    write_csv(coefficient_table(fit), outputs["coefficients"])
    if "decisions" in outputs:
        write_csv(decision_table(fit.decisions), outputs["decisions"])
    write_json(fit.final.law.to_dict(), outputs["law"])
    write_csv(screen_table(fit), outputs["screen"])
    write_csv(prune_table(fit), outputs["prune"])
    const_sse = [constant_row(pd.read_csv(p), "disturbance", item.trial.number)["sse"]
                 for p, item in zip(constant_paths, training)]
    summary = model_summary(name, train, fit, settings, const_sse)
    write_json(summary, outputs["fit"])
    if fit.joint is not None:
        log.info("joint refit with the controller: %s, %s; free %s", fit.joint.status, fit.joint.message,
                 {k: round(v, 4) for k, v in fit.joint.values.items()})
    log.info("model %s: %s, improvement on its training trials %s", name, fit.status,
             ", ".join(f"{v:.3f}" if v is not None else "n/a" for v in summary["improvement"]))
    return fit


def run_performance(models: Mapping[str, Sequence[Mapping]], law_paths: Sequence, subjects: Sequence[str],
                    trial_paths: Sequence, nmm_paths: Sequence, constant_paths: Sequence, outputs: Mapping,
                    log: logging.Logger | None = None, *, tasks: Mapping[str, str] | None = None,
                    fit_paths: Mapping | None = None) -> pd.DataFrame:
    """Rule ``law_performance``: every model on every trial of every subject.

    ``law_paths`` is aligned with ``models``; ``nmm_paths`` and
    ``constant_paths`` with ``subjects``; ``trial_paths`` holds every subject's
    analysis trials. ``outputs`` maps each model to its ``(performance.csv, step.csv)``.
    ``tasks`` gives each model's task: the ``position`` models are scored on
    the position trials by the torque (their ``fit_paths``: model -> ``fit.json``),
    the others on the thesis's tasks.
    """
    log = log or logging.getLogger(__name__)
    tasks = dict(tasks or {})
    position_models = [m for m in models if tasks.get(m) == "position"]
    law_of = dict(zip(models, law_paths, strict=True))
    all_models, all_outputs, all_trials = models, outputs, trial_paths
    if position_models:
        keep = [i for i, m in enumerate(models) if m not in position_models]
        law_paths = [law_paths[i] for i in keep]
        models = {m: refs for m, refs in models.items() if m not in position_models}
        outputs = {m: out for m, out in outputs.items() if m not in position_models}
    trial_paths = [p for p in trial_paths if Path(p).parts[-2] != "position"]  # the NMM scores the thesis's tasks
    laws = {name: StiffnessLaw.load(path, k_min=K_MIN, k_max=K_MAX) for name, path in zip(models, law_paths,
                                                                                             strict=True)}
    files = by_subject(trial_paths, subjects)
    fit_paths = dict(fit_paths or {})  # model -> fit.json: the constants each law was refitted with
    fits = {name: json.loads(Path(fit_paths[name]).read_text()) for name in models if name in fit_paths}
    frames = [evaluate_subject(s, models, laws, [Trial.load(p) for p in files[s]], NMMParams.load(nmm),
                               pd.read_csv(const), fits)
              for s, nmm, const in zip(subjects, nmm_paths, constant_paths, strict=True)
              if files[s]]  # a subject of position trials only has none of the thesis's (an empty frame would
    # turn the float columns into objects, which the CSV writer then prints at full precision)
    table = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=list(EVALUATION_COLUMNS))
    for model, (out_performance, out_step) in outputs.items():
        dist, step = performance_tables(table, model)
        write_csv(dist, out_performance)
        write_csv(step, out_step)
        for (subject, train), group in dist.groupby(["subject", "train"]):
            log.info("%s, %s %s trials: median improvement %.3f (%d trials, statuses %s)", model, subject,
                     "training" if train else "other", group.improvement.median(), len(group),
                     group.status.value_counts().to_dict())
        for subject, group in step.groupby("subject"):
            log.info("%s on %s's %d step trials: SSE law / trial's constant K median %.3f (%.3f-%.3f), "
                     "law / subject's NMM median %.3f (%.3f-%.3f), statuses %s", model, subject, len(group),
                     group.ratio.median(), group.ratio.min(), group.ratio.max(), group.ratio_nmm.median(),
                     group.ratio_nmm.min(), group.ratio_nmm.max(), group.status.value_counts().to_dict())
    if position_models:
        # the position models are scored by the torque, on the position trials
        write_position_performance({m: all_models[m] for m in position_models}, law_of, fit_paths,
                                   all_trials, dict(zip(subjects, constant_paths, strict=True)),
                                   {m: all_outputs[m] for m in position_models}, log)
    return table


def run_recovery(models: Mapping[str, Sequence[Mapping]], law_paths: Mapping, performance_paths: Mapping,
                 truth_dirs: Mapping, trial_paths: Sequence, nmm_paths: Mapping, constant_paths: Mapping,
                 outputs: Mapping, log: logging.Logger | None = None,
                 fit_paths: Mapping | None = None,
                 coefficient_paths: Mapping | None = None) -> dict[str, pd.DataFrame]:
    """Rule ``law_recovery``: every model in ``outputs`` against its synthetic training subjects' hidden laws.

    ``trial_paths`` holds the synthetic subjects' disturbance trials; the
    mappings are keyed by model (``law_paths``, ``performance_paths``,
    ``outputs``) or by subject (``truth_dirs``, ``nmm_paths``, ``constant_paths``). With ``fit_paths``
    (model -> ``fit.json``) the hidden law runs with the constants the model's law was refitted with, so
    that both laws are scored in the same NMM; with ``coefficient_paths`` (model -> ``coefficients.csv``)
    each fitted term's error is also given in units of its standard error.
    """
    log = log or logging.getLogger(__name__)
    files = by_subject(trial_paths, truth_dirs)
    subjects = {}
    for s, truth_dir in truth_dirs.items():
        subjects[s] = {"hidden": hidden_law(truth_subject(truth_dir), f"{truth_dir}/truth/subject.json"),
                       "trials": [Trial.load(p) for p in files[s]], "params": NMMParams.load(nmm_paths[s]),
                       "constants": pd.read_csv(constant_paths[s])}
    tables = {}
    for model, out_csv in outputs.items():
        fit = json.loads(Path(fit_paths[model]).read_text()) if fit_paths else None
        mine = {s: {**d, "params": model_params(fit, s, d["params"], models[model])} for s, d in subjects.items()}
        stderr = None
        if coefficient_paths:
            coef = pd.read_csv(coefficient_paths[model])
            stderr = dict(zip(coef.term, coef.stderr))
        table = recovery_table(model, models[model], StiffnessLaw.load(law_paths[model]),
                               pd.read_csv(performance_paths[model]), mine, stderr)
        write_csv(table, out_csv)
        for subject, group in table.groupby("subject"):
            roles = group.groupby("role").term.apply(list).to_dict()
            log.info("%s vs the hidden law of %s: found %s, missed %s, extra %s; hidden law improves %.3f (train) "
                     "%.3f (other), the fitted one %.3f / %.3f", model, subject, roles.get("found", []),
                     roles.get("missed", []), roles.get("extra", []), group.hidden_improvement_train.iloc[0],
                     group.hidden_improvement_other.iloc[0], group.law_improvement_train.iloc[0],
                     group.law_improvement_other.iloc[0])
        tables[model] = table
    return tables


def write_tables(models: Mapping[str, Sequence[Mapping]], roles: Mapping[str, str], coefficient_paths: Mapping,
                 performance_paths: Mapping, fit_paths: Mapping, out: Mapping,
                 synthetic: bool = True) -> dict[str, pd.DataFrame]:
    """Rule ``law_tables``: every table whose models exist; ``out`` maps ``table5_N`` to ``(csv, md)``."""
    tables = law_tables(models, roles, {n: pd.read_csv(p) for n, p in coefficient_paths.items()},
                        {n: pd.read_csv(p) for n, p in performance_paths.items()},
                        {n: json.loads(Path(p).read_text()) for n, p in fit_paths.items()}, list(out), synthetic)
    for key, (table, text) in tables.items():
        csv_path, md_path = out[key]
        write_csv(table, csv_path)
        write_text(text, md_path)
    return {key: table for key, (table, _) in tables.items()}


def _model_context(trial_paths, profile_paths, nmm_paths, constant_paths, step_paths, other_paths):
    training = load_training(trial_paths, profile_paths, nmm_paths, constant_paths)
    return (training, [Trial.load(p) for p in step_paths], [Trial.load(p) for p in other_paths],
            pd.read_csv(constant_paths[0]))


def run_robustness(models: Mapping[str, Mapping], laws_cfg: Mapping, out_csv,
                    log: logging.Logger | None = None) -> pd.DataFrame:
    """Rule ``law_robustness``: every model's law under the caps and filters of ``laws.robustness``.

    ``models`` maps each model to its inputs (``trials profiles nmm constant steps other``, as
    :meth:`humanjoint.workflow.plan.Plan.robustness_inputs` names them).
    """
    from ...laws.studies import ROBUSTNESS_COLUMNS, robustness_rows

    log = log or logging.getLogger(__name__)
    settings = settings_from_config(laws_cfg)
    spec = dict(laws_cfg.get("robustness") or {})
    rows = []
    for model, files in models.items():
        training, steps, other, constants = _model_context(*(files[k] for k in (
            "trials", "profiles", "nmm", "constant", "steps", "other")))
        new = robustness_rows(model, training, steps, other, constants, settings,
                               spec.get("max_terms", [12, 16, 20, None]),
                               spec.get("filters", [["identifiable", 1.0], ["identifiable", 5.0], ["band", 3.0],
                                                        [0.05, 3.0], [0.0, 3.0], [0.1, 3.0]]))
        for row in new:
            log.info("%s, %s: cap %s, samples %s (|theta| >= %s) after %s s: %s (%s), improvement train %.3f other %.3f",
                     model, row["varied"], row.get("max_terms"), row["samples"], row["min_abs_theta_rad"], row["skip_s"],
                     row.get("terms"), row["status"], row.get("improvement_train", np.nan),
                     row.get("improvement_other", np.nan))
        rows += new
    table = pd.DataFrame(rows, columns=list(ROBUSTNESS_COLUMNS))
    write_csv(table, out_csv)
    return table


def run_comparison(models: Mapping[str, Mapping], laws_cfg: Mapping, out_csv,
                   log: logging.Logger | None = None) -> pd.DataFrame:
    """Rule ``law_comparison``: every selection method of ``laws.comparison.methods`` on each model.

    ``models`` maps each model to its inputs as :func:`run_robustness`, plus ``truth`` (the folder of
    its synthetic training subject's ground truth).
    """
    from ...laws.studies import COMPARISON_COLUMNS, comparison_rows, describe_comparison_row

    log = log or logging.getLogger(__name__)
    settings = settings_from_config(laws_cfg)
    methods = list((laws_cfg.get("comparison") or {}).get("methods") or ["forward:cv", "stepwise"])
    rows = []
    for model, files in models.items():
        training, steps, other, constants = _model_context(*(files[k] for k in (
            "trials", "profiles", "nmm", "constant", "steps", "other")))
        truth = files["truth"][0] if isinstance(files["truth"], (list, tuple)) else files["truth"]
        hidden = hidden_law(truth_subject(truth), f"{truth}/truth/subject.json")
        new = comparison_rows(model, training[0].trial.subject, training, steps, other, constants, settings,
                              methods, hidden)
        for row in new:
            log.info("%s", describe_comparison_row(row))
        rows += new
    table = pd.DataFrame(rows, columns=list(COMPARISON_COLUMNS))
    write_csv(table, out_csv)
    return table


def grouped_inputs(named) -> dict[str, dict]:
    """A rule's named inputs ``{model}__{kind}`` grouped as model -> kind -> list of paths."""
    out: dict[str, dict] = {}
    for key in named.keys():
        model, _, kind = key.partition("__")
        if kind:
            value = named[key]
            out.setdefault(model, {})[kind] = [value] if isinstance(value, str) else list(value)
    return out


# ---- imposed-position models: the impedance paradigm -----------------------------------

def position_training(trial_paths: Sequence, profile_paths: Sequence, constant_paths: Sequence,
                      strict: bool = True) -> list[PositionTraining]:
    """A position model's training trials with their profiles (k and band), constant T0 and reflex torque.

    A trial whose constant fit is not ``ok`` stops the stage (``strict``) or is left out.
    """
    from ...paradigms.impedance.reflex import reflex_torque

    out = []
    for trial_path, profile_path, constant_path in zip(trial_paths, profile_paths, constant_paths, strict=True):
        trial = Trial.load(trial_path)
        profile, _ = read_table(profile_path, required=("t", "k"))
        values, reflex, _, status = constants_of(constant_path, trial.number)
        if values is None:
            if strict:
                raise RuntimeError(f"{trial_path}: the trial's constant fit is '{status}'; it cannot train a law")
            continue
        out.append(PositionTraining(trial, profile.k.to_numpy(dtype=float), values["T0"],
                                    reflex_torque(trial, reflex) if reflex else None, profile_band(profile)[1]))
    return out


def run_position_model(name: str, train: Sequence[Mapping], trial_paths, profile_paths, constant_paths,
                       position_cfg: Mapping, laws_cfg: Mapping, outputs: Mapping,
                       log: logging.Logger | None = None) -> PositionLawFit:
    """Rule ``law_model`` for a position model: screen, torque refit, 3 % rule; its files as a disturbance model's."""
    log = log or logging.getLogger(__name__)
    training = position_training(trial_paths, profile_paths, constant_paths)
    settings = position.settings_from_config(position_cfg, laws_cfg)
    fit = position.fit_position_law(training, **settings)
    final = fit.final
    write_csv(coefficient_table(fit, POSITION_SIGNAL_SET), outputs["coefficients"])
    write_json(final.law.to_dict(), outputs["law"])
    write_csv(screen_table(fit, POSITION_SIGNAL_SET), outputs["screen"])
    write_csv(prune_table(fit), outputs["prune"])
    scores = [score_position(final.law, item, B=final.B, inertia=final.inertia) for item in training]
    write_json(position.model_summary(name, train, fit, settings, training, scores), outputs["fit"])
    log.info("position model %s: %s, terms %s, B %.4g I %.4g; torque VAF on its training trials %s (constant %s)",
             name, fit.status, list(final.law.terms), final.B, final.inertia,
             ", ".join(f"{s['vaf_law']:.1f}" for s in scores), ", ".join(f"{s['vaf_const']:.1f}" for s in scores))
    return fit


#: Columns of a position model's ``performance.csv``.
POSITION_PERFORMANCE_COLUMNS = ("subject", "trial", "train", "sse_const", "sse_law", "improvement", "vaf_const",
                                "vaf_law", "status", "n_pinned", "K_const", "T0_offset")


def position_model(law_path, fit_path) -> tuple[PositionLaw, dict]:
    """A position model's law (with its k bounds) and its ``fit.json``."""
    fit = json.loads(Path(fit_path).read_text())
    return PositionLaw.load(law_path, k_min=fit["k_bounds"][0], k_max=fit["k_bounds"][1]), fit


def position_items(trial_paths: Sequence, constant_paths: Mapping) -> dict:
    """(subject, trial) -> the position trial with its T0 and held reflex torque, or the status of its constant fit."""
    from ...paradigms.impedance.reflex import reflex_torque

    items = {}
    for path in trial_paths:
        trial = Trial.load(path)
        if trial.task != "position":
            continue
        values, reflex, _, status = constants_of(constant_paths[trial.subject], trial.number)
        items[(trial.subject, trial.number)] = status if values is None else PositionTraining(
            trial, None, values["T0"], reflex_torque(trial, reflex) if reflex else None)
    return items


def position_performance(name: str, train: Sequence[Mapping], law_path, fit_path, trial_paths: Sequence,
                         constant_paths: Mapping) -> pd.DataFrame:
    """One position model on every position trial of every subject (rows of :data:`POSITION_PERFORMANCE_COLUMNS`)."""
    law, fit = position_model(law_path, fit_path)
    keys = {(r["subject"], int(r["trial"])) for r in train}
    rows = []
    for (subject, number), item in position_items(trial_paths, constant_paths).items():
        row = {"subject": subject, "trial": number, "train": (subject, number) in keys}
        rows.append({**row, "status": item} if isinstance(item, str) else
                    {**row, **score_position(law, item, B=fit["B"], inertia=fit["I"])})
    table = pd.DataFrame(rows, columns=list(POSITION_PERFORMANCE_COLUMNS))
    return table.sort_values(["subject", "trial"], ignore_index=True)


def write_position_performance(models: Mapping, law_paths: Mapping, fit_paths: Mapping, trial_paths: Sequence,
                               constant_paths: Mapping, outputs: Mapping, log: logging.Logger | None = None) -> None:
    """The position models of rule ``law_performance``: ``performance.csv`` each (``step.csv`` empty: no step task)."""
    log = log or logging.getLogger(__name__)
    for model, (out_performance, out_step) in outputs.items():
        table = position_performance(model, models[model], law_paths[model], fit_paths[model], trial_paths,
                                     constant_paths)
        write_csv(table, out_performance)
        write_csv(pd.DataFrame(columns=list(STEP_COLUMNS)), out_step)
        for (subject, is_train), group in table.groupby(["subject", "train"]):
            log.info("%s, %s %s position trials: median torque VAF %.1f %% (constant %.1f %%), improvement %.3f",
                     model, subject, "training" if is_train else "other", group.vaf_law.median(),
                     group.vaf_const.median(), group.improvement.median())


def run_position_law_recovery(models: Mapping, law_paths: Mapping, fit_paths: Mapping, truth_dirs: Mapping,
                              outputs: Mapping, log: logging.Logger | None = None, *, trial_paths: Sequence = (),
                              position_cfg: Mapping | None = None, laws_cfg: Mapping | None = None,
                              constant_paths: Sequence = ()) -> dict:
    """Rule ``position_law_recovery``: each position model's k(θ_op) against its synthetic subjects' hidden one.

    Column ``reflex`` says whether the model held the reflex pathway on every
    training trial (stated, or decided per trial: read from the subjects'
    constant tables ``constant_paths``, ``{subject}.csv``). When it did not,
    the law is also found again with the pathway on the same training trials
    (their constants, profiles and reflex torque refitted), so that the
    recovery is read both ways.
    """
    from ...paradigms.impedance.reflex import reflex_torque
    from ...synth.position import PositionTruth

    log = log or logging.getLogger(__name__)
    position_cfg = dict(position_cfg or {})
    constant_cfg = position_cfg.get("constant") or {}
    # the recovery is also read with the pathway refitted unless the model held it on every training trial
    stated = constant_cfg.get("reflex", False)
    held_by_trial = {}
    for path in constant_paths:
        frame = pd.read_csv(path)
        for row in frame[frame.task == "position"].itertuples():
            held_by_trial[(str(row.subject), int(row.trial))] = bool(row.reflex)
    trials = [Trial.load(p) for p in trial_paths]
    tables = {}
    for model, out_csv in outputs.items():
        law, fit = position_model(law_paths[model], fit_paths[model])
        keys = [(r["subject"], int(r["trial"])) for r in models[model]]
        configured = stated is True or (stated == "auto" and bool(keys)
                                        and all(held_by_trial.get(key, False) for key in keys))
        training = []
        for subject in dict.fromkeys(s for s, _ in keys) if not configured else ():
            mine = sorted((t for t in trials if t.subject == subject), key=lambda t: t.number)
            for trial, values, pathway, profile in with_reflex(mine, position_cfg.get("constraints") or {},
                                                               constant_cfg.get("inertia", "subject")) if mine else ():
                if (subject, trial.number) in keys:
                    training.append(PositionTraining(trial, profile.k, values["T0"], reflex_torque(trial, pathway)))
        refitted = position.fit_position_law(training, **position.settings_from_config(position_cfg, laws_cfg or {})) \
            if training else None
        rows = []
        for subject in dict.fromkeys(r["subject"] for r in models[model]):
            if subject not in truth_dirs:
                continue
            record = truth_subject(truth_dirs[subject])
            truth = PositionTruth.from_config(record["position"])
            T0s = [c["T0"] for c in record["trial_constants"]]
            rows += [{**r, "reflex": configured} for r in position.law_recovery(model, subject, law, truth, fit, T0s)]
            if refitted is not None:
                rows += [{**r, "reflex": True} for r in position.law_recovery(
                    model, subject, refitted.final.law, truth, {"B": refitted.final.B, "I": refitted.final.inertia},
                    T0s)]
        table = pd.DataFrame(rows)
        write_csv(table, out_csv)
        for row in table.itertuples():
            if row.kind == "curve":
                log.info("%s vs %s's hidden k(theta_op)%s: RMS error %.3g N m/rad (%.3g of the mean), B %.3g (true "
                         "%.3g), I %.3g (true %.3g)", model, row.subject, " with the reflex pathway" if row.reflex else "",
                         row.rmse, row.rmse_rel, row.B, row.B_true, row.I, row.I_true)
        tables[model] = table
    return tables
