"""Rule fig4_1: optimized k(t) with the true k(t) of a synthetic subject (thesis Fig. 4.1)."""

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.figures.ch4 import fig4_1

with logged(snakemake.log[0]):
    profiles = {m: snakemake.input[m] for m in snakemake.params.methods}
    truth = snakemake.input.get("truth") if "truth" in snakemake.input.keys() else None
    fig4_1(profiles, snakemake.output[0], truth_dir=truth, min_abs_theta=snakemake.params.min_abs_theta)
