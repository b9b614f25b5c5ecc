"""Rule bench_tests: the Chapter 6 step and rotation tests on the simulated bench."""

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.bench import run_bench_tests

with logged(snakemake.log[0]) as log:
    run_bench_tests(snakemake.input.law, snakemake.params.bench, dict(snakemake.output), log)
