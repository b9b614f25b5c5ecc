"""Rule synth_subject: write one synthetic subject's raw trials and ground truth."""

from humanjoint.synth import SyntheticSubject, SynthSettings, write_subject
from humanjoint.workflow.runner import logged

with logged(snakemake.log[0]) as log:
    subject = SyntheticSubject.from_config(snakemake.wildcards.subject, snakemake.params.entry)
    settings = SynthSettings.from_config(snakemake.params.settings)
    write_subject(subject, settings, snakemake.output[0], analysis_dt=snakemake.params.dt)
    log.info("synthetic subject %s: %s", subject.name, subject.trials)
