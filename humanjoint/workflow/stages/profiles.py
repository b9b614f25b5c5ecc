"""Stage ``profiles``: one trial's optimized k(t) and B per method, their summary, their recovery (thesis Chapter 4)."""

from __future__ import annotations

import json
import logging
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from ... import status as st
from ...io.trial import Trial
from ...io.trials import read_table, read_trial
from ...nmm import NMMParams
from ...paradigms.base import paradigm_for
from ...profiles import ProfileConstraints, ProfileResult
from ...profiles.noise import FilterRecord
from ...profiles.report import SUMMARY_COLUMNS, profile_columns, profile_frame, recovery, summary_row
from ..atomic import write_csv, write_json, write_table
from ..truth import truth_trial


def constant_start(constant_csv, trial_number: int) -> tuple[float | None, float, str]:
    """The trial's constant-stiffness fit in ``{subject}.csv``: (K or None, SSE or NaN, status)."""
    table = pd.read_csv(constant_csv)
    row = table[(table.task == "disturbance") & (table.trial == trial_number)]
    if row.empty:
        return None, float("nan"), st.FAILED
    row = row.iloc[0]
    if row.status != st.OK:
        return None, float("nan"), str(row.status)
    return float(row.K), float(row.sse), st.OK


def fit_trial_profile(trial_path, nmm_json, constant_csv, method: str, constraints: ProfileConstraints,
                      solver: dict | None = None, analysis_steps: int | None = None,
                      regularization: str = "fixed",
                      regularization_settings: dict | None = None) -> tuple[ProfileResult, dict, Trial]:
    """Optimize one trial's profile with one method from the workflow's files; returns (result, summary row, trial).

    The trial's paradigm (:func:`humanjoint.paradigms.base.paradigm_for`) fits it,
    its closeness to the data chosen by ``regularization``
    (:data:`humanjoint.profiles.regularization.REGULARIZATION`, with its
    settings ``regularization_settings``); the trial's metadata gives the
    ingest filter its sensor noise is estimated through.
    """
    frame, trial_meta = read_trial(trial_path)
    trial = Trial.from_frame(frame, trial_meta)
    cut = ""
    if analysis_steps is not None and trial.n > analysis_steps:
        cut = (f"analysed the first {analysis_steps * trial.dt:.6g} s of {trial.n * trial.dt:.6g} s "
               f"(profiles.analysis_s); ")
        trial = trial.head(analysis_steps)
    try:
        record = FilterRecord.from_metadata(trial_meta)
    except ValueError:
        record = None  # the reml regularization then says why it cannot run
    params = NMMParams.load(nmm_json)
    K, sse_const, const_status = constant_start(constant_csv, trial.number)
    result = paradigm_for(trial.task).fit_profile(params, trial, method, constraints, solver, k_start=K,
                                                  regularization=regularization,
                                                  regularization_settings=regularization_settings,
                                                  filter_record=record)
    row = summary_row(trial, method, result, sse_const, params.K0 if K is None else K, const_status, regularization)
    if cut:
        row["message"] = cut + row["message"]
    return result, row, trial


def run_profile(trial_path, nmm_json, constant_csv, method, constraints: ProfileConstraints, out_parquet,
                out_row, solver=None, analysis_steps=None, regularization: str = "fixed",
                regularization_settings: dict | None = None, min_abs_theta: float = 0.05,
                log: logging.Logger | None = None) -> dict:
    """One disturbance trial and method of rule ``profiles_<subject>``: write ``profiles/{subject}/trial{NN}.{method}.parquet`` and its summary row.

    ``min_abs_theta`` [rad]: where a method computes no band, samples with
    smaller |theta| are marked not identifiable.
    """
    log = log or logging.getLogger(__name__)
    result, row, trial = fit_trial_profile(trial_path, nmm_json, constant_csv, method, constraints, solver,
                                           analysis_steps, regularization, regularization_settings)
    if row["message"].startswith("analysed the first"):
        log.warning("%s trial %02d: %s", trial.subject, trial.number, row["message"].split(";")[0])
    log.info("%s trial %02d %s: %s, SSE %.4g (constant %.4g, ratio %.3g) in %.3f s, %d iterations; %s",
             trial.subject, trial.number, method, row["status"], result.sse, row["sse_const"], row["ratio"],
             result.seconds, result.iterations, result.message)
    if result.noise:
        log.info("noise model: sensor SD %.3g rad (raw), torque SD %.3g N m; SSE with the torque %.3g, "
                 "expected noise SSE %.3g", row["sensor_sd"], row["sigma_w"], row["sse_fit"], row["sse_noise"])
    meta = {"subject": trial.subject, "trial": trial.number, "method": method, "synthetic": trial.synthetic,
            "status": result.status, "sse": result.sse, "B_intervals": result.B.tolist(),
            "constraints": constraints.__dict__, "regularization": regularization,
            "noise": {k: float(v) for k, v in result.noise.items()}}
    write_table(profile_frame(result, trial, min_abs_theta), out_parquet, meta, required=profile_columns("theta"))
    write_json(row, out_row)
    return row


def write_summary(row_files, out_csv) -> pd.DataFrame:
    """Rule ``profile_summary``: every (subject, trial, method) row in one table, with each row's ``task``
    (disturbance rows carry none: the column says so), the last column."""
    rows = [json.loads(Path(p).read_text()) for p in row_files]
    tasks = [row.get("task", "disturbance") for row in rows]
    table = pd.DataFrame(rows, columns=list(SUMMARY_COLUMNS))
    table["task"] = tasks
    parts = [table[table.task == "disturbance"]] + [table[table.task == t] for t in sorted(set(tasks) - {"disturbance"})]
    table = pd.concat([part.sort_values(["subject", "trial", "method"]) for part in parts])
    write_csv(table, out_csv)
    return table


