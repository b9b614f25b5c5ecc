"""Rule mixed_effects: general vs subject-specific terms of a fitted law (Sections 7.1, 7.3)."""

from pathlib import Path

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.validation import run_mixed

with logged(snakemake.log[0]) as log:
    truth = {Path(p).name: p for p in snakemake.input.get("truth", [])} if "truth" in snakemake.input.keys() else None
    run_mixed(snakemake.input.trials, snakemake.input.profiles, snakemake.input.coefficients, snakemake.output[0],
              min_abs_theta=snakemake.params.min_abs_theta, skip_s=snakemake.params.skip_s,
              stride=snakemake.params.stride, alpha=snakemake.params.alpha, truth_dirs=truth, log=log,
              samples=snakemake.params.samples, relevance=snakemake.params.relevance,
              margins=snakemake.params.margins, margins_csv=snakemake.output.margins)
