# Constant-parameter fits (thesis Sections 2.6.1, 3.2, 5.4): a subject's NMM constants
# on its step trials, then per trial the constant stiffness (and damping, if configured).


rule constant_subject:
    input:
        subject_trial_files,
    output:
        "results/constant/{subject}_nmm.json",
    params:
        code=package_code("constant_subject.py"),
        start=subject_start,
        free=config["constant"]["subject_free"],
        bounds=config["constant"]["bounds"],
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/constant/{subject}_nmm.log",
    benchmark:
        "results/benchmarks/constant/{subject}_nmm.tsv"
    script:
        "../scripts/constant_subject.py"


rule constant_trials:
    input:
        trials=subject_trial_files,
        nmm="results/constant/{subject}_nmm.json",
    output:
        "results/constant/{subject}.csv",
    params:
        code=package_code("constant_trials.py"),
        free=config["constant"]["trial_free"],
        bounds=config["constant"]["bounds"],
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/constant/{subject}.log",
    benchmark:
        "results/benchmarks/constant/{subject}.tsv"
    script:
        "../scripts/constant_trials.py"
