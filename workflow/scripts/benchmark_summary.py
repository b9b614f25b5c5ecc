"""Rule benchmark_summary: per-stage times and memory from the benchmark TSVs."""

from humanjoint.workflow.atomic import write_csv
from humanjoint.workflow.benchmarks import read_benchmarks, summarize_benchmarks
from humanjoint.workflow.runner import logged

with logged(snakemake.log[0]) as log:
    jobs = read_benchmarks(snakemake.params.root)
    table = summarize_benchmarks(jobs)
    write_csv(table, snakemake.output[0])
    log.info("%d jobs in %d stages:\n%s", len(jobs), len(table) - 1, table.to_string(index=False))
