# The numba kernels (simulator, Jacobian, screen, impedance) compiled into numba's cache once, before the
# jobs that run them: every rule's input `kernels` (common.smk) waits for the groups its code uses.


rule kernels:
    output:
        "results/benchmarks/kernels/{group}.compiled.json",
    wildcard_constraints:
        group="|".join(PLAN.kernel_groups()),
    params:
        code=code("kernels.py"),
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        ENV
    log:
        "results/logs/kernels/{group}.log",
    benchmark:
        "results/benchmarks/kernels/{group}.tsv"
    script:
        "../scripts/kernels.py"