def write_recovery(profile_files, truth_dirs: dict, min_abs_theta: float, out_csv, skip_s: float = 1.0) -> pd.DataFrame:
    """Rule ``profile_recovery``: one row per synthetic (subject, trial, method), scored where
    |theta| >= ``min_abs_theta`` [rad] after ``skip_s`` [s]."""
    rows = []
    for path in profile_files:
        profile, meta = read_table(path)
        truth = truth_trial(truth_dirs[meta["subject"]], "disturbance", meta["trial"])
        rows.append(recovery(profile, meta, truth, min_abs_theta, skip_s))
    table = pd.DataFrame(rows).sort_values(["subject", "trial", "method"])
    write_csv(table, out_csv)
    return table


#: Fewest trials whose own torque-noise estimates are pooled into the subject's (with fewer, each keeps its own).
MIN_POOLED_TRIALS = 2


def subject_torque_sd(trial_paths: Sequence, nmm_json, constant_csv, constraints: ProfileConstraints,
                      disturbance: Mapping, log: logging.Logger) -> float | None:
    """The subject's unknown-torque SD [N m]: the median of its disturbance trials' own REML estimates.

    First pass of ``reml``'s ``torque: subject`` (docs/methods/chapter4.md, "Whose torque noise"): every
    trial's ``full`` profile with its torque SD free. The unknown torque stands for the subject's motor noise,
    which one session does not change from trial to trial; a trial whose own REML estimate runs off (the
    torque explaining what k(t) should, k nearly flat) is an outlier of these estimates, and the median
    keeps it out. None (each trial keeps its own) with fewer than :data:`MIN_POOLED_TRIALS` estimates.
    """
    settings = {**(disturbance["regularization_settings"] or {}), "torque": "trial", "torque_sd": None}
    estimates = {}
    for path in trial_paths:
        result, row, trial = fit_trial_profile(path, nmm_json, constant_csv, "full", constraints,
                                               disturbance["solver"], disturbance["analysis_steps"], "reml", settings)
        sd = float(row.get("sigma_w", float("nan")))
        if result.status == st.OK and np.isfinite(sd) and sd > 0:
            estimates[trial.number] = sd
        else:
            log.warning("%s trial %02d: no torque-noise estimate of its own (%s: %s)", trial.subject, trial.number,
                        result.status, result.message)
    if len(estimates) < MIN_POOLED_TRIALS:
        log.warning("torque noise: %d trial estimate(s), fewer than %d: each trial keeps its own", len(estimates),
                    MIN_POOLED_TRIALS)
        return None
    sd = float(np.median(list(estimates.values())))
    log.info("torque noise of the subject: SD %.4g N m, the median of its trials' own (%s)", sd,
             ", ".join(f"{n}: {v:.3g}" for n, v in sorted(estimates.items())))
    return sd


def subject_settings(trial_paths: Sequence, nmm_json, constant_csv, constraints: ProfileConstraints,
                     disturbance: Mapping, log: logging.Logger, settings: Mapping | None = None) -> dict:
    """The regularization settings of a subject's disturbance profiles: ``settings`` (default ``disturbance``'s),
    with ``torque_sd`` the subject's (:func:`subject_torque_sd` over ``trial_paths``) where ``reml``'s
    ``torque: subject`` asks for it and no SD is stated; unchanged otherwise."""
    settings = dict((disturbance["regularization_settings"] if settings is None else settings) or {})
    if disturbance["regularization"] == "reml" and settings.get("torque", "trial") == "subject" \
            and settings.get("torque_sd") is None:
        sd = subject_torque_sd(trial_paths, nmm_json, constant_csv, constraints, disturbance, log)
        if sd is not None:
            settings["torque_sd"] = sd
    return settings


def profile_subject(jobs: Mapping[str, Sequence[Mapping]], nmm_json, constant_csv, disturbance: Mapping,
                    position: Mapping, log: logging.Logger | None = None) -> list[dict]:
    """Rule ``profiles_<subject>``: every profile of one subject's trials, each method (thesis Chapter 4).

    ``jobs``: :meth:`~humanjoint.workflow.plan.Plan.profile_jobs`, per task a
    list of ``trial``, ``method``, ``profile`` and ``row`` files. Disturbance
    trials go to :func:`run_profile` with ``disturbance``
    (:meth:`~humanjoint.workflow.plan.Plan.profile_params`), position trials
    to :func:`.position.run_position_profile` with ``position``
    (:meth:`~humanjoint.workflow.plan.Plan.position_profile_params`).
    Returns the summary rows.
    """
    log = log or logging.getLogger(__name__)
    rows = []
    if jobs.get("disturbance"):
        d = disturbance
        constraints = ProfileConstraints(**d["constraints"])
        trials = list(dict.fromkeys(job["trial"] for job in jobs["disturbance"]))
        settings = subject_settings(trials, nmm_json, constant_csv, constraints, d, log)
        for job in jobs["disturbance"]:
            rows.append(run_profile(job["trial"], nmm_json, constant_csv, job["method"], constraints, job["profile"],
                                    job["row"], solver=d["solver"], analysis_steps=d["analysis_steps"],
                                    regularization=d["regularization"],
                                    regularization_settings=settings,
                                    min_abs_theta=d["min_abs_theta"], log=log))
    if jobs.get("position"):
        from .position import run_position_profile

        p = position
        for job in jobs["position"]:
            rows.append(run_position_profile(job["trial"], constant_csv, job["method"], p["constraints"],
                                             job["profile"], job["row"], regularization=p["regularization"],
                                             settings=p["settings"], log=log))
    return rows
