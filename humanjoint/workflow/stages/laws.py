"""Stage ``laws``: each model's law, every law on every trial, recovery of hidden laws, Tables 5.1-5.5 (Chapter 5).

* :func:`run_model` (rule ``law_model``): one model's law from its training
  trials -> ``coefficients.csv``, ``law.json``, ``screen.csv``, ``prune.csv``, ``fit.json``;
* :func:`run_performance` (rule ``law_performance``): every model's law on every
  trial of every subject -> per model ``performance.csv`` and ``step.csv``
  (one job for all: a simulation costs milliseconds, a job's start seconds);
* :func:`run_recovery` (rule ``law_recovery``): each model against the hidden
  law of its synthetic training subjects -> ``recovery.csv``;
* :func:`write_tables` (rule ``law_tables``): Tables 5.1-5.5 as CSV and Markdown.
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
from ...laws.evaluate import (
    EVALUATION_COLUMNS,
    coefficient_table,
    constant_row,
    evaluate_subject,
    model_summary,
    performance_tables,
    prune_table,
    screen_table,
    settings_from_config,
)
from ...laws.model import LawFit, TrainingTrial, fit_law
from ...laws.recovery import hidden_law, recovery_table
from ...laws.tables import law_tables
from ...nmm import NMMParams, StiffnessLaw
from ...nmm.params import K_MAX, K_MIN
from ..atomic import write_csv, write_json, write_text
from ..truth import truth_subject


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
        ident = profile.identifiable.to_numpy(dtype=bool) if "identifiable" in profile else None
        out.append(TrainingTrial(params, trial, profile.k.to_numpy(dtype=float),
                                 row["K"] if np.isfinite(row["K"]) else params.K0, ident))
    return out


def run_model(name: str, train: Sequence[Mapping], trial_paths, profile_paths, nmm_paths, constant_paths,
              laws_cfg: Mapping | None, outputs: Mapping, log: logging.Logger | None = None, *,
              task: str = "disturbance", position: Mapping | None = None) -> LawFit:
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
        Paths ``coefficients``, ``law``, ``screen``, ``prune``, ``fit``.
    task : str
        The model's task: a ``position`` model is fitted on the torque
        (:func:`humanjoint.workflow.stages.position.run_position_model`, config ``position``).
    """
    log = log or logging.getLogger(__name__)
    if task == "position":
        from .position import run_position_model

        return run_position_model(name, train, trial_paths, profile_paths, constant_paths, position or {},
                                  laws_cfg or {}, outputs, log)
    training = load_training(trial_paths, profile_paths, nmm_paths, constant_paths)
    settings = settings_from_config(laws_cfg)
    fit = fit_law(training, **settings)
    write_csv(coefficient_table(fit), outputs["coefficients"])
    write_json(fit.final.law.to_dict(), outputs["law"])
    write_csv(screen_table(fit), outputs["screen"])
    write_csv(prune_table(fit), outputs["prune"])
    const_sse = [constant_row(pd.read_csv(p), "disturbance", item.trial.number)["sse"]
                 for p, item in zip(constant_paths, training)]
    summary = model_summary(name, train, fit, settings, const_sse)
    write_json(summary, outputs["fit"])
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
    frames = [evaluate_subject(s, models, laws, [Trial.load(p) for p in files[s]], NMMParams.load(nmm),
                               pd.read_csv(const))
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
        # the position models are scored by the torque, on the position trials (humanjoint/laws/position.py)
        from .position import write_position_performance

        write_position_performance({m: all_models[m] for m in position_models}, law_of, dict(fit_paths or {}),
                                   all_trials, dict(zip(subjects, constant_paths, strict=True)),
                                   {m: all_outputs[m] for m in position_models}, log)
    return table


def run_recovery(models: Mapping[str, Sequence[Mapping]], law_paths: Mapping, performance_paths: Mapping,
                 truth_dirs: Mapping, trial_paths: Sequence, nmm_paths: Mapping, constant_paths: Mapping,
                 outputs: Mapping, log: logging.Logger | None = None) -> dict[str, pd.DataFrame]:
    """Rule ``law_recovery``: every model in ``outputs`` against its synthetic training subjects' hidden laws.

    ``trial_paths`` holds the synthetic subjects' disturbance trials; the
    mappings are keyed by model (``law_paths``, ``performance_paths``,
    ``outputs``) or by subject (``truth_dirs``, ``nmm_paths``, ``constant_paths``).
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
        table = recovery_table(model, models[model], StiffnessLaw.load(law_paths[model]),
                               pd.read_csv(performance_paths[model]), subjects)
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
