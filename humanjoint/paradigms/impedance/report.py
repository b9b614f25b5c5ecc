"""What the position trials report beside the shared profile report (:mod:`humanjoint.profiles.report`).

The trial table (``results/tables/position_trials.csv``) puts per trial the
constant fit (K, B, I, T0, torque VAF), the ``full`` profile's median and
spread after the first second and the share of it whose band holds K, its background torque T0(t) (the knot spacing
held-out prediction chose, ``T0_knot_s`` [s], inf for one constant; the
range of T0(t) after the first second, ``T0_full_range`` [N m]; its torque
VAF ``vaf_full`` [%]), an ordinary least-squares K-B-I-T0 fit of the
whole trial beside them, and the same constant fit with the reflex pathway.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ... import status as st

#: Seconds at the start of a trial left out of the profile's median and spread (the filters' edge).
SETTLE_S = 1.0


def spread(k: np.ndarray, t: np.ndarray, settle_s: float = SETTLE_S) -> dict:
    """Median and interquartile range of k after ``settle_s`` [N m/rad], the IQR also in % of the median."""
    k = np.asarray(k, dtype=float)[np.asarray(t) >= settle_s]
    if k.size == 0:
        return {"median": np.nan, "iqr": np.nan, "iqr_pct": np.nan}
    q1, med, q3 = np.percentile(k, [25, 50, 75])
    return {"median": float(med), "iqr": float(q3 - q1), "iqr_pct": float(100 * (q3 - q1) / med) if med else np.nan}


def share_in_band(profile: pd.DataFrame | None, K: float, settle_s: float = SETTLE_S) -> float:
    """Share of a ``full`` profile's samples after ``settle_s`` whose 95 % band (``k_lo``, ``k_hi`` [N m/rad])
    holds the constant ``K`` [N m/rad]: how far a k(t) that varies is flat within its own uncertainty (near the
    band's level on a trial whose stiffness does not change, low where k(t) moves by more than its band).
    NaN without a profile, a band or a finite K."""
    if profile is None or not {"k_lo", "k_hi"} <= set(profile.columns) or not np.isfinite(K):
        return float("nan")
    late = profile.t.to_numpy() >= settle_s
    lo, hi = profile.k_lo.to_numpy(dtype=float)[late], profile.k_hi.to_numpy(dtype=float)[late]
    if lo.size == 0:
        return float("nan")
    return float(np.mean((lo <= K) & (K <= hi)))


#: Columns of ``results/tables/position_trials.csv``.
TRIAL_TABLE_COLUMNS = ("subject", "synthetic", "joint", "trial", "K", "K_stderr", "B", "I", "I_full", "T0", "vaf",
                       "k_full_median", "k_full_iqr", "k_full_iqr_pct", "K_in_band", "T0_knot_s", "T0_full_range",
                       "vaf_full", "K_ols", "K_vs_ols_pct",
                       "k_median_vs_ols_pct", "vaf_ols", "K_reflex", "vaf_reflex", "vaf_added_by_reflex",
                       "K_change_with_reflex_pct", "reflex_delay_s", "reflex_wn_hz", "reflex_zeta",
                       "reflex_gain_pos", "reflex_gain_neg", "reflex_at_bound", "status")


def trial_table_rows(subject: str, synthetic: bool, joint: str, trials, constants: pd.DataFrame,
                     profiles: dict, reflex_fit, plain_fit=None) -> list[dict]:
    """The trial table's rows for one subject.

    ``constants``: its rows of ``constant/{subject}.csv`` (task position);
    ``profiles``: trial number -> its ``full`` profile table; ``reflex_fit``:
    the subject's constant fit with the reflex pathway on every trial and
    ``plain_fit`` the one without it on any
    (:func:`humanjoint.paradigms.impedance.constants.fit_constants`), so that
    what the pathway adds is read the same way whichever the build holds
    (without ``plain_fit``, the build's own fit stands in for it).
    """
    from .constants import ols_fit

    rows = []
    for j, trial in enumerate(trials):
        row = constants[(constants.task == "position") & (constants.trial == trial.number)].iloc[0]
        ols = ols_fit(trial)
        prof = profiles.get(trial.number)
        sp = spread(prof.k.to_numpy(), prof.t.to_numpy()) if prof is not None else spread([], [])
        bg = background_summary(prof)
        ok = reflex_fit.status == st.OK
        rv = reflex_fit.values[j] if ok else {"K": np.nan}
        rp = reflex_fit.reflex[j] if ok and reflex_fit.reflex[j] else {}
        rvaf = reflex_fit.vaf[j] if ok else np.nan
        K = float(row.K)
        plain_ok = plain_fit is not None and plain_fit.status == st.OK
        K_plain = plain_fit.values[j]["K"] if plain_ok else K
        vaf_plain = plain_fit.vaf[j] if plain_ok else float(row.vaf)
        rows.append({"subject": subject, "synthetic": bool(synthetic), "joint": joint, "trial": trial.number, "K": K,
                     "K_stderr": float(row.K_stderr), "B": float(row.B), "I": float(row.I),
                     "I_full": float(prof.attrs.get("I_full", np.nan)) if prof is not None else np.nan,
                     "T0": float(row.T0),
                     "vaf": float(row.vaf), "k_full_median": sp["median"], "k_full_iqr": sp["iqr"],
                     "k_full_iqr_pct": sp["iqr_pct"], "K_in_band": share_in_band(prof, K), **bg, "K_ols": ols["K"], "K_vs_ols_pct": 100 * (K / ols["K"] - 1),
                     "k_median_vs_ols_pct": 100 * (sp["median"] / ols["K"] - 1), "vaf_ols": ols["vaf"],
                     "K_reflex": rv["K"], "vaf_reflex": rvaf, "vaf_added_by_reflex": rvaf - vaf_plain,
                     "K_change_with_reflex_pct": 100 * (rv["K"] / K_plain - 1), "reflex_delay_s": rp.get("delay_s", np.nan),
                     "reflex_wn_hz": rp.get("wn_hz", np.nan),
                     "reflex_zeta": rp.get("zeta", np.nan), "reflex_gain_pos": rp.get("gain_pos", np.nan),
                     "reflex_gain_neg": rp.get("gain_neg", np.nan),
                     "reflex_at_bound": " ".join([*rp.get("at_bound", ()),
                                                  *([] if rp.get("converged", True) else ["not_converged"])]),
                     "status": str(row.status)})
    return rows


def background_summary(profile: pd.DataFrame | None, settle_s: float = SETTLE_S) -> dict:
    """``T0_knot_s`` [s] (the table's ``attrs``, from its metadata), ``T0_full_range`` [N m] after ``settle_s`` and
    ``vaf_full`` [%] of a ``full`` profile table (NaN where there is none or it lacks the columns)."""
    from .constants import vaf

    nan = float("nan")
    if profile is None:
        return {"T0_knot_s": nan, "T0_full_range": nan, "vaf_full": nan}
    late = profile.t.to_numpy() >= settle_s
    t0 = profile["T0"].to_numpy(dtype=float)[late] if "T0" in profile else np.array([])
    fit = (vaf(profile.torque_data.to_numpy(), profile.torque_model.to_numpy())
           if {"torque_data", "torque_model"} <= set(profile.columns) else nan)
    return {"T0_knot_s": float(profile.attrs.get("T0_knot_s", nan)),
            "T0_full_range": float(np.ptp(t0)) if t0.size and np.all(np.isfinite(t0)) else nan, "vaf_full": fit}


#: Scales of the estimated noise variance the noise-scaling table tries (1: the discrepancy principle itself).
NOISE_SCALES = (0.8, 0.9, 0.95, 1.0)


def noise_scaling(subject: str, synthetic: bool, trial, constants: dict, constraints=None, reflex=None,
                  scales=NOISE_SCALES, noise: str | None = None) -> list[dict]:
    """The ``full`` profile's median and spread with the discrepancy principle's noise estimate scaled.

    How much the flatness of k(t) rests on the noise estimate (``noise``, the
    profiles' source of σ²: :data:`.noise.NOISE_SOURCES`, None the default):
    rows ``subject synthetic trial noise_scale k_median k_iqr_pct lambda``.
    """
    from ...profiles.methods import make_method
    from ...profiles.regularization import Discrepancy
    from .problem import PositionProblem

    problem = PositionProblem.from_trial(trial, constants, reflex, constraints)
    full = make_method("full")
    rows = []
    for scale in scales:
        lam = Discrepancy(noise_scale=scale, noise=noise).choose(problem, full).weight
        profile = problem.run(full, lam)
        sp = spread(profile["k"], trial.t)
        rows.append({"subject": subject, "synthetic": bool(synthetic), "trial": trial.number, "noise_scale": scale,
                     "k_median": sp["median"], "k_iqr_pct": sp["iqr_pct"], "lambda": lam})
    return rows


def background_relation(table: pd.DataFrame) -> pd.DataFrame:
    """Per subject: does K follow the background torque across its trials? Pearson r of K with |T0|, the slope."""
    out = []
    for subject, group in table.groupby("subject", sort=False):
        x, y = np.abs(group.T0.to_numpy(dtype=float)), group.K.to_numpy(dtype=float)
        n = len(group)
        if n >= 3 and np.std(x) > 0 and np.std(y) > 0:
            r = float(np.corrcoef(x, y)[0, 1])
            slope = float(np.polyfit(x, y, 1)[0])
        else:
            r = slope = np.nan
        out.append({"subject": subject, "synthetic": bool(group.synthetic.iloc[0]), "trials": n, "r_K_absT0": r,
                    "slope_K_per_Nm": slope, "T0_min": float(x.min()), "T0_max": float(x.max()),
                    "K_min": float(y.min()), "K_max": float(y.max())})
    return pd.DataFrame(out)
