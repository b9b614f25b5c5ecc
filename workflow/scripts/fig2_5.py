"""Rule fig2_5: normalized step response, data vs NMM (thesis Fig. 2.5)."""

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.figures.ch2 import fig2_5

with logged(snakemake.log[0]):
    fig2_5(snakemake.input.trials, snakemake.input.nmm, snakemake.output[0])
