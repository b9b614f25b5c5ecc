"""Rule controller_subject: a subject's controller constants identified together with its k(t) profiles."""

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.controller import write_joint_controller

with logged(snakemake.log[0]) as log:
    p = snakemake.params
    write_joint_controller(snakemake.input.trials, snakemake.input.nmm, snakemake.input.constant, p.profile, p.joint,
                           snakemake.output.nmm, snakemake.output.rounds, bounds=p.bounds, log=log)
