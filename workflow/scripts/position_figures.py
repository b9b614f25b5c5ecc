"""Rule position_figures: one subject's figures of imposed-position trials, in the field's form."""

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.figures.position import write_position_figures

with logged(snakemake.log[0]) as log:
    p = snakemake.params
    write_position_figures(snakemake.wildcards.subject, snakemake.input, p.trial, p.synthetic, p.models, p.joint,
                           p.methods, dict(zip(p.names, snakemake.output, strict=True)), log)
