"""Rule synth_subject: write one synthetic subject's raw trials and ground truth."""

from humanjoint.synth import SyntheticSubject, SynthSettings
from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.synth import write_subject

with logged(snakemake.log[0]) as log:
    subject = SyntheticSubject.from_config(snakemake.wildcards.subject, snakemake.params.entry)
    write_subject(subject, SynthSettings.from_config(snakemake.params.settings), snakemake.output[0],
                  analysis_dt=snakemake.params.dt)
    log.info("synthetic subject %s: %s", subject.name, subject.trials)
