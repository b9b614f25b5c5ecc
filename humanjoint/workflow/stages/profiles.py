"""Stage ``profiles``: one trial's optimized k(t) and B per method, their summary, their recovery (thesis Chapter 4)."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import pandas as pd

from ... import status as st
from ...fit.paradigms import paradigm_for
from ...fit.profiles import ProfileConstraints, ProfileResult
from ...fit.profiles.report import PROFILE_COLUMNS, SUMMARY_COLUMNS, profile_frame, recovery, summary_row
from ...io.trial import Trial
from ...io.trials import read_table
from ...nmm import NMMParams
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
                      regularization: str = "fixed") -> tuple[ProfileResult, dict, Trial]:
    """Optimize one trial's profile with one method from the workflow's files; returns (result, summary row, trial).

    The trial's paradigm (:func:`humanjoint.fit.paradigms.paradigm_for`) fits it,
    its closeness to the data chosen by ``regularization``
    (:data:`humanjoint.fit.profiles.regularization.REGULARIZATION`).
    """
    trial = Trial.load(trial_path)
    cut = ""
    if analysis_steps is not None and trial.n > analysis_steps:
        cut = (f"analysed the first {analysis_steps * trial.dt:.6g} s of {trial.n * trial.dt:.6g} s "
               f"(profiles.analysis_s); ")
        trial = trial.head(analysis_steps)
    params = NMMParams.load(nmm_json)
    K, sse_const, const_status = constant_start(constant_csv, trial.number)
    result = paradigm_for(trial.task).fit_profile(params, trial, method, constraints, solver, k_start=K,
                                                  regularization=regularization)
    row = summary_row(trial, method, result, sse_const, params.K0 if K is None else K, const_status)
    if cut:
        row["message"] = cut + row["message"]
    return result, row, trial


def run_profile(trial_path, nmm_json, constant_csv, method, constraints: ProfileConstraints, out_parquet,
                out_row, solver=None, analysis_steps=None, regularization: str = "fixed",
                log: logging.Logger | None = None) -> dict:
    """Rule ``profile_trial``: write ``profiles/{subject}/trial{NN}.{method}.parquet`` and its summary row."""
    log = log or logging.getLogger(__name__)
    result, row, trial = fit_trial_profile(trial_path, nmm_json, constant_csv, method, constraints, solver,
                                           analysis_steps, regularization)
    if row["message"].startswith("analysed the first"):
        log.warning("%s trial %02d: %s", trial.subject, trial.number, row["message"].split(";")[0])
    log.info("%s trial %02d %s: %s, SSE %.4g (constant %.4g, ratio %.3g) in %.3f s, %d iterations; %s",
             trial.subject, trial.number, method, row["status"], result.sse, row["sse_const"], row["ratio"],
             result.seconds, result.iterations, result.message)
    meta = {"subject": trial.subject, "trial": trial.number, "method": method, "synthetic": trial.synthetic,
            "status": result.status, "sse": result.sse, "B_intervals": result.B.tolist(),
            "constraints": constraints.__dict__}
    write_table(profile_frame(result, trial), out_parquet, meta, required=PROFILE_COLUMNS)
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


def write_recovery(profile_files, truth_dirs: dict, min_abs_theta: float, out_csv) -> pd.DataFrame:
    """Rule ``profile_recovery``: one row per synthetic (subject, trial, method)."""
    rows = []
    for path in profile_files:
        profile, meta = read_table(path)
        truth = truth_trial(truth_dirs[meta["subject"]], "disturbance", meta["trial"])
        rows.append(recovery(profile, meta, truth, min_abs_theta))
    table = pd.DataFrame(rows).sort_values(["subject", "trial", "method"])
    write_csv(table, out_csv)
    return table
