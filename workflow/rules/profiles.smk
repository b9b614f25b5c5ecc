# Optimized time-varying stiffness k(i) and per-interval damping B (thesis Chapter 4):
# one job per disturbance trial and method, then the summary and, for synthetic
# subjects, the recovery of the hidden k(t).


wildcard_constraints:
    method="|".join(PROFILE_METHOD_NAMES),


rule profile_trial:
    input:
        trial="results/trials/{subject}/disturbance/trial{nn}.parquet",
        nmm="results/constant/{subject}_nmm.json",
        constant="results/constant/{subject}.csv",
    output:
        profile="results/profiles/{subject}/trial{nn}.{method}.parquet",
        row="results/profiles/rows/{subject}_trial{nn}.{method}.json",
    params:
        code=package_code("profile_trial.py"),
        **profile_params(),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=20,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/profiles/{subject}_trial{nn}.{method}.log",
    benchmark:
        "results/benchmarks/profiles/{subject}_trial{nn}.{method}.tsv"
    script:
        "../scripts/profile_trial.py"


rule profile_summary:
    input:
        profile_rows(),
    output:
        "results/profiles/summary.csv",
    params:
        code=package_code("profile_summary.py"),
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/profiles/summary.log",
    benchmark:
        "results/benchmarks/profiles/summary.tsv"
    script:
        "../scripts/profile_summary.py"


rule profile_recovery:
    input:
        unpack(recovery_inputs),
    output:
        "results/profiles/recovery.csv",
    params:
        code=package_code("profile_recovery.py"),
        min_abs_theta=config["profiles"]["recovery_min_abs_theta_rad"],
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/profiles/recovery.log",
    benchmark:
        "results/benchmarks/profiles/recovery.tsv"
    script:
        "../scripts/profile_recovery.py"
