"""Stage ``summary``: ``results/summary.md``, the build's measured numbers in one page (a report item).

Every number here is read from a result table of the same build; the docs
explain them and quote none. Results on synthetic subjects (what the method
recovers of a written ground truth) and on measured ones (what it finds in
people) are reported in separate sections and never pooled.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from ...laws.tables import markdown
from ..atomic import write_text


def _section(title: str, body: list[str]) -> list[str]:
    return [f"## {title}", "", *body, ""] if body else []


def _table(frame: pd.DataFrame, title: str, notes: Sequence[str] = ()) -> list[str]:
    return [markdown(frame.reset_index(drop=True), title, notes)]


def profile_part(summary_csv, recovery_csv=None, synthetic: Sequence[str] = ()) -> list[str]:
    """Chapter 4: solve status and fit per method; recovery of the hidden k(t) (synthetic subjects)."""
    table = pd.read_csv(summary_csv)
    if "task" in table:  # the position trials' profiles have their own section (position_part)
        table = table[table.task == "disturbance"]
    if table.empty:
        return []
    aggs = {"trials": ("trial", "size"), "ok": ("status", lambda s: int((s == "ok").sum())),
            "median_ratio": ("ratio", "median")}
    notes = ["`median_ratio`: profile SSE / constant-stiffness SSE, medians over trials (results/profiles/"
             "summary.csv)."]
    if {"sse_noise", "sse_sensor", "sse_fit"} <= set(table.columns):
        table = table.assign(profile_over_noise=table.sse_profile / table.sse_noise,
                             fit_over_sensor=table.sse_fit / table.sse_sensor)
        aggs.update(median_profile_over_noise=("profile_over_noise", "median"),
                    median_fit_over_sensor=("fit_over_sensor", "median"))
        notes.append("`median_profile_over_noise`: the profile's SSE over the SSE its noise model expects (sensor "
                     "noise and the unknown torque's response); `median_fit_over_sensor`: the SSE of the fit with "
                     "its fitted torque over the sensor noise's expected SSE (regularized fits only).")
    per_method = table.groupby("method").agg(**aggs)
    lines = _table(per_method.reset_index(), "Profiles: per method", tuple(notes))
    if recovery_csv is not None:
        rec = pd.read_csv(recovery_csv)
        rec = rec[rec.subject.isin(synthetic)]
        cols = [c for c in ("corr", "rmse", "rmse_rel", "coverage", "coverage_all") if c in rec]
        med = rec.groupby("method")[cols].median().reset_index()
        lines += _table(med, "Profiles: recovery of the hidden k(t), synthetic subjects (medians)",
                        ("Where |theta| >= the recovery threshold after the first second (results/profiles/"
                         "recovery.csv); `coverage`: share of those samples whose true k lies in the profile's "
                         "band, `coverage_all`: of every sample after the first second (NaN: no band).",))
    return lines


def targets_part(targets_csv) -> list[str]:
    """The recovery targets (tables/recovery_targets.csv): per paradigm, how many synthetic trials meet each."""
    from ...profiles.targets import target_counts

    table = pd.read_csv(targets_csv)
    if table.empty:
        return []
    medians = table.groupby("paradigm")[["corr", "rms_over_sd", "coverage"]].median().add_prefix("median_")
    counts = target_counts(table).merge(medians.reset_index(), on="paradigm")
    return _table(counts, "Recovery targets: synthetic trials of both paradigms (the full k(t), one definition)",
                  (f"Every sample after the first second, from {targets_csv} (its .md beside it names the targets "
                   "and gives every trial); `*_met`: trials meeting that target, `all_met`: all three.",))


def law_part(performance: Mapping[str, str], recovery: Mapping[str, str], fits: Mapping[str, str],
             synthetic: Sequence[str]) -> tuple[list[str], list[str]]:
    """Chapter 5: per model its terms and median improvements, split by synthetic / measured subjects."""
    parts = {True: [], False: []}
    for model, path in performance.items():
        table = pd.read_csv(path)
        fit = json.loads(Path(fits[model]).read_text())
        for is_synthetic in (True, False):
            mine = table[table.subject.isin(synthetic) == is_synthetic]
            if mine.empty:
                continue
            rows = mine.groupby(["subject", "train"]).improvement.agg(["median", "min", "max", "size"]).reset_index()
            notes = [f"Terms: {', '.join(fit['terms'])} (status {fit['status']}); from {path}."]
            if is_synthetic and model in recovery:
                rec = pd.read_csv(recovery[model])
                for subject, group in rec.groupby("subject"):
                    roles = group.groupby("role").term.apply(list).to_dict()
                    notes.append(f"Against {subject}'s hidden law: found {roles.get('found', [])}, missed "
                                 f"{roles.get('missed', [])}, extra {roles.get('extra', [])}; the hidden law itself "
                                 f"improves the other trials by {group.hidden_improvement_other.iloc[0]:.3f}.")
                    found = group[group.role == "found"]
                    if len(found):
                        in_se = found.error_over_se if "error_over_se" in found else [np.nan] * len(found)
                        notes.append("Relative coefficient errors of the terms found (in standard errors): " + ", ".join(
                            f"{t} {e:+.3f}" + (f" ({z:+.1f} SE)" if np.isfinite(z) else "")
                            for t, e, z in zip(found.term, found.relative_error, in_se)) + ".")
            controller = fit.get("controller") or {}
            if controller.get("status"):
                freed = ", ".join(f"{k} {v['value']:.4g} ± {v['stderr']:.2g}" for k, v in controller["free"].items())
                notes.append(f"Refitted with the controller ({controller['status']}): {freed or 'none freed'}"
                             f" (results/models/{model}/controller.csv).")
            notes += decision_notes(Path(fits[model]).with_name("decisions.csv"))
            parts[is_synthetic] += _table(rows, f"Model `{model}`: improvement 1 - SSE_law/SSE_const", notes)
    return parts[True], parts[False]


def decision_notes(path: Path) -> list[str]:
    """One line per choice of a model's decisions.csv (written beside its fit.json): what was taken, on what
    held-out score, against which alternatives (humanjoint/laws/decisions.py)."""
    if not path.exists():
        return []
    table = pd.read_csv(path)
    out = []
    for choice, group in table.groupby("choice", sort=False):
        taken = group[group.chosen.astype(bool)]
        if taken.empty:
            continue
        row = taken.iloc[0]
        score = f" (held-out score {row.score:.4g} ± {row.score_se:.2g})" if np.isfinite(row.score) else ""
        others = group[~group.chosen.astype(bool)]
        against = "; against " + ", ".join(
            f"{a} {v:.4g}" for a, v in zip(others.alternative, others.score)) if choice != "screen.size" and len(
            others) else (f"; {len(others)} other sizes weighed" if len(others) else "")
        out.append(f"Decision `{choice}`: {row.alternative}{score}{against} -- {row.rule} ({path}).")
    return out


def validation_part(cross_csv, mixed_csv=None, synthetic: Sequence[str] = (), *,
                    margins_csv=None) -> tuple[list[str], list[str]]:
    """Sections 5.4, 7.1, 7.3: median improvement per model, subject and strategy; the mixed model's verdicts
    and, from ``margins_csv``, how many agree with the truth at each relevance margin."""
    table = pd.read_csv(cross_csv)
    parts = {True: [], False: []}
    for is_synthetic in (True, False):
        mine = table[table.subject.isin(synthetic) == is_synthetic]
        if len(mine):
            med = mine.pivot_table(index=["model", "subject"], columns="strategy", values="improvement",
                                   aggfunc="median").reset_index()
            parts[is_synthetic] += _table(med, "Validation: median improvement on unseen trials",
                                          (f"Per strategy (docs/methods/validation.md), from {cross_csv}.",))
    if mixed_csv is not None:
        mixed = pd.read_csv(mixed_csv)
        columns = [c for c in ("term", "subject", "coefficient", "verdict", "true_verdict", "agrees") if c in mixed]
        is_synthetic = bool(mixed.subject.isin(synthetic).all())
        notes = [f"From {mixed_csv}."]
        if margins_csv is not None:
            margins = pd.read_csv(margins_csv)
            if "agrees" in margins and len(margins):
                counts = margins.groupby("margin").agg(agree=("agrees", "sum"), terms=("term", "size"))
                notes.append("Verdicts agreeing with the truth at each relevance margin (the truth judged at the "
                             "same margin): " + ", ".join(f"{m:g}: {int(r.agree)} of {int(r.terms)}"
                                                         for m, r in counts.iterrows()) + f" ({margins_csv}).")
        parts[is_synthetic] += _table(mixed[columns], "Mixed model: general or subject-specific terms", tuple(notes))
    return parts[True], parts[False]


def position_part(position: Mapping) -> tuple[list[str], list[str]]:
    """Imposed-position trials: the trial table, K against T0, profile recovery, laws, validation; synthetic / measured apart."""
    table = pd.read_csv(position["table"])
    relation = pd.read_csv(position["background"])
    parts = {True: [], False: []}
    for is_synthetic in (True, False):
        mine = table[table.synthetic == is_synthetic]
        if mine.empty:
            continue
        cols = ["subject", "trial", "K", "B", "I", "I_full", "T0", "vaf", "k_full_median", "k_full_iqr_pct",
                "K_in_band", "K_ols",
                "K_vs_ols_pct", "k_median_vs_ols_pct", "vaf_reflex", "vaf_added_by_reflex", "K_change_with_reflex_pct"]
        parts[is_synthetic] += _table(mine[cols], "Position trials: constant fit, full k(t), least squares, reflex",
                                      (f"From {position['table']}; k(t) spread after the first second, IQR in % of "
                                       "the median; K_in_band: the share of those samples whose 95 % band holds K; "
                                       "I_full: I as the full k(t) refits it; *_pct columns: differences in %.",))
        if position.get("noise_scaling"):
            sens = pd.read_csv(position["noise_scaling"])
            sens = sens[sens.synthetic == is_synthetic]
            if len(sens):
                wide = sens.pivot_table(index=["subject", "trial"], columns="noise_scale", values="k_iqr_pct")
                wide.columns = [f"iqr_pct_at_{c:g}" for c in wide.columns]
                parts[is_synthetic] += _table(wide.reset_index(), "Position trials: how flatness rests on the noise "
                                              "estimate", (f"The full k(t)'s IQR (% of its median, after 1 s) with "
                                                           f"the discrepancy principle's noise variance scaled; "
                                                           f"from {position['noise_scaling']}.",))
        rel = relation[relation.synthetic == is_synthetic]
        if len(rel):
            parts[is_synthetic] += _table(rel.drop(columns=["synthetic"]), "Position trials: does K follow |T0|?",
                                          (f"Pearson r of each trial's K with its |T0| (the contraction), from "
                                           f"{position['background']}.",))
    if position.get("recovery"):
        rec = pd.read_csv(position["recovery"])
        keys = [c for c in ("reflex", "method") if c in rec]
        med = rec.groupby(keys)[["corr", "rmse", "rmse_rel", "bias", "coverage"]].median().reset_index()
        parts[True] += _table(med, "Position profiles: recovery of the hidden k(theta_op) (medians)",
                              (f"After the first second, from {position['recovery']}; coverage: share of samples "
                               "whose hidden k lies in the 95 % band; reflex: whether the model held the reflex "
                               "pathway (the synthetic torque has one).",))
    for path in position.get("law_recovery", []):
        rec = pd.read_csv(path)
        curve = rec[rec.kind == "curve"]
        terms = rec[rec.kind == "term"]
        notes = []
        for reflex, group in terms.groupby("reflex") if "reflex" in terms else [(False, terms)]:
            notes.append(f"Terms{' with the reflex pathway' if reflex else ''}: "
                         f"{', '.join(f'{t} ({r})' for t, r in zip(group.term, group.role))}.")
        notes.append(f"From {path}; the law's k at rest over the holds' angles.")
        cols = [c for c in ("model", "subject", "reflex", "rmse", "rmse_rel", "corr", "k_true_min", "k_true_max",
                            "k_law_min", "k_law_max", "B", "B_true", "I", "I_true") if c in curve]
        parts[True] += _table(curve[cols], "Position law: its k(theta_op) against the hidden one", notes)
    for model_path, fit_path in zip(position.get("performance", []), position.get("fits", [])):
        perf = pd.read_csv(model_path)
        fit = json.loads(Path(fit_path).read_text())
        synthetic = set(position.get("synthetic", []))
        for is_synthetic in (True, False):
            mine = perf[perf.subject.isin(synthetic) == is_synthetic]
            if mine.empty:
                continue
            rows = mine.groupby(["subject", "train"]).agg(trials=("trial", "size"), vaf_const=("vaf_const", "median"),
                                                          vaf_law=("vaf_law", "median"),
                                                          improvement=("improvement", "median")).reset_index()
            parts[is_synthetic] += _table(rows, f"Position model `{fit['model']}`: torque VAF of the law",
                                          (f"Terms: {', '.join(fit['terms'])}; B {fit['B']:.4g} N m s/rad, I "
                                           f"{fit['I']:.4g} kg m^2 (status {fit['status']}); medians from {model_path}.",))
    for path in position.get("validation", []):
        val = pd.read_csv(path)
        synthetic = set(position.get("synthetic", []))
        for is_synthetic in (True, False):
            mine = val[val.subject.isin(synthetic) == is_synthetic]
            if mine.empty:
                continue
            rows = mine.groupby(["model", "strategy", "train"]).agg(
                trials=("trial", "size"), vaf_law=("vaf_law", "median"), vaf_const=("vaf_const", "median"),
                improvement=("improvement", "median")).reset_index()
            parts[is_synthetic] += _table(rows, "Position validation: torque VAF on trials", (f"From {path}.",))
            halves = halves_table(mine)
            if len(halves):
                parts[is_synthetic] += _table(halves, "Position validation: a law from the first half of a "
                                              "ramp-and-hold trial against a quadratic k(theta_op)",
                                              (f"From {path}: strategies halves (the whole law method on the first "
                                               "half) and halves_quadratic (least squares of the first half's "
                                               "torque), each scored by 1 - SSE_law/SSE_const on the second "
                                               "half's samples inside the first half's angles; NaN: not ok "
                                               "(status).",))
    return parts[True], parts[False]


def halves_table(validation: pd.DataFrame) -> pd.DataFrame:
    """Per model and trial, the ``halves`` law's and the ``halves_quadratic`` baseline's improvement on the second
    half and whether the law beats it (``law_beats``); empty without both strategies' rows."""
    wanted = validation[validation.strategy.isin(["halves", "halves_quadratic"])]
    if wanted.empty or wanted.strategy.nunique() < 2:
        return pd.DataFrame()
    wide = wanted.pivot_table(index=["model", "subject", "trial"], columns="strategy", values="improvement",
                              aggfunc="first", dropna=False)
    terms = wanted[wanted.strategy == "halves"].set_index(["model", "subject", "trial"]).terms
    out = pd.DataFrame({"law": wide.get("halves"), "quadratic": wide.get("halves_quadratic")})
    out["law_beats"] = (out.law > out.quadratic).map({True: "yes", False: "no"})
    out["law_terms"] = terms.reindex(out.index)
    return out.reset_index()


