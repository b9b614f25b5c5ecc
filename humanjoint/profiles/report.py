"""What a profile fit reports, for every paradigm: its table on the analysis grid, its summary row, its recovery.

The profile table holds ``t k B {signal}_model {signal}_data k_lo k_hi``, the
paradigm's extra columns, and ``identifiable`` (:func:`identifiable`). The
recovery compares an optimized k(t) with the hidden true k(t) of a synthetic
trial where k matters and after the first second (the scoring mask, fixed),
and counts how often the profile's band holds the truth. Each metric has one
definition (:func:`recovery`); ``rmse_rel`` is the RMS error over the
standard deviation of the truth on the samples compared.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import status as st
from ..io.trial import Trial
from .base import ProfileResult

SUMMARY_COLUMNS = ("subject", "trial", "method", "sse_const", "sse_profile", "ratio", "seconds", "status",
                   "iterations", "k_start", "regularization", "sse_fit", "sse_sensor", "sse_noise", "sensor_sd", "sigma_w",
                   "message")
#: Columns of every profile table, in order: ``{signal}`` is the paradigm's scored signal; extras go before
#: ``identifiable``.
PROFILE_COLUMNS = ("t", "k", "B", "{signal}_model", "{signal}_data", "k_lo", "k_hi", "identifiable")
#: recovery.csv's score columns (NaN unless the profile is ok)
RECOVERY_SCORES = ("corr", "rmse", "rmse_rel", "bias", "coverage", "coverage_all", "band_halfwidth",
                   "corr_identifiable", "rmse_rel_identifiable")
#: recovery.csv's columns
RECOVERY_COLUMNS = ("subject", "trial", "method", "status", "n_identifiable", "fraction_identifiable",
                    "fraction_band_identifiable", *RECOVERY_SCORES)


def profile_columns(signal: str, extras=()) -> tuple[str, ...]:
    """The profile table's columns for a paradigm predicting ``signal`` with extra columns ``extras``."""
    cols = [c.format(signal=signal) for c in PROFILE_COLUMNS]
    return (*cols[:-1], *extras, cols[-1])


def summary_row(trial: Trial, method: str, result: ProfileResult, sse_const: float, k_start: float,
                const_status: str = st.OK, regularization: str = "fixed") -> dict:
    """The row of ``profiles/summary.csv`` for one trial and method (scores only when the fit is ``ok``).

    ``sse_fit`` is the SSE of the regularized fit with its noise model's
    fitted torque, ``sse_sensor`` the sensor noise's expected SSE over the
    fitted samples, ``sse_noise`` the SSE the noise model expects of the
    profile (sensor noise plus the unknown torque's response), ``sensor_sd``
    the raw sensor noise SD [rad] and ``sigma_w`` the torque noise's SD [N m]
    (``reml``; NaN otherwise) [signal unit^2 for the SSEs]; ``task`` the trial's.
    """
    message = result.message
    if const_status != st.OK:
        message = f"constant fit {const_status}: started from K0, no sse_const; " + message
    ok = result.status == st.OK
    noise = result.noise or {}

    def score(key):
        return float(noise[key]) if ok and key in noise else float("nan")

    return {
        "subject": trial.subject,
        "task": trial.task,
        "trial": trial.number,
        "method": method,
        "sse_const": sse_const,
        "sse_profile": result.sse if ok else float("nan"),
        "ratio": result.sse / sse_const if ok and np.isfinite(sse_const) and sse_const > 0 else float("nan"),
        "seconds": result.seconds,
        "status": result.status,
        "iterations": result.iterations,
        "k_start": k_start,
        "regularization": regularization,
        "sse_fit": score("sse_with_torque"),
        "sse_sensor": score("sensor_sse"),
        "sse_noise": score("sse_noise"),
        "sensor_sd": float(noise["sensor_raw_sd"]) if "sensor_raw_sd" in noise else float("nan"),
        "sigma_w": score("sigma_w_nm"),
        "message": message,
    }


def identifiable(k: np.ndarray, k_lo: np.ndarray | None, k_hi: np.ndarray | None, x: np.ndarray,
                 min_abs: float) -> np.ndarray:
    """Where the data determine k(i): its band is narrower than the profile's own spread.

    With a band, sample i is identifiable when the band's half-width is below
    the standard deviation of k over the trial -- the data tell k(i) apart
    from the trial's typical stiffness. Without one (a fit that computes
    none), where ``|x| >= min_abs``, ``x`` the signal k multiplies (the NMM's
    angle [rad]), the fixed threshold.
    """
    if k_lo is None or k_hi is None or not np.all(np.isfinite(k_lo)) or not np.all(np.isfinite(k_hi)):
        return np.abs(x) >= min_abs
    half = 0.5 * (np.asarray(k_hi) - np.asarray(k_lo))
    return half < float(np.std(k))


