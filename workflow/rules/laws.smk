# Predictive stiffness laws (thesis Chapter 5): per model (config `models`) the law found
# on its training trials (screen, closed-loop refit, 3 % rule); then, in one job each (a
# simulation costs ~2 ms, a job's start ~2 s), every model's law on every trial of every
# subject, and every model's recovery of its synthetic training subjects' hidden law.


wildcard_constraints:
    model=r"[A-Za-z0-9_-]+",


rule law_model:
    input:
        unpack(model_train_inputs),
    output:
        coefficients="results/models/{model}/coefficients.csv",
        law="results/models/{model}/law.json",
        screen="results/models/{model}/screen.csv",
        prune="results/models/{model}/prune.csv",
        fit="results/models/{model}/fit.json",
    params:
        code=package_code("law_model.py"),
        train=lambda w: MODELS[w.model],
        laws=config["laws"],
    threads: 1
    resources:
        mem_mb=1000,
        runtime=model_runtime,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/laws/{model}.log",
    benchmark:
        "results/benchmarks/laws/{model}.tsv"
    script:
        "../scripts/law_model.py"


rule law_performance:
    input:
        unpack(performance_inputs),
    output:
        [model_file(m, name) for m in MODELS for name in ("performance.csv", "step.csv")],
    params:
        code=package_code("law_performance.py"),
        models=MODELS,
        subjects=list(SUBJECTS),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=performance_runtime,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/laws/performance.log",
    benchmark:
        "results/benchmarks/laws/performance.tsv"
    script:
        "../scripts/law_performance.py"


rule law_recovery:
    input:
        unpack(law_recovery_inputs),
    output:
        [model_file(m, "recovery.csv") for m in RECOVERY_MODELS],
    params:
        code=package_code("law_recovery.py"),
        models=MODELS,
        recovered=RECOVERY_MODELS,
        subjects=RECOVERY_SUBJECTS,
    threads: 1
    resources:
        mem_mb=1000,
        runtime=2,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/laws/recovery.log",
    benchmark:
        "results/benchmarks/laws/recovery.tsv"
    script:
        "../scripts/law_recovery.py"
