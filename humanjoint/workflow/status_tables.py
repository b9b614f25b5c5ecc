"""The result tables that carry a ``status`` column, and the check every build's results pass."""

from __future__ import annotations

from ..status import ALL, OK

#: Every result table (a glob under ``results/``) that has a ``status`` column, with
#: its score columns: a row whose status is not :data:`OK` must hold no score there
#: (NaN), so that no failed fit, diverged simulation or pinned law is read as a
#: number. A stage that writes such a table adds it here; :func:`check_results`
#: refuses a table with a ``status`` column that is not listed.
STATUS_TABLES = {
    "constant/*.csv": ("sse", "K_stderr", "B_stderr"),
    "sensitivity/*.csv": ("sse",),
    "profiles/summary.csv": ("sse_profile", "ratio", "sse_fit", "sse_sensor", "sse_noise", "sigma_w"),
    "profiles/recovery.csv": ("corr", "rmse", "rmse_rel", "bias", "coverage", "coverage_all", "band_halfwidth",
                              "corr_identifiable", "rmse_rel_identifiable"),
    "bench/summary.csv": ("final_theta", "max_abs_deviation", "rms_deviation"),
    # a law's status on a trial: pinned and diverged rows keep their diagnostics but no score
    "models/*/performance.csv": ("improvement",),
    "models/*/step.csv": ("ratio", "ratio_nmm"),
    # the model's own status (its fit), shown beside its coefficients; the prune history's
    # status is that of each reduced law weighed (a diverging one costs inf: never dropped)
    "models/*/coefficients.csv": (),
    "models/*/prune.csv": (),
    # the joint refit of a law with its subject's controller: a constant's value only when the fit is ok
    "models/*/controller.csv": ("value", "stderr"),
    # the sensitivity and method-comparison targets (not in the default build)
    "laws/robustness.csv": ("improvement_train", "improvement_other"),
    "laws/comparison.csv": ("improvement_other", "coefficient_error"),
    "tables/table5_1.csv": (),
    "validation/cross_subject.csv": ("improvement",),
    "validation/rows/*.csv": ("improvement",),
    # imposed-position trials: the profiles' recovery of a hidden k(theta_op), the laws on trials, the trial table
    "profiles/position_recovery.csv": ("corr", "rmse", "rmse_rel", "bias", "coverage"),
    "validation/position/*.csv": ("improvement",),
    "tables/position_trials.csv": (),
    # every synthetic trial of both paradigms against its written truth: scores only where the profile is ok
    "tables/recovery_targets.csv": ("corr", "rms_over_sd", "coverage"),
}


def check_table(frame, scores=(), name: str = "table") -> list[str]:
    """Problems of one table: status labels outside :data:`ALL`, scores on rows that are not ok."""
    import pandas as pd

    problems = []
    labels = frame["status"]
    unknown = sorted({str(v) for v in labels[~labels.isin(ALL)]})
    if unknown:
        problems.append(f"{name}: status {', '.join(unknown)} not among {', '.join(ALL)}")
    for column in scores:
        if column in frame.columns:
            scored = (labels != OK) & pd.to_numeric(frame[column], errors="coerce").notna()
            if scored.any():
                problems.append(f"{name}: {int(scored.sum())} row(s) not ok carry a {column}")
    return problems


def check_results(root, tables=None) -> list[str]:
    """Check every CSV and Parquet table under ``root`` (a ``results/`` folder) that has a status column.

    Returns one line per problem (empty when all is well): a table missing from
    ``tables`` (default :data:`STATUS_TABLES`), an unknown status, a score on a
    row that is not ok (:func:`check_table`).
    """
    from fnmatch import fnmatch
    from pathlib import Path

    import pandas as pd
    import pyarrow.parquet as pq

    root = Path(root)
    tables = STATUS_TABLES if tables is None else tables
    problems = []
    for path in sorted([*root.rglob("*.csv"), *root.rglob("*.parquet")]):
        rel = path.relative_to(root).as_posix()
        if rel.startswith(("benchmarks/", "logs/")) or path.name.startswith("."):
            continue
        columns = pq.read_schema(path).names if path.suffix == ".parquet" else pd.read_csv(path, nrows=0).columns
        if "status" not in columns:
            continue
        scores = next((s for pattern, s in tables.items() if fnmatch(rel, pattern)), None)
        if scores is None:
            problems.append(f"{rel}: has a status column but is not in humanjoint.workflow.status_tables.STATUS_TABLES")
            continue
        frame = pd.read_parquet(path) if path.suffix == ".parquet" else pd.read_csv(path)
        problems += check_table(frame, scores, rel)
    return problems
