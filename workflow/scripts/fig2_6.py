"""Rule fig2_6: disturbance rejection, data vs NMM with constant stiffness (thesis Fig. 2.6)."""

from humanjoint.figures.ch2 import fig2_6_from_files
from humanjoint.workflow.runner import logged

with logged(snakemake.log[0]):
    fig2_6_from_files(snakemake.input.trial, snakemake.input.nmm, snakemake.input.fits, snakemake.output[0])
