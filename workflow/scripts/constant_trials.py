"""Rule constant_trials: the constant stiffness (and damping) of every trial of a subject."""

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.constant import write_trial_constants

with logged(snakemake.log[0]) as log:
    write_trial_constants(snakemake.input.trials, snakemake.input.nmm, snakemake.output[0],
                          free=snakemake.params.free, bounds=snakemake.params.bounds, log=log,
                          position=snakemake.params.position)
