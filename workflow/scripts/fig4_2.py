"""Rule fig4_2: measured angle vs the NMM with the optimized profiles (thesis Fig. 4.2)."""

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.figures.ch4 import fig4_2

with logged(snakemake.log[0]):
    fig4_2({m: snakemake.input[m] for m in snakemake.params.methods}, snakemake.output[0])
