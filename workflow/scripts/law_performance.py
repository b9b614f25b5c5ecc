"""Rule law_performance: every model's law on every trial of every subject -> performance.csv, step.csv."""

from humanjoint.laws.stage import run_performance
from humanjoint.workflow.runner import logged

with logged(snakemake.log[0]) as log:
    models = snakemake.params.models
    files = list(snakemake.output)
    outputs = {m: (files[2 * i], files[2 * i + 1]) for i, m in enumerate(models)}  # rule order: performance, step
    run_performance(models, snakemake.input.laws, snakemake.params.subjects, snakemake.input.trials,
                    snakemake.input.nmm, snakemake.input.constant, outputs, log)
