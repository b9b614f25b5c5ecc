"""Rule position_recovery: the synthetic position profiles against their hidden k(theta_op)."""

from pathlib import Path

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.position import write_position_recovery

with logged(snakemake.log[0]) as log:
    p = snakemake.params
    truth = {Path(d).name: d for d in snakemake.input.truth}
    table = write_position_recovery(snakemake.input.profiles, truth, snakemake.output[0],
                                    trial_paths=snakemake.input.trials, reflex=p.reflex, constraints=p.constraints,
                                    inertia=p.inertia)
    log.info("%d profiles compared with their hidden k(theta_op)", len(table))
