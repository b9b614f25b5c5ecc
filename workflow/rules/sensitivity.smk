# One-factor-at-a-time sensitivity of the SSE to gain, damping and stiffness (thesis Section 3.2).


rule sensitivity_sweep:
    input:
        trial="results/trials/{subject}/disturbance/trial{nn}.parquet",
        nmm="results/constant/{subject}_nmm.json",
    output:
        "results/sensitivity/{subject}_trial{nn}.csv",
    params:
        code=package_code("sensitivity_sweep.py"),
        specs={p: config["sensitivity"][p] for p in ("gain", "damping", "stiffness")},
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/sensitivity/{subject}_trial{nn}.log",
    benchmark:
        "results/benchmarks/sensitivity/{subject}_trial{nn}.tsv"
    script:
        "../scripts/sensitivity_sweep.py"
