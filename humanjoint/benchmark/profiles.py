"""The Chapter 4 profile methods timed on built trials, beside the SLSQP baseline (``humanjoint benchmark profiles``)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd


def workflow_solver(configfile) -> dict:
    """``profiles.solver`` of a workflow config, schema defaults filled in: the settings the build uses."""
    import yaml

    from ..workflow.config import validate_schema

    with open(configfile) as fh:
        config = yaml.safe_load(fh) or {}
    # as the workflow loads it (common.smk): checked, defaults filled
    validate_schema(config, Path(__file__).resolve().parents[2] / "workflow" / "schemas" / "config.schema.yaml")
    return config["profiles"]["solver"]


def bench_profiles(trial_paths, methods=("interval", "full"), baseline_trial=None, solver=None,
                   log=print) -> tuple[pd.DataFrame, dict]:
    """Time the profile methods on built trials, and the SLSQP baseline on one (thesis Ch. 4).

    Each trial's subject constants and constant-stiffness start come from the
    workflow's ``results/constant/`` files next to ``results/trials/``.
    Returns the per-run table and a summary (medians, baseline ratios).
    """
    from ..fit.profiles import ProfileConstraints
    from ..workflow.stages.profiles import fit_trial_profile

    constraints = ProfileConstraints()
    rows = []

    def run(path, method):
        path = Path(path)
        results = path.parents[3]
        subject = path.parents[1].name
        result, row, _ = fit_trial_profile(path, results / "constant" / f"{subject}_nmm.json",
                                           results / "constant" / f"{subject}.csv", method, constraints, solver)
        log(f"{subject} trial {row['trial']:02d} {method:15s} {row['status']:13s} {result.seconds:8.3f} s "
            f"ratio {row['ratio']:.2e}")
        rows.append({**row, "sse": result.sse})

    # warm up the compiled kernels so that no solve pays for compilation
    run(trial_paths[0], methods[0])
    rows.clear()
    for path in trial_paths:
        for method in methods:
            run(path, method)
    if baseline_trial is not None:
        run(baseline_trial, "interval_slsqp")
    table = pd.DataFrame(rows)
    summary = {f"median_seconds_{m}": float(table[table.method == m].seconds.median()) for m in methods}
    if baseline_trial is not None:
        base = table[table.method == "interval_slsqp"].iloc[-1]
        same = table[(table.subject == base.subject) & (table.trial == base.trial)]
        for m in methods:
            mine = same[same.method == m]
            if len(mine):
                summary[f"baseline_over_{m}"] = float(base.seconds / mine.seconds.iloc[0])
        summary["baseline_status"] = base.status
        summary["baseline_ratio"] = float(base.ratio)
    both = table.pivot_table(index=["subject", "trial"], columns="method", values="sse", aggfunc="first")
    if {"full", "interval"} <= set(both.columns):
        summary["full_no_worse_than_interval"] = f"{int((both.full <= both.interval).sum())}/{len(both)}"
    return table, summary
