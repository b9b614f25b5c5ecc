"""Rule fig6_4: the simulated bench (thesis Fig. 6.4)."""

from humanjoint.figures.ch6 import fig6_4
from humanjoint.workflow.runner import logged

with logged(snakemake.log[0]):
    fig6_4(snakemake.input[0], snakemake.output[0], snakemake.params.constant_k, snakemake.params.law_model)
