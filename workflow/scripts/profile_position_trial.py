"""Rule profile_position_trial: one position trial's k(t) and B with one method (a QP, no simulation)."""

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.position import run_position_profile

with logged(snakemake.log[0]) as log:
    p = snakemake.params
    run_position_profile(snakemake.input.trial, snakemake.input.constant, snakemake.wildcards.method, p.constraints,
                         snakemake.output.profile, snakemake.output.row, regularization=p.regularization,
                         settings=p.settings, log=log)
