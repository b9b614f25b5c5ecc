"""The workflow's own speed record: every job's Snakemake benchmark TSV -> one table per stage."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

#: Columns of a Snakemake benchmark TSV that the summary reads.
BENCHMARK_COLUMNS = ("s", "max_rss", "cpu_time")


def read_benchmarks(root, skip=("summary",)) -> pd.DataFrame:
    """Every benchmark TSV under ``root`` (``results/benchmarks/<stage>/<job>.tsv``).

    Returns one row per job: ``stage`` (the folder), ``job`` (the file name
    without ``.tsv``), wall time ``s`` [s], peak resident memory ``max_rss``
    [MB] and ``cpu_time`` [s]; a TSV with several rows (``--benchmark-repeats``)
    gives its mean. Folders named in ``skip`` are left out (the summary's own).
    """
    root = Path(root)
    rows = []
    for path in sorted(root.glob("*/**/*.tsv")):
        stage = path.relative_to(root).parts[0]
        if stage in skip:
            continue
        frame = pd.read_csv(path, sep="\t")
        missing = [c for c in BENCHMARK_COLUMNS if c not in frame.columns]
        if missing or frame.empty:
            raise ValueError(f"{path}: not a Snakemake benchmark file (no {', '.join(missing) or 'rows'})")
        values = frame[list(BENCHMARK_COLUMNS)].apply(pd.to_numeric, errors="coerce").mean()
        job = str(path.relative_to(root / stage).with_suffix(""))
        rows.append({"stage": stage, "job": job, **values.to_dict()})
    return pd.DataFrame(rows, columns=["stage", "job", *BENCHMARK_COLUMNS])


def summarize_benchmarks(jobs: pd.DataFrame) -> pd.DataFrame:
    """Per-stage totals of :func:`read_benchmarks`, slowest stage first, and a ``total`` row.

    Columns: ``stage jobs wall_s_total wall_s_mean wall_s_max cpu_s_total
    max_rss_mb slowest_job``. ``wall_s_total`` is the sum over the stage's jobs
    (the time one core would need), not the elapsed time of a parallel run.
    """
    columns = ["stage", "jobs", "wall_s_total", "wall_s_mean", "wall_s_max", "cpu_s_total", "max_rss_mb", "slowest_job"]
    if jobs.empty:
        return pd.DataFrame(columns=columns)
    rows = []
    for stage, group in jobs.groupby("stage", sort=False):
        rows.append({
            "stage": stage,
            "jobs": len(group),
            "wall_s_total": group["s"].sum(),
            "wall_s_mean": group["s"].mean(),
            "wall_s_max": group["s"].max(),
            "cpu_s_total": group["cpu_time"].sum(),
            "max_rss_mb": group["max_rss"].max(),
            "slowest_job": group.loc[group["s"].idxmax(), "job"],
        })
    table = pd.DataFrame(rows, columns=columns).sort_values("wall_s_total", ascending=False)
    total = {
        "stage": "total", "jobs": len(jobs), "wall_s_total": jobs["s"].sum(), "wall_s_mean": jobs["s"].mean(),
        "wall_s_max": jobs["s"].max(), "cpu_s_total": jobs["cpu_time"].sum(), "max_rss_mb": jobs["max_rss"].max(),
        "slowest_job": f"{jobs.loc[jobs['s'].idxmax(), 'stage']}/{jobs.loc[jobs['s'].idxmax(), 'job']}",
    }
    table = pd.concat([table, pd.DataFrame([total])], ignore_index=True)
    for col in ("wall_s_total", "wall_s_mean", "wall_s_max", "cpu_s_total", "max_rss_mb"):
        table[col] = table[col].astype(float).round(3)
    return table
