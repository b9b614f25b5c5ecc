"""Rule fig2_7: the torque disturbance of one trial (thesis Fig. 2.7)."""

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.figures.ch2 import fig2_7

with logged(snakemake.log[0]):
    fig2_7(snakemake.input.trial, snakemake.output[0])
