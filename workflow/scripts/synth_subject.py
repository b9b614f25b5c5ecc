"""Rule synth_subject: write one synthetic subject's raw trials and ground truth."""

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.synth import write_synthetic

with logged(snakemake.log[0]) as log:
    p = snakemake.params
    trials = write_synthetic(snakemake.wildcards.subject, p.entry, p.settings, snakemake.output[0],
                             analysis_dt=p.dt, position_dt=p.position_dt)
    log.info("synthetic subject %s: %s", snakemake.wildcards.subject, trials)
