"""Rule ingest_trial: validate one raw trial and write its analysis-grid Parquet."""

from humanjoint.io import ValidationLimits
from humanjoint.io.position import PositionSettings
from humanjoint.signals import FilterSpec
from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.ingest import ingest_trial

with logged(snakemake.log[0]) as log:
    analysis, position = snakemake.params.analysis, snakemake.params.position
    lim = position["limits"]
    limits = ValidationLimits(**{**analysis["limits"], "min_duration_s": {**analysis["limits"]["min_duration_s"],
                                                                          "position": lim["min_duration_s"]}},
                              position_min_rate_hz=lim["min_rate_hz"], position_max_abs_torque_nm=lim["max_abs_torque_nm"])
    frame = ingest_trial(snakemake.params.raw, snakemake.output[0], snakemake.wildcards.task, dt=analysis["dt"],
                         spec=FilterSpec(**analysis["filter"]), limits=limits,
                         metadata={**snakemake.params.meta, "source": snakemake.params.raw},
                         position=PositionSettings(**position["analysis"]), **snakemake.params.options, log=log)
    log.info("%s: %d samples at %.0f Hz", snakemake.output[0], len(frame), 1 / frame.attrs["dt_s"])
