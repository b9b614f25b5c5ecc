# Config validation, look-ups and input functions shared by all rule files.
from pathlib import Path

from snakemake.utils import validate

from humanjoint import config as hj


hj.validate_schema(config, workflow.source_path("../schemas/config.schema.yaml"))
validate(config, schema="../schemas/config.schema.yaml", set_default=True)
config["subjects"] = hj.with_clones(config)  # `cohort:` adds virtual subjects (none by default)
hj.check_config(config)

SUBJECTS = config["subjects"]
TRIALS = {name: hj.subject_trials(name, entry) for name, entry in SUBJECTS.items()}
SYNTHETIC = [name for name, entry in SUBJECTS.items() if hj.is_synthetic(entry) and "raw_dir" not in entry]


wildcard_constraints:
    subject=r"[A-Za-z0-9_-]+",
    task=r"step|disturbance",
    nn=r"\d\d",


# ---- resources: the convention every rule follows ---------------------------
# Every rule states what ONE of its jobs needs (measured), never a site detail;
#   threads:  cores the job really uses (1 for the single-threaded numpy/numba code)
#   mem_mb:   ~2-3x the largest max_rss in results/benchmarks/<stage>/*.tsv, rounded up
#   runtime:  minutes, ~5x the slowest benchmark "s" (at least 2 for a job of seconds:
#             start-up on a busy node); a callable when it grows with the trials
# Partition, account and per-job core limits live in workflow/profiles/slurm only.
# Short per-trial rules are batched there with `groups:`/`group-components:`
# (README, "Running on a SLURM cluster"); a new stage measures its jobs with
# `humanjoint benchmark cohort` and results/benchmarks/summary.csv.


def synth_runtime(wildcards):
    """Minutes for one synth_subject job: ~0.3-1 s per trial measured, so 2 + 1 per 20 trials."""
    return 2 + sum(len(n) for n in TRIALS[wildcards.subject].values()) // 20


def raw_trial(wildcards):
    """Path of one trial's raw file."""
    entry = SUBJECTS[wildcards.subject]
    return str(hj.raw_trial_path(wildcards.subject, entry, wildcards.task, int(wildcards.nn)))


def ingest_input(wildcards):
    """The raw file of a real trial, or the folder rule synth_subject writes it into."""
    if wildcards.subject in SYNTHETIC:
        return f"{hj.SYNTHETIC_ROOT}/{wildcards.subject}"
    return raw_trial(wildcards)


def trial_metadata(wildcards):
    """Provenance stored in the 50 Hz Parquet: per subject, never the ground truth."""
    entry = SUBJECTS[wildcards.subject]
    return {
        "subject": wildcards.subject,
        "task": wildcards.task,
        "trial": int(wildcards.nn),
        "synthetic": hj.is_synthetic(entry),
        "height_m": entry["height_m"],
        "mass_kg": entry["mass_kg"],
    }


def trial_files(task=None, subjects=None):
    """50 Hz trial Parquet files of the given task (all tasks by default)."""
    files = []
    for name in subjects or SUBJECTS:
        for t, numbers in TRIALS[name].items():
            if task in (None, t):
                files += [f"results/trials/{name}/{t}/trial{n:02d}.parquet" for n in numbers]
    return files


# ---- Chapter 3: constant fits (rules in constant.smk) ------------------------


def constant_outputs():
    return []


# ---- Chapter 3: sensitivity sweeps (sensitivity.smk) -------------------------


def sensitivity_outputs():
    return []


# ---- Chapter 4: k(t) and B profiles (profiles.smk) ---------------------------


def profile_outputs():
    return []


# ---- Chapter 5: predictive laws (laws.smk) -----------------------------------


def law_outputs():
    return []


# ---- Sections 5.4, 7.1: validation (validation.smk) --------------------------


def validation_outputs():
    return []


# ---- Chapter 6: motor bench (bench.smk) --------------------------------------


def bench_outputs():
    return []


# ---- figures and tables (figures.smk) ----------------------------------------


def figure_outputs():
    return []


# ---- everything ---------------------------------------------------------------


def all_outputs():
    return (
        trial_files()
        + constant_outputs()
        + sensitivity_outputs()
        + profile_outputs()
        + law_outputs()
        + validation_outputs()
        + bench_outputs()
        + figure_outputs()
    )
