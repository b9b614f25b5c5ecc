"""Rule profile_recovery: optimized k(t) against the hidden true k(t) of the synthetic subjects."""

from pathlib import Path

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.profiles import write_recovery

with logged(snakemake.log[0]) as log:
    truth_dirs = {Path(p).name: p for p in snakemake.input.truth}
    table = write_recovery(snakemake.input.profiles, truth_dirs, snakemake.params.min_abs_theta, snakemake.output[0],
                           skip_s=snakemake.params.skip_s)
    log.info("\n%s", table.groupby("method")[["corr", "rmse", "rmse_rel", "coverage"]].median().to_string())
