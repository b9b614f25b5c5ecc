"""Rule fetch_raw: download a recording's published file into raw_dir, pinned by its SHA-256 (humanjoint.workflow.fetch),
and write the rule's record of it (the raw file itself is never the rule's output: PLAN.downloads says why)."""

from humanjoint.workflow.fetch import fetch, write_record
from humanjoint.workflow.runner import logged

with logged(snakemake.log[0]) as log:
    path = fetch(snakemake.params.url, snakemake.params.sha256, snakemake.params.path)
    write_record(snakemake.output[0], path, snakemake.params.url, snakemake.params.sha256)
    log.info("%s: %s, sha256 %s", path, snakemake.params.url, snakemake.params.sha256)
