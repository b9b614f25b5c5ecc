"""Rule law_model: one model's law from its training trials (screen, closed-loop refit, 3 % rule)."""

from humanjoint.laws.stage import run_model
from humanjoint.workflow.runner import logged

with logged(snakemake.log[0]) as log:
    run_model(snakemake.wildcards.model, snakemake.params.train, snakemake.input.trials, snakemake.input.profiles,
              snakemake.input.nmm, snakemake.input.constant, snakemake.params.laws, dict(snakemake.output), log)
