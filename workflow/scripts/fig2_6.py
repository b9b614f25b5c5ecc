"""Rule fig2_6: disturbance rejection, data vs NMM with constant stiffness (thesis Fig. 2.6)."""

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.figures.ch2 import fig2_6

with logged(snakemake.log[0]):
    fig2_6(snakemake.input.trial, snakemake.input.nmm, snakemake.input.fits, snakemake.output[0])
