# The configuration, checked once, and the plan of every rule's inputs and outputs
# (humanjoint/workflow/plan/: result paths, input functions; testable without Snakemake).
import os

from humanjoint.registries import registry
from humanjoint.tasks import TASKS
from humanjoint.workflow import plan as hj_plan
from humanjoint.workflow.config import SYNTHETIC_ROOT

PLAN = hj_plan.load(config, workflow.source_path("../schemas/config.schema.yaml"))
# the NMM's law clock of every job (humanjoint/nmm/clock.py): jobs inherit the environment
os.environ["HUMANJOINT_LAW_CLOCK"] = config["analysis"]["law_clock"]
subject_rule = hj_plan.subject_rule  # the name of a subject's rule of a stage (ingest_S1, profiles_S1)
SUBJECTS = PLAN.subjects
MODELS = PLAN.models
PROFILE_METHOD_NAMES = registry("profile_method").names()  # every method a profile file may be made with
ENV = "../envs/humanjoint.yaml"  # every rule's conda environment under --use-conda (a venv otherwise)


wildcard_constraints:
    subject=r"[A-Za-z0-9_-]+",
    task="|".join(TASKS),
    nn=r"\d\d",
    method="|".join(PROFILE_METHOD_NAMES),
    model=r"[A-Za-z0-9_-]+",


# ---- resources: the convention every rule follows ----------------------------------
# Every rule states what ONE of its jobs needs (measured), never a site detail;
#   threads:  cores the job really uses: 1 (Snakemake's default) for this single-threaded code
#   mem_mb:   ~2-3x the largest max_rss in results/benchmarks/<stage>/*.tsv, rounded up
#   runtime:  minutes, ~5x the slowest benchmark "s" (at least 2 for a job of seconds:
#             start-up on a busy node); a callable when it grows with the trials
# Partition, account and per-job core limits live in workflow/profiles/slurm only. A job is
# a unit of science, not of start-up: a stage whose per-trial work is shorter than a job's
# start (about a second of interpreter and imports) runs one job per subject (a rule per
# subject, made in a loop over the plan's subjects); a new stage measures its jobs with
# `humanjoint benchmark cohort` and results/benchmarks/summary.csv (docs/performance.md).
JOB = {
    "short": {"mem_mb": 500, "runtime": 2},  # reads a few tables, writes one
    "figure": {"mem_mb": 1000, "runtime": 5},  # matplotlib, a simulation or two
    "fit": {"mem_mb": 1000, "runtime": 10},  # constant fits, sweeps: many simulations
    "profile": {"mem_mb": 1000, "runtime": 20},  # one trial's profile solve
}


def code(script):
    """The param `code` of a rule: the hash of the package code its script imports (humanjoint/workflow/provenance.py).

    Snakemake's own code trigger sees only the few lines of the script; its
    params trigger sees this hash, so editing a module re-runs exactly the jobs
    whose scripts import it.
    """
    return PLAN.code(script)


def kernels(script):
    """Input `kernels` of a rule: the records of the numba kernels its script's code may run (rule kernels).

    So the kernels are compiled once, before the jobs that run them, instead of
    by the first jobs side by side. `ancient`: a recompilation (the kernel
    group's own code changed) re-runs no job by itself; a job whose code
    changed re-runs by its `code` param.
    """
    return [ancient(f) for f in PLAN.kernel_inputs(script)]
