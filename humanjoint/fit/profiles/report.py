"""What a profile fit reports: its table on the analysis grid, its summary row, its recovery of a known k(t).

The recovery compares an optimized k(t) with the hidden true k(t) of a
synthetic trial, where theta is far enough from 0 for k to matter.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ... import status as st
from ...io.trial import Trial
from .base import ProfileResult

SUMMARY_COLUMNS = ("subject", "trial", "method", "sse_const", "sse_profile", "ratio", "seconds", "status",
                   "iterations", "k_start", "message")
PROFILE_COLUMNS = ("t", "k", "B", "theta_model", "theta_data")


def summary_row(trial: Trial, method: str, result: ProfileResult, sse_const: float, k_start: float,
                const_status: str = st.OK) -> dict:
    """The row of ``profiles/summary.csv`` for one trial and method (scores only when the fit is ``ok``)."""
    message = result.message
    if const_status != st.OK:
        message = f"constant fit {const_status}: started from K0, no sse_const; " + message
    return {
        "subject": trial.subject,
        "trial": trial.number,
        "method": method,
        "sse_const": sse_const,
        "sse_profile": result.sse if result.status == st.OK else float("nan"),
        "ratio": result.sse / sse_const if result.status == st.OK and np.isfinite(sse_const) else float("nan"),
        "seconds": result.seconds,
        "status": result.status,
        "iterations": result.iterations,
        "k_start": k_start,
        "message": message,
    }


def profile_frame(result: ProfileResult, trial: Trial) -> pd.DataFrame:
    """The profile on the analysis grid: ``t k B theta_model theta_data`` (SI)."""
    return pd.DataFrame({"t": trial.t, "k": result.k, "B": result.B_steps, "theta_model": result.theta_model,
                         "theta_data": trial.theta})


def recovery(profile: pd.DataFrame, meta: dict, truth: pd.DataFrame, min_abs_theta: float) -> dict:
    """Optimized vs hidden true k(t) where |theta_data| >= ``min_abs_theta`` [rad].

    ``profile`` and ``meta`` are a profile table and its metadata, ``truth`` the
    synthetic trial's ground truth on the analysis grid (``k``). Returns the
    number of identifiable samples, Pearson correlation, RMS error [N m/rad],
    RMS error relative to the true k's standard deviation there, and the mean
    error (bias).
    """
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
