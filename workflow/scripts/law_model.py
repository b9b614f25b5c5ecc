"""Rule law_model: one model's law from its training trials (screen, closed-loop refit, 3 % rule)."""

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.laws import run_model

with logged(snakemake.log[0]) as log:
    run_model(snakemake.wildcards.model, snakemake.params.train, snakemake.input.trials, snakemake.input.profiles,
              snakemake.input.nmm, snakemake.input.constant, snakemake.params.laws, dict(snakemake.output), log,
              step_paths=snakemake.input.get("steps", []), task=snakemake.params.task,
              position=snakemake.params.position)
