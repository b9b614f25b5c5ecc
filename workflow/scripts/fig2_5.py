"""Rule fig2_5: normalized step response, data vs NMM (thesis Fig. 2.5)."""

from humanjoint.figures.ch2 import fig2_5_from_files
from humanjoint.workflow.runner import logged

with logged(snakemake.log[0]):
    fig2_5_from_files(snakemake.input.trials, snakemake.input.nmm, snakemake.output[0])
