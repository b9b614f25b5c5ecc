"""Rule validate_subject: one model's law on one subject's unseen trials, every strategy."""

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.validation import run_validation

with logged(snakemake.log[0]) as log:
    p = snakemake.params
    run_validation(snakemake.wildcards.model, snakemake.input.law, p.train, snakemake.wildcards.subject,
                   snakemake.input.trials, snakemake.input.nmm, snakemake.input.constant, snakemake.output[0],
                   strategies=p.strategies, max_train=p.max_train, constants_free=p.free, log=log,
                   step_paths=snakemake.input.steps, fit_json=snakemake.input.fit)
