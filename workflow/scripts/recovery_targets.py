"""Rule recovery_targets: every synthetic trial's profile of both paradigms against the recovery targets."""

from pathlib import Path

from humanjoint.profiles.targets import Targets
from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.targets import write_recovery_targets

with logged(snakemake.log[0]) as log:
    i, p = snakemake.input, snakemake.params
    truth = {Path(d).name: d for d in i.truth}
    write_recovery_targets({"disturbance": list(i.disturbance), "position": list(i.position)}, truth,
                           Targets.from_config(p.targets, p.skip_s), snakemake.output.csv, snakemake.output.md, log)
