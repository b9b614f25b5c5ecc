"""Rule fig2_7: the torque disturbance of one trial (thesis Fig. 2.7)."""

from humanjoint.figures.ch2 import fig2_7_from_files
from humanjoint.workflow.runner import logged

with logged(snakemake.log[0]):
    fig2_7_from_files(snakemake.input.trial, snakemake.output[0])