def profile_frame(result: ProfileResult, trial: Trial, min_abs_theta: float = 0.05, *, signal: str = "theta",
                  data: np.ndarray | None = None, stiffness_input: np.ndarray | None = None,
                  extras: dict | None = None) -> pd.DataFrame:
    """The profile on the analysis grid: :func:`profile_columns` (SI).

    ``data`` is the measured ``signal`` (default the angle), ``stiffness_input``
    the signal k multiplies (default the angle: where a fit has no band, the
    samples with ``|stiffness_input| < min_abs_theta`` are not identifiable),
    ``extras`` the paradigm's own columns. ``k_lo``, ``k_hi`` are NaN where
    the fit computes no band.
    """
    nan = np.full(trial.n, np.nan)
    k_lo = nan if result.k_lo is None else result.k_lo
    k_hi = nan if result.k_hi is None else result.k_hi
    data = trial.theta if data is None else data
    x = trial.theta if stiffness_input is None else stiffness_input
    frame = {"t": trial.t, "k": result.k, "B": result.B_steps, f"{signal}_model": result.model,
             f"{signal}_data": np.asarray(data, dtype=float), "k_lo": k_lo, "k_hi": k_hi}
    frame.update(extras or {})
    frame["identifiable"] = identifiable(result.k, result.k_lo, result.k_hi, x, min_abs_theta)
    return pd.DataFrame(frame)


def recovery(profile: pd.DataFrame, meta: dict, truth: pd.DataFrame, min_abs_theta: float = 0.0,
             skip_s: float = 1.0, column: str = "theta_data") -> dict:
    """Optimized vs hidden true k(t) where ``|profile[column]| >= min_abs_theta`` and t >= ``skip_s`` [s].

    ``profile`` and ``meta`` are a profile table and its metadata, ``truth`` the
    synthetic trial's ground truth on the analysis grid (``k``); ``column`` the
    profile column whose size says where k matters (the NMM's angle; with
    ``min_abs_theta`` 0, every sample after ``skip_s``). Returns
    :data:`RECOVERY_COLUMNS`: the number and share of samples compared, Pearson
    correlation, RMS error [N m/rad], RMS error relative to the true k's
    standard deviation there (``rmse_rel``), the mean error (bias); the band's
    coverage of the true k there (``coverage``) and on every sample after
    ``skip_s`` (``coverage_all``), its median half-width; and the correlation
    and relative RMS error on the samples the profile marks identifiable after
    ``skip_s`` instead.
    """
    n = min(len(profile), len(truth))
    k = profile.k.to_numpy()[:n]
    k_true = truth.k.to_numpy()[:n]
    t = profile.t.to_numpy()[:n]
    late = t >= skip_s - 1e-9
    seen = np.abs(profile[column].to_numpy()[:n]) >= min_abs_theta if min_abs_theta > 0 else np.ones(n, dtype=bool)
    mask = seen & late
    out = {"subject": meta.get("subject"), "trial": meta.get("trial"), "method": meta.get("method"),
           "status": meta.get("status"), "n_identifiable": int(mask.sum()), "fraction_identifiable": float(mask.mean())}
    ident = profile["identifiable"].to_numpy(dtype=bool)[:n] & late if "identifiable" in profile else mask
    out["fraction_band_identifiable"] = float(ident.mean())
    nan = {c: np.nan for c in RECOVERY_SCORES}
    if mask.sum() < 3 or meta.get("status") != st.OK:
        return {**out, **nan}

    def corr(a, b):  # NaN, without numpy's warning, where either side has no spread
        return float(np.corrcoef(a, b)[0, 1]) if np.std(a) > 0 and np.std(b) > 0 else np.nan

    err = k[mask] - k_true[mask]
    out.update({"corr": corr(k[mask], k_true[mask]), "rmse": float(np.sqrt(np.mean(err**2))),
                "rmse_rel": float(np.sqrt(np.mean(err**2)) / max(np.std(k_true[mask]), 1e-12)),
                "bias": float(err.mean())})
    lo = profile.k_lo.to_numpy()[:n] if "k_lo" in profile else np.full(n, np.nan)
    hi = profile.k_hi.to_numpy()[:n] if "k_hi" in profile else np.full(n, np.nan)
    if np.all(np.isfinite(lo[late])) and np.all(np.isfinite(hi[late])):
        inside = (k_true >= lo) & (k_true <= hi)
        out.update({"coverage": float(inside[mask].mean()), "coverage_all": float(inside[late].mean()),
                    "band_halfwidth": float(np.median(0.5 * (hi - lo)[mask]))})
    else:
        out.update({"coverage": np.nan, "coverage_all": np.nan, "band_halfwidth": np.nan})
    if ident.sum() >= 3:
        e = k[ident] - k_true[ident]
        out.update({"corr_identifiable": corr(k[ident], k_true[ident]),
                    "rmse_rel_identifiable": float(np.sqrt(np.mean(e**2)) / max(np.std(k_true[ident]), 1e-12))})
    else:
        out.update({"corr_identifiable": np.nan, "rmse_rel_identifiable": np.nan})
    return out
