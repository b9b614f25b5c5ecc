"""Rule law_performance: every model's law on every trial of every subject -> performance.csv, step.csv."""

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.laws import run_performance

with logged(snakemake.log[0]) as log:
    models = snakemake.params.models
    files = list(snakemake.output)
    outputs = {m: (files[2 * i], files[2 * i + 1]) for i, m in enumerate(models)}  # rule order: performance, step
    tasks = snakemake.params.tasks
    run_performance(models, snakemake.input.laws, snakemake.params.subjects, snakemake.input.trials,
                    snakemake.input.nmm, snakemake.input.constant, outputs, log, tasks=tasks,
                    fit_paths=dict(zip(models, snakemake.input.fits, strict=True)))
