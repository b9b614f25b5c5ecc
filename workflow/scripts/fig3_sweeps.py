"""Rule fig3_sweeps: SSE vs control gain, damping and stiffness (thesis Figs 3.1-3.3)."""

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.figures.ch3 import fig3_sweeps

with logged(snakemake.log[0]):
    fig3_sweeps(snakemake.input.sweep, snakemake.input.trial, snakemake.input.nmm,
                {name: snakemake.output[name] for name in ("fig3_1", "fig3_2", "fig3_3")})
