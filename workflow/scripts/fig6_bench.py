"""Rules fig6_4 and fig6_5: the simulated bench's step and rotation tests (thesis Figs 6.4, 6.5)."""

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.figures.ch6 import bench_figure

with logged(snakemake.log[0]):
    p = snakemake.params
    bench_figure(p.test, snakemake.input[0], snakemake.output[0], p.constant_k, p.law_model)
