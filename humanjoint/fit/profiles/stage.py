"""The profile stage of the workflow: one trial and method in, a profile file and summary row out.

Also the recovery report of the synthetic cohort: the optimized k(t) against
the hidden true k(t), where theta is far enough from 0 for k to matter.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
import pandas as pd

from ... import status as st
from ...io.trial import Trial
from ...io.trials import read_table, write_table
from ...nmm import NMMParams
from ...workflow.atomic import write_csv, write_json
from .base import ProfileConstraints, ProfileResult
from .baseline import SLSQPIntervalOptimizer
from .full import FullTrialOptimizer
from .interval import IntervalOptimizer

METHODS = {"interval": IntervalOptimizer, "full": FullTrialOptimizer, "interval_slsqp": SLSQPIntervalOptimizer}
SUMMARY_COLUMNS = ("subject", "trial", "method", "sse_const", "sse_profile", "ratio", "seconds", "status",
                   "iterations", "k_start", "message")
PROFILE_COLUMNS = ("t", "k", "B", "theta_model", "theta_data")


def make_optimizer(method: str, constraints: ProfileConstraints, solver: dict | None = None):
    """An optimizer by name (``interval``, ``full``, ``interval_slsqp``) with solver settings."""
    if method not in METHODS:
        raise ValueError(f"unknown profile method {method!r}; choose from {sorted(METHODS)}")
    solver = dict(solver or {})
    per_method = solver.pop(method, {}) or {}
    for name in METHODS:
        solver.pop(name, None)
    return METHODS[method](constraints, **{**solver, **per_method})


def constant_start(constant_csv, trial_number: int) -> tuple[float | None, float, str]:
    """The trial's constant-stiffness fit: (K or None, SSE or NaN, status)."""
    table = pd.read_csv(constant_csv)
    row = table[(table.task == "disturbance") & (table.trial == trial_number)]
    if row.empty:
        return None, float("nan"), st.FAILED
    row = row.iloc[0]
    if row.status != st.OK:
        return None, float("nan"), str(row.status)
    return float(row.K), float(row.sse), st.OK


def fit_trial_profile(trial_path, nmm_json, constant_csv, method: str, constraints: ProfileConstraints,
                      solver: dict | None = None, analysis_steps: int | None = None) -> tuple[ProfileResult, dict, Trial]:
    """Optimize one trial's profile with one method; returns (result, summary row, trial)."""
    trial = Trial.load(trial_path)
    if analysis_steps is not None and trial.n > analysis_steps:
        trial = trial.head(analysis_steps)
    params = NMMParams.load(nmm_json)
    K, sse_const, const_status = constant_start(constant_csv, trial.number)
    optimizer = make_optimizer(method, constraints, solver).fit(params, trial, k_start=K)
    result = optimizer.result_
    message = result.message
    if const_status != st.OK:
        message = f"constant fit {const_status}: started from K0, no sse_const; " + message
    row = {
        "subject": trial.subject,
        "trial": trial.number,
        "method": method,
        "sse_const": sse_const,
        "sse_profile": result.sse if result.status == st.OK else float("nan"),
        "ratio": result.sse / sse_const if result.status == st.OK and np.isfinite(sse_const) else float("nan"),
        "seconds": result.seconds,
        "status": result.status,
        "iterations": result.iterations,
        "k_start": params.K0 if K is None else K,
        "message": message,
    }
    return result, row, trial


def profile_frame(result: ProfileResult, trial: Trial) -> pd.DataFrame:
    return pd.DataFrame({"t": trial.t, "k": result.k, "B": result.B_steps, "theta_model": result.theta_model,
                         "theta_data": trial.theta})


def run_profile(trial_path, nmm_json, constant_csv, method, constraints: ProfileConstraints, out_parquet,
                out_row, solver=None, analysis_steps=None, log: logging.Logger | None = None) -> dict:
    """Rule ``profile_trial``: write ``profiles/{subject}/trial{NN}.{method}.parquet`` and its summary row."""
    log = log or logging.getLogger(__name__)
    result, row, trial = fit_trial_profile(trial_path, nmm_json, constant_csv, method, constraints, solver,
                                           analysis_steps)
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
    """Rule ``profile_summary``: every (subject, trial, method) row in one table."""
    rows = [json.loads(Path(p).read_text()) for p in row_files]
    table = pd.DataFrame(rows, columns=list(SUMMARY_COLUMNS)).sort_values(["subject", "trial", "method"])
    write_csv(table, out_csv)
    return table


def recovery(profile_parquet, truth_parquet, min_abs_theta: float) -> dict:
    """Optimized vs hidden true k(t) where |theta_data| >= ``min_abs_theta`` [rad].

    Returns the number of identifiable samples, Pearson correlation, RMS error
    [N m/rad], RMS error relative to the true k's standard deviation there, and
    the mean error (bias).
    """
    profile, meta = read_table(profile_parquet)
    truth = pd.read_parquet(truth_parquet)
    n = min(len(profile), len(truth))
    k = profile.k.to_numpy()[:n]
    k_true = truth.k.to_numpy()[:n]
    mask = np.abs(profile.theta_data.to_numpy()[:n]) >= min_abs_theta
    out = {"subject": meta.get("subject"), "trial": meta.get("trial"), "method": meta.get("method"),
           "status": meta.get("status"), "n_identifiable": int(mask.sum()), "fraction_identifiable": float(mask.mean())}
    if mask.sum() < 3 or meta.get("status") != st.OK:
        return {**out, "corr": np.nan, "rmse": np.nan, "rmse_rel": np.nan, "bias": np.nan}
    err = k[mask] - k_true[mask]
    return {**out, "corr": float(np.corrcoef(k[mask], k_true[mask])[0, 1]), "rmse": float(np.sqrt(np.mean(err**2))),
            "rmse_rel": float(np.sqrt(np.mean(err**2)) / max(np.std(k_true[mask]), 1e-12)),
            "bias": float(err.mean())}


def write_recovery(profile_files, truth_dirs: dict, min_abs_theta: float, out_csv) -> pd.DataFrame:
    """Rule ``profile_recovery``: one row per synthetic (subject, trial, method)."""
    rows = []
    for path in profile_files:
        _, meta = read_table(path)
        truth = Path(truth_dirs[meta["subject"]]) / "truth" / "disturbance" / f"trial{int(meta['trial']):02d}.parquet"
        rows.append(recovery(path, truth, min_abs_theta))
    table = pd.DataFrame(rows).sort_values(["subject", "trial", "method"])
    write_csv(table, out_csv)
    return table
