# Snakemake 9 profile: run the workflow on a SLURM cluster through
# snakemake-executor-plugin-slurm (installed by environment.txt).
#
#   snakemake --workflow-profile workflow/profiles/slurm
#
# Run it on the login node, from the repo root (the file system must be shared
# with the compute nodes). Site settings -- partition, account -- live here
# and nowhere else; the rules declare only what one job needs (threads, mem_mb,
# runtime; see the resource convention in workflow/rules/common.smk and the
# docs/cluster.md).

executor: slurm
jobs: 50                 # SLURM jobs queued or running at once
cores: 2                 # most CPUs one SLURM job asks for: a rule's threads are capped at
                         # this, and a group job runs at most this many of its jobs at once
latency-wait: 60         # seconds to wait for outputs written on a compute node to appear

default-resources:
  # ---- site settings: edit these for your cluster --------------------------
  slurm_partition: "main"          # `sinfo -s` lists the partitions
  # slurm_account: "my_lab"        # uncomment where jobs are charged to an account
  # ---- fallbacks for a rule that declares nothing (every rule should) ------
  mem_mb: 1000
  runtime: 30                      # minutes

# Group job batching (SLURM only; a local run ignores groups). The raw ->
# 50 Hz stage is many short jobs (synth_subject ~2-20 s, ingest_trial ~2 s),
# far below a scheduler's per-job overhead, so a subject's generator job and
# all its ingest jobs run as one SLURM job, and `group-components` packs four
# such subjects (or four trials of a real subject, which have no generator
# job) into each submission. The same for the constant fits (a subject's
# constant_subject and constant_trials, ~3-10 s, four subjects a job) and the
# per-trial profiles (profile_trial, ~2-6 s, ten a job). The per-model and
# cross-subject jobs (laws, validation, figures) are few and stay ungrouped;
# see docs/cluster.md.
groups:
  synth_subject: trials
  ingest_trial: trials
  constant_subject: fits
  constant_trials: fits
  profile_trial: profiles
group-components:
  trials: 4
  fits: 4
  profiles: 10
