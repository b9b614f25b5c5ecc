# The motor bench of thesis Chapter 6, simulated: a step and the rubber-band rotation test,
# with constant stiffness and with a fitted law.


rule bench_tests:
    input:
        law=lambda w: bench_law(),
    output:
        step="results/bench/step.csv",
        rotation="results/bench/rotation.csv",
        summary="results/bench/summary.csv",
    params:
        code=package_code("bench_tests.py"),
        bench=config["bench"],
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/bench/tests.log",
    benchmark:
        "results/benchmarks/bench/tests.tsv"
    script:
        "../scripts/bench_tests.py"
