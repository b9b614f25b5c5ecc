"""Rules fig_cross_subject and fig_mixed_effects: the validation figures."""

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.figures.validation import validation_figure

with logged(snakemake.log[0]):
    validation_figure(snakemake.params.kind, snakemake.input[0], snakemake.output[0], snakemake.params.synthetic)
