"""Speed measurements: ``humanjoint benchmark`` and the workflow's benchmark summary."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pandas as pd

from .nmm import NMMParams, StiffnessLaw, simulate


def _multisine(n: int, dt: float, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    freqs = np.linspace(0.1, 2.0, 20)
    D = sum(np.sin(2 * np.pi * f * t + rng.uniform(0, 2 * np.pi)) / np.sqrt(f) for f in freqs)
    D *= 1.2 / np.abs(D).max()
    return t, D


def bench_simulator(repeats: int = 200) -> dict[str, float]:
    """Median wall time of one 20 s trial (1000 analysis steps, 20 000 simulation steps).

    Returns seconds for: constant stiffness, a time-varying k and B profile, and
    the six-term law of the synthetic S2, each after a warm-up call (JIT).
    """
    p = NMMParams()
    t, D = _multisine(1000, 0.02)
    Dd = np.gradient(D, 0.02)
    signals = np.column_stack([D, Dd, np.gradient(Dd, 0.02)])
    law = StiffnessLaw.from_dict({"1": 1.5, "theta": 3.0, "omega": 0.3, "D": 0.8, "D*dD*theta": 1.0, "D*dD*omega": 0.2})
    k = 1.2 + np.sin(t)
    B = np.repeat(np.linspace(0.2, 0.4, 20), 50)
    cases = {
        "constant": lambda: simulate(p, D),
        "profile": lambda: simulate(p, D, stiffness=k, damping=B),
        "law": lambda: simulate(p, D, law=law, law_signals=signals),
    }
    out = {}
    for name, run in cases.items():
        run()
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            run()
            times.append(time.perf_counter() - start)
        out[name] = float(np.median(times))
    return out


# ---- the workflow's benchmark TSVs -> one table ----------------------------------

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


# ---- cost growth: the workflow on 1, 2, 4, 8 ... disturbance subjects ---------------

#: The repository checkout this package was installed from (editable install).
REPO = Path(__file__).resolve().parents[1]


def cohort_config(n_subjects: int, base_config, template: str = "S1") -> dict:
    """A config with ``n_subjects`` copies of the default cohort's disturbance subject.

    The rig (``synthetic``, ``analysis``) is the default config's; the
    subjects are ``template`` itself and ``n_subjects - 1`` clones of it
    (config key ``cohort``), each with its own random streams. One model,
    ``combined``, is trained on the template's trials 1 and 2 (as the thesis's
    Combined model on S2), so that every stage runs: profiles, the law, its
    performance on every subject, cross-subject validation of every subject,
    the mixed model over all of them, the bench, the figures.
    """
    import yaml

    base = yaml.safe_load(Path(base_config).read_text())
    if template not in base.get("subjects", {}):
        raise ValueError(f"{base_config}: no subject {template!r} to copy")
    if n_subjects < 1:
        raise ValueError(f"n_subjects must be at least 1, got {n_subjects}")
    return {
        "analysis": base.get("analysis", {}),
        "synthetic": base.get("synthetic", {}),
        "subjects": {template: base["subjects"][template]},
        "cohort": {"clones": n_subjects - 1, "template": template},
        "models": {"combined": {"train": [{"subject": template, "trial": 1}, {"subject": template, "trial": 2}]}},
    }


def _run_measured(cmd: list[str], cwd: Path, log_path: Path, interval: float = 0.1) -> tuple[float, float]:
    """Run ``cmd``; return (wall time [s], peak resident memory of its whole process tree [MB])."""
    import subprocess

    import psutil

    start = time.perf_counter()
    with open(log_path, "w") as log:
        proc = subprocess.Popen(cmd, cwd=cwd, stdout=log, stderr=subprocess.STDOUT)
        peak = 0
        root = psutil.Process(proc.pid)
        while proc.poll() is None:
            try:
                tree = [root, *root.children(recursive=True)]
                rss = 0
                for p in tree:
                    try:
                        rss += p.memory_info().rss
                    except psutil.Error:
                        pass
                peak = max(peak, rss)
            except psutil.Error:
                pass
            time.sleep(interval)
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd[:4])} ... failed with exit {proc.returncode}; see {log_path}")
    return wall, peak / 2**20


def bench_cohort(sizes=(1, 2, 4, 8), cores: int = 2, workdir=None, snakefile=None,
                 base_config=None, log=print) -> pd.DataFrame:
    """Build the workflow on growing cohorts of disturbance subjects, each in a scratch directory.

    For every size n: a scratch directory with :func:`cohort_config` ``(n)``,
    ``snakemake -n`` (DAG and scheduling plan only), then the full build with
    ``--cores cores``. Returns one row per size: ``subjects trials jobs
    dry_run_s wall_s wall_s_per_trial peak_rss_mb`` (the whole process tree,
    sampled every 0.1 s) ``max_job_rss_mb`` and, per stage from the build's
    ``results/benchmarks/summary.csv``, ``<stage>_cpu_s``.
    """
    import sys
    import tempfile

    import yaml

    snakefile = Path(snakefile or REPO / "Snakefile")
    base_config = Path(base_config or REPO / "config" / "config.yaml")
    root = Path(workdir) if workdir else Path(tempfile.mkdtemp(prefix="hj-cohort-"))
    snakemake = [sys.executable, "-m", "snakemake", "-s", str(snakefile)]
    rows = []
    for n in sizes:
        scratch = root / f"subjects{n:03d}"
        (scratch / "config").mkdir(parents=True, exist_ok=True)
        cfg = cohort_config(n, base_config)
        (scratch / "config" / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
        per_subject = next(iter(cfg["subjects"].values()))["synthetic"]["trials"]
        trials = n * sum(per_subject.values())
        dry_s, _ = _run_measured([*snakemake, "-d", str(scratch), "-n", "--forceall"], scratch, scratch / "dryrun.log")
        log(f"{n} subject(s), {trials} trials: dry run {dry_s:.1f} s; building ...")
        wall, peak = _run_measured([*snakemake, "-d", str(scratch), "--cores", str(cores), "--forceall"],
                                   scratch, scratch / "build.log")
        summary = pd.read_csv(scratch / "results" / "benchmarks" / "summary.csv").set_index("stage")
        row = {
            "subjects": n, "trials": trials, "jobs": int(summary.loc["total", "jobs"]),
            "dry_run_s": round(dry_s, 2), "wall_s": round(wall, 2), "wall_s_per_trial": round(wall / trials, 3),
            "peak_rss_mb": round(peak, 1), "max_job_rss_mb": float(summary.loc["total", "max_rss_mb"]),
        }
        for stage in summary.index.drop("total"):
            row[f"{stage}_cpu_s"] = float(summary.loc[stage, "cpu_s_total"])
        rows.append(row)
        log(f"  wall {wall:.1f} s, peak memory {peak:.0f} MB")
    return pd.DataFrame(rows)


def workflow_solver(configfile) -> dict:
    """``profiles.solver`` of a workflow config, schema defaults filled in: the settings the build uses."""
    import yaml
    from snakemake.utils import validate

    from .config import validate_schema

    with open(configfile) as fh:
        config = yaml.safe_load(fh) or {}
    # the workflow's two passes (common.smk): short messages, then the defaults
    schema = str(Path(__file__).resolve().parent.parent / "workflow" / "schemas" / "config.schema.yaml")
    validate_schema(config, schema)
    validate(config, schema, set_default=True)
    return config["profiles"]["solver"]


def bench_profiles(trial_paths, methods=("interval", "full"), baseline_trial=None, solver=None,
                   log=print) -> tuple[pd.DataFrame, dict]:
    """Time the profile methods on built trials, and the SLSQP baseline on one (thesis Ch. 4).

    Each trial's subject constants and constant-stiffness start come from the
    workflow's ``results/constant/`` files next to ``results/trials/``.
    Returns the per-run table and a summary (medians, baseline ratios).
    """
    from .fit.profiles import ProfileConstraints
    from .fit.profiles.stage import fit_trial_profile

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


# ---- ingest of one long raw trial ----------------------------------------------------

_INGEST_CHILD = """
import json, resource, sys, time

