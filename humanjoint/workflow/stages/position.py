"""The stages of imposed-position trials: profiles, their recovery, the trial table (docs/methods/position.md).

Each function reads its inputs, calls the science (:mod:`humanjoint.paradigms.impedance`)
and writes its results; the rules of the chapter files call them through their
scripts, beside the disturbance task's stages. A position model's law, its
performance, recovery and validation are stages of their own stage, beside the
disturbance models' (:mod:`.laws`, :mod:`.validation`).
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from ... import status as st
from ...io.trial import Trial
from ...io.trials import read_table
from ...laws.tables import markdown
from ...paradigms.base import paradigm_for
from ...paradigms.impedance.report import (
    TRIAL_TABLE_COLUMNS,
    background_relation,
    noise_scaling,
    spread,
    trial_table_rows,
)
from ...profiles.constraints import Constraints
from ...profiles.report import recovery, summary_row
from ..atomic import write_csv, write_json, write_table, write_text
from ..truth import truth_trial


def constants_of(constant_csv, trial_number: int) -> tuple[dict | None, dict | None, float, str]:
    """A position trial's constant fit in ``{subject}.csv``: (``K B I T0`` or None, reflex pathway or None, SSE, status)."""
    table = pd.read_csv(constant_csv)
    row = table[(table.task == "position") & (table.trial == trial_number)]
    if row.empty:
        return None, None, float("nan"), st.FAILED
    row = row.iloc[0]
    if row.status != st.OK:
        return None, None, float("nan"), str(row.status)
    values = {name: float(row[name]) for name in ("K", "B", "I", "T0")}
    reflex = None
    if bool(row.get("reflex", False)) and np.isfinite(row.get("reflex_delay_s", np.nan)):
        reflex = {"delay_s": float(row.reflex_delay_s), "wn_hz": float(row.reflex_wn_hz),
                  "zeta": float(row.reflex_zeta), "gain_pos": float(row.reflex_gain_pos),
                  "gain_neg": float(row.reflex_gain_neg)}
    return values, reflex, float(row.sse), st.OK


def run_position_profile(trial_path, constant_csv, method: str, constraints: Mapping, out_parquet, out_row, *,
                         regularization: str | None = None, settings: Mapping | None = None,
                         log: logging.Logger | None = None) -> dict:
    """One position trial and method of rule ``profiles_<subject>``: ``profiles/{subject}/position/trial{NN}.{method}.parquet`` and its summary row.

    The trial is analysed whole. A trial whose constant fit failed gets no
    profile: the rule stops with the constant fit's status.
    """
    log = log or logging.getLogger(__name__)
    trial = Trial.load(trial_path)
    values, reflex, sse_const, status = constants_of(constant_csv, trial.number)
    if values is None:
        raise RuntimeError(f"{trial_path}: the trial's constant fit is '{status}'; no profile without it")
    paradigm = paradigm_for(trial.task)
    regularization = regularization or paradigm.regularization  # named in the row and the table's metadata
    result = paradigm.fit_profile(values, trial, method, Constraints(**constraints), regularization=regularization,
                                  regularization_settings=settings, reflex=reflex)
    row = summary_row(trial, method, result, sse_const, values["K"], status, regularization)
    sp = spread(result.k, trial.t)
    log.info("%s position trial %02d %s: %s, torque SSE %.4g (constant %.4g, ratio %.3g), k median %.4g IQR %.3g %% "
             "after 1 s, %d solves in %.3f s, the whole trial (%.6g s at %.0f Hz) analysed; %s", trial.subject,
             trial.number, method, result.status, result.sse, sse_const, row["ratio"], sp["median"], sp["iqr_pct"],
             result.iterations, result.seconds, trial.n * trial.dt, 1 / trial.dt, result.message)
    meta = {"subject": trial.subject, "task": "position", "trial": trial.number, "method": method,
            "synthetic": trial.synthetic, "status": result.status, "sse": result.sse, "B_intervals": result.B.tolist(),
            "lambda": result.lam, "noise_var": result.noise_var, "constraints": dict(constraints),
            "regularization": regularization, "reflex": reflex,
            "T0_knot_s": result.extras.get("T0_knot_s", float("nan")),
            "band_factor": float(result.noise.get("band_factor", 1.0)),  # the band's long-run variance factor
            "held_refit": dict(result.extras.get("held") or {})}  # I as the full window refits it
    write_table(paradigm.profile_frame(result, trial), out_parquet, meta, required=paradigm.profile_columns())
    write_json(row, out_row)
    return row


