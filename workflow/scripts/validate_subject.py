"""Rule validate_subject: one model's law on one subject's unseen trials, every strategy."""

from humanjoint.validation.cross import run_validation
from humanjoint.workflow.runner import logged

with logged(snakemake.log[0]) as log:
    run_validation(
        snakemake.wildcards.model, snakemake.input.law, snakemake.params.train, snakemake.wildcards.subject,
        snakemake.input.trials, snakemake.input.nmm, snakemake.input.constant, snakemake.output[0],
        strategies=snakemake.params.strategies, max_train=snakemake.params.max_train,
        constants_free=snakemake.params.free, log=log,
    )
