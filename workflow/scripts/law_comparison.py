"""Rule law_comparison: the selection methods side by side on each synthetic model -> comparison.csv."""

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.laws import grouped_inputs, run_comparison

with logged(snakemake.log[0]) as log:
    run_comparison(grouped_inputs(snakemake.input), snakemake.params.laws, snakemake.output[0], log)