def peak_mb():
    # VmHWM: this process image's peak RSS (ru_maxrss would include the forking parent's on Linux)
    try:
        with open("/proc/self/status") as fh:
            return next(int(line.split()[1]) for line in fh if line.startswith("VmHWM:")) / 1024
    except (OSError, StopIteration):
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024

start = time.perf_counter()
from humanjoint.io import ingest_trial
imported = time.perf_counter()
rss_imported = peak_mb()
frame = ingest_trial(sys.argv[1], sys.argv[2], "disturbance")
done = time.perf_counter()
print(json.dumps({"import_s": imported - start, "ingest_s": done - imported, "rows_50hz": len(frame),
                  "peak_rss_mb": peak_mb(), "rss_after_import_mb": rss_imported}))
"""


def write_long_trial(path, duration_s: float = 600.0, rate_hz: float = 1000.0, seed: int = 0) -> int:
    """A raw disturbance trial of ``duration_s`` at ``rate_hz`` (CONTRACT §2 CSV); returns its sample count.

    A multisine torque and a plausible angle, written as the synthetic
    generator writes (``%.9g``), so that parsing costs what a real file costs.
    """
    n = int(round(duration_s * rate_hz))
    t = np.arange(n) / rate_hz
    rng = np.random.default_rng(seed)
    torque = sum(np.sin(2 * np.pi * f * t + rng.uniform(0, 2 * np.pi)) / np.sqrt(f) for f in np.linspace(0.1, 2, 20))
    torque *= 1.2 / np.abs(torque).max()
    theta = 0.3 * np.sin(2 * np.pi * 0.3 * t) + rng.normal(0, 3e-4, n)
    frame = pd.DataFrame({"time_s": t, "theta_rad": theta, "torque_nm": torque, "target_rad": np.zeros(n)})
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    frame.to_csv(path, index=False, float_format="%.9g")
    return n


def bench_ingest(duration_s: float = 600.0, rate_hz: float = 1000.0, workdir=None) -> dict:
    """Ingest one long raw trial in a fresh process: wall time and peak memory (issue 7, item 7).

    Writes the trial (:func:`write_long_trial`) under ``workdir`` (default a new
    temporary folder, removed afterwards), then runs ``ingest_trial`` on it in a
    new Python process. Returns ``samples file_mb import_s ingest_s rows_50hz
    peak_rss_mb rss_after_import_mb``: ``ingest_s`` is reading, validation,
    filtering, resampling and writing the Parquet after the imports
    (``import_s``); ``peak_rss_mb`` is the process's peak resident memory, the
    imports included.
    """
    import json
    import os
    import shutil
    import subprocess
    import sys
    import tempfile

    root = Path(workdir) if workdir else Path(tempfile.mkdtemp(prefix="hj-ingest-"))
    try:
        raw = root / "raw" / "disturbance" / "trial01.csv"
        samples = write_long_trial(raw, duration_s, rate_hz)
        out = root / "trials" / "trial01.parquet"
        env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
        result = subprocess.run([sys.executable, "-c", _INGEST_CHILD, str(raw), str(out)], capture_output=True,
                                text=True, env=env)
        if result.returncode != 0:
            raise RuntimeError(f"ingest of {raw} failed: {result.stderr.strip().splitlines()[-1:]}")
        measured = json.loads(result.stdout.strip().splitlines()[-1])
        return {"samples": samples, "file_mb": raw.stat().st_size / 2**20, **measured}
    finally:
        if not workdir:
            shutil.rmtree(root, ignore_errors=True)


def bench_law(path=None, repeats: int = 200_000) -> tuple[float, StiffnessLaw]:
    """Seconds per call of :meth:`StiffnessLaw.evaluate` on one sample (median of 7 runs)."""
    import timeit

    default = Path("results/models/combined/law.json")
    if path is None and default.exists():
        path = default
    law = StiffnessLaw.load(path) if path else StiffnessLaw.from_dict(
        {"1": 1.8, "theta": 2.0, "omega": 0.25, "D": 0.7, "D*dD*theta": 1.0, "D*dD*omega": 0.15})
    evaluate = law.evaluate
    evaluate(0.1, 0.5, 1.0, 0.4, 2.0, 0.0, 0.0)
    runs = timeit.repeat("evaluate(0.1, 0.5, 1.0, 0.4, 2.0, 0.0, 0.0)", globals={"evaluate": evaluate},
                         number=repeats, repeat=7)
    return float(np.median(runs)) / repeats, law