def position_recovery(profile: pd.DataFrame, meta: Mapping, truth: pd.DataFrame) -> dict:
    """A position profile against its hidden k(θ_op) on every sample after the first second
    (:func:`humanjoint.profiles.report.recovery`, the one definition of each metric)."""
    return recovery(profile, dict(meta), truth, 0.0, column="torque_data")


def with_reflex(trials: Sequence[Trial], constraints: Mapping, inertia: str = "subject") -> list:
    """The subject's trials refitted with the reflex pathway on: (trial, constants, pathway, full profile) each."""
    from ...paradigms.impedance.constants import fit_constants
    from ...paradigms.impedance.reflex import ReflexSpec

    fit = fit_constants(trials, inertia=inertia, reflex=ReflexSpec())
    out = []
    for trial, values, pathway in zip(trials, fit.values, fit.reflex):
        profile = paradigm_for("position").fit_profile(values, trial, "full", Constraints(**constraints),
                                                       reflex=pathway)
        out.append((trial, values, pathway, profile))
    return out


def write_position_recovery(profile_files: Sequence, truth_dirs: Mapping, out_csv, *, trial_paths: Sequence = (),
                            reflex: bool | str = False, constraints: Mapping | None = None,
                            inertia: str = "subject") -> pd.DataFrame:
    """Rule ``position_recovery``: each synthetic position profile against its hidden k(θ_op).

    Column ``reflex`` says whether the model held the reflex pathway. When the
    build does not (the default), the ``full`` profiles are also recomputed
    with it (from ``trial_paths``), so the recovery is read both ways.
    """
    rows, held = [], set()
    for path in profile_files:
        profile, meta = read_table(path)
        truth = truth_trial(truth_dirs[meta["subject"]], "position", meta["trial"])
        # with reflex: auto the constant fit of each subject decided; its profiles say what they held
        on = bool(meta.get("reflex")) if reflex == "auto" else bool(reflex)
        if on:
            held.add(meta["subject"])
        rows.append({**position_recovery(profile, meta, truth), "reflex": on})
    if reflex is not True and trial_paths:
        trials = [Trial.load(p) for p in trial_paths]
        for subject in (s for s in truth_dirs if s not in held):
            mine = sorted((t for t in trials if t.subject == subject), key=lambda t: t.number)
            for trial, _, _, profile in with_reflex(mine, constraints or {}, inertia) if mine else []:
                meta = {"subject": subject, "trial": trial.number, "method": "full", "status": profile.status}
                rows.append({**position_recovery(paradigm_for("position").profile_frame(profile, trial), meta,
                                                 truth_trial(truth_dirs[subject], "position", trial.number)),
                             "reflex": True})
    table = pd.DataFrame(rows).sort_values(["reflex", "subject", "trial", "method"])
    write_csv(table, out_csv)
    return table


# ---- the trial table ------------------------------------------------------------------

#: the constant table's columns of the reflex verdict (:mod:`humanjoint.paradigms.impedance.reflex_decision`)
REFLEX_VERDICT = ("reflex_decided", "reflex_vaf_gain", "reflex_vaf_gain_se", "reflex_at_edge", "reflex_rule")


def _with_reflex_verdict(table: pd.DataFrame, constant_paths: Sequence) -> pd.DataFrame:
    """The trial table with each subject's reflex verdict from its constant table (NaN where none is written)."""
    parts = []
    for path in constant_paths:
        frame = pd.read_csv(path)
        frame = frame[frame.task == "position"]
        parts.append(frame.reindex(columns=["subject", "trial", *REFLEX_VERDICT]))
    verdicts = pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=["subject", "trial",
                                                                                          *REFLEX_VERDICT])
    verdicts = verdicts.astype({"subject": str, "trial": int})
    return table.merge(verdicts, on=["subject", "trial"], how="left")

