"""Rule position_law_recovery: each position model's law against its synthetic subjects' hidden k(theta_op)."""

from pathlib import Path

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.laws import run_position_law_recovery

with logged(snakemake.log[0]) as log:
    p = snakemake.params
    run_position_law_recovery(p.models, dict(zip(p.recovered, snakemake.input.laws, strict=True)),
                              dict(zip(p.recovered, snakemake.input.fits, strict=True)),
                              {Path(d).name: d for d in snakemake.input.truth},
                              dict(zip(p.recovered, snakemake.output, strict=True)), log,
                              trial_paths=snakemake.input.trials, position_cfg=p.position, laws_cfg=p.laws,
                              constant_paths=snakemake.input.constant)
