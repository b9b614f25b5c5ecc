"""Rule fig6_5: the simulated bench (thesis Fig. 6.5)."""

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.figures.ch6 import bench_figure

with logged(snakemake.log[0]):
    bench_figure("rotation", snakemake.input[0], snakemake.output[0], snakemake.params.constant_k, snakemake.params.law_model)
