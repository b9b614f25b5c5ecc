"""Rule ingest_trial: validate one raw trial and write its analysis-grid Parquet."""

from humanjoint.io import ValidationLimits
from humanjoint.signals import FilterSpec
from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.ingest import ingest_trial

with logged(snakemake.log[0]) as log:
    analysis = snakemake.params.analysis
    frame = ingest_trial(snakemake.params.raw, snakemake.output[0], snakemake.wildcards.task, dt=analysis["dt"],
                         spec=FilterSpec(**analysis["filter"]), limits=ValidationLimits(**analysis["limits"]),
                         metadata={**snakemake.params.meta, "source": snakemake.params.raw})
    log.info("%s: %d samples at %.0f Hz", snakemake.output[0], len(frame), 1 / analysis["dt"])