def bench_part(bench_csv) -> list[str]:
    from .bench import robot_summary

    table = pd.read_csv(bench_csv)
    return _table(table, "Simulated motor bench (Chapter 6)",
                  (f"A simulation of the bench, not a measurement; from {bench_csv}.",)) \
        + robot_summary(Path(bench_csv).parent, markdown)


def write_summary(out_md, *, synthetic: Sequence[str], profiles: Mapping | None = None,
                  laws: Mapping | None = None, validation: Mapping | None = None, bench_csv=None,
                  benchmarks_csv=None, position: Mapping | None = None, targets_csv=None) -> str:
    """Rule ``results_summary``: write ``results/summary.md`` from the build's tables (those that exist)."""
    synthetic = list(synthetic)
    lines = ["# What this build measured", "",
             "Every number below was read from the result tables of this build (the path under each table). "
             "Synthetic subjects (" + (", ".join(synthetic) or "none") + ") come from a written ground truth: "
             "their numbers say what the method recovers, not what people do.", ""]
    synth_laws, real_laws, synth_val, real_val = [], [], [], []
    if laws:
        synth_laws, real_laws = law_part(laws["performance"], laws.get("recovery", {}), laws["fits"], synthetic)
    if validation:
        synth_val, real_val = validation_part(validation["cross"], validation.get("mixed"), synthetic,
                                              margins_csv=validation.get("mixed_margins"))
    body = []
    if profiles:
        body += profile_part(profiles["summary"], profiles.get("recovery"), synthetic)
    if targets_csv is not None:
        body += targets_part(targets_csv)
    lines += _section("Chapter 4: optimized stiffness profiles", body)
    lines += _section("Chapter 5 and validation: synthetic subjects (recovery of a known law)", synth_laws + synth_val)
    lines += _section("Chapter 5 and validation: measured subjects", real_laws + real_val)
    if bench_csv is not None:
        lines += _section("Chapter 6", bench_part(bench_csv))
    if position:
        synth_pos, real_pos = position_part({**position, "synthetic": synthetic})
        lines += _section("Imposed-position trials: synthetic subjects (recovery of a known k(theta_op))", synth_pos)
        lines += _section("Imposed-position trials: measured subjects", real_pos)
    text = "\n".join(lines).rstrip() + "\n"
    write_text(text, out_md)
    return text
