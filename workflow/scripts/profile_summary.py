"""Rule profile_summary: results/profiles/summary.csv from every trial's row."""

from humanjoint.fit.profiles.stage import write_summary
from humanjoint.workflow.runner import logged

with logged(snakemake.log[0]) as log:
    table = write_summary(snakemake.input, snakemake.output[0])
    log.info("%d rows; status counts %s", len(table), table.status.value_counts().to_dict())