def write_position_table(subjects: Sequence[str], synthetic: Sequence[bool], joints: Sequence[str],
                         trial_paths: Sequence, constant_paths: Sequence, profile_paths: Sequence, inertia: str,
                         outputs: Mapping, log: logging.Logger | None = None,
                         constraints: Mapping | None = None, noise: str | None = None) -> pd.DataFrame:
    """Rule ``position_table``: ``tables/position_trials.csv`` and ``.md``, ``tables/position_background.csv``,
    ``tables/position_noise_scaling.csv`` (the full profile with the noise estimate ``noise`` scaled)."""
    from ...paradigms.impedance.constants import fit_constants
    from ...paradigms.impedance.reflex import ReflexSpec

    log = log or logging.getLogger(__name__)
    trials = [Trial.load(p) for p in trial_paths]
    profiles = {}
    for path in profile_paths:
        frame, meta = read_table(path, required=("t", "k"))
        frame.attrs["T0_knot_s"] = meta.get("T0_knot_s", float("nan"))  # the background's chosen flexibility
        frame.attrs["I_full"] = (meta.get("held_refit") or {}).get("I", float("nan"))  # I as the full window refits it
        profiles[(meta["subject"], int(meta["trial"]))] = frame
    rows, scaling = [], []
    for subject, is_synthetic, joint, constant_csv in zip(subjects, synthetic, joints, constant_paths, strict=True):
        mine = sorted((t for t in trials if t.subject == subject), key=lambda t: t.number)
        constants = pd.read_csv(constant_csv)
        reflex_fit = fit_constants(mine, inertia=inertia, reflex=ReflexSpec())
        rows += trial_table_rows(subject, is_synthetic, joint, mine, constants,
                                 {t.number: profiles[(subject, t.number)] for t in mine
                                  if (subject, t.number) in profiles}, reflex_fit,
                                 fit_constants(mine, inertia=inertia))
        for trial in mine:
            values, reflex, _, _ = constants_of(constant_csv, trial.number)
            if values is not None:
                scaling += noise_scaling(subject, is_synthetic, trial, values,
                                         Constraints(**(constraints or {})), reflex, noise=noise)
    table = _with_reflex_verdict(pd.DataFrame(rows, columns=list(TRIAL_TABLE_COLUMNS)), constant_paths)
    relation = background_relation(table)
    write_csv(table, outputs["csv"])
    write_csv(relation, outputs["background"])
    write_csv(pd.DataFrame(scaling), outputs["noise_scaling"])
    shown = table[["subject", "synthetic", "trial", "K", "B", "I", "I_full", "T0", "vaf", "k_full_median", "k_full_iqr_pct",
                   "K_in_band",
                   "T0_knot_s", "T0_full_range", "K_ols", "K_vs_ols_pct", "k_median_vs_ols_pct", "vaf_reflex", "K_reflex",
                   "reflex_decided", "reflex_vaf_gain"]]
    text = markdown(shown, "Imposed-position trials: constant fits, the full k(t), least squares, the reflex pathway",
                    ["K, B, I, T0: the constant fit [N m/rad, N m s/rad, kg m^2, N m]; vaf: its torque VAF [%].",
                     "I_full: the inertia as the full profile refits it with k(t) [kg m^2].",
                     "k_full_median, k_full_iqr_pct: the full profile's median and interquartile range (% of the "
                     "median) after the first second.",
                     "K_in_band: the share of those samples whose 95 % band holds K (a k(t) flat within its own "
                     "uncertainty is near 0.95).",
                     "T0_knot_s, T0_full_range: the full profile's background spline, its knot spacing chosen by "
                     "held-out prediction [s] (inf: one constant), and the range of T0(t) after the first second "
                     "[N m].",
                     "K_ols: ordinary least squares of torque = K p + B omega + I alpha + T0 on the whole trial; "
                     "*_vs_ols_pct: differences from it [%].",
                     "vaf_reflex, K_reflex: the constant fit with the reflex pathway (docs/methods/position.md).",
                     "reflex_decided, reflex_vaf_gain: whether the trial's fit holds the pathway (on, off, edge; "
                     "decided by its held-out torque VAF gain [% points], or stated) and that gain.",
                     "synthetic = True: generated from a written ground truth; False: measured in a person."])
    write_text(text, outputs["md"])
    for row in relation.itertuples():
        log.info("%s (%s): K against |T0| over %d trials: r = %.3f, slope %.3g N m/rad per N m", row.subject,
                 "synthetic" if row.synthetic else "measured", row.trials, row.r_K_absT0, row.slope_K_per_Nm)
    return table
