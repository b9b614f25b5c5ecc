"""Rules fig_cross_subject and fig_mixed_effects: the validation figures."""

from humanjoint.figures.validation import fig_cross_subject, fig_mixed_effects
from humanjoint.workflow.runner import logged

with logged(snakemake.log[0]):
    draw = fig_cross_subject if snakemake.params.kind == "cross" else fig_mixed_effects
    draw(snakemake.input[0], snakemake.output[0], snakemake.params.synthetic)
