"""Rule fig6_5: the simulated bench (thesis Fig. 6.5)."""

from humanjoint.figures.ch6 import fig6_5
from humanjoint.workflow.runner import logged

with logged(snakemake.log[0]):
    fig6_5(snakemake.input[0], snakemake.output[0], snakemake.params.constant_k, snakemake.params.law_model)
