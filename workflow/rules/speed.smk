# The workflow's own speed record: every job's benchmark TSV -> one table per stage.
# Runs last (its input is every other result) and on the submitting host.


localrules:
    benchmark_summary,


rule benchmark_summary:
    input:
        all_outputs(),
    output:
        "results/benchmarks/summary.csv",
    params:
        code=package_code("benchmark_summary.py"),
        root=lambda w, output: Path(output[0]).parent,  # results/benchmarks/<stage>/*.tsv
    threads: 1
    resources:
        mem_mb=500,
        runtime=2,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/summary/benchmark_summary.log",
    benchmark:
        "results/benchmarks/summary/benchmark_summary.tsv"
    script:
        "../scripts/benchmark_summary.py"
