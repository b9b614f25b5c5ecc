"""Rule fig3_sweeps: SSE vs control gain, damping and stiffness (thesis Figs 3.1-3.3)."""

from humanjoint.figures.ch3 import sweep_figures_from_files
from humanjoint.workflow.runner import logged

with logged(snakemake.log[0]):
    sweep_figures_from_files(snakemake.input.sweep, snakemake.input.trial, snakemake.input.nmm,
                             {name: snakemake.output[name] for name in ("fig3_1", "fig3_2", "fig3_3")})
