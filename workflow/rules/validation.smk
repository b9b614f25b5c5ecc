# Sections 5.4, 7.1, 7.3: laws on trials and subjects they were not fitted on, the mixed
# model telling general from subject-specific terms, and their figures.


rule validate_subject:
    input:
        unpack(PLAN.validation_inputs),
        kernels=kernels("validate_subject.py"),
    output:
        "results/validation/rows/{model}_{subject}.csv",
    params:
        code=code("validate_subject.py"),
        train=lambda w: MODELS[w.model],
        strategies=PLAN.validation["strategies"],
        max_train=PLAN.validation["max_train"],
        free=PLAN.validation["refit_constants_free"],
    resources:
        **JOB["profile"],
    conda:
        ENV
    log:
        "results/logs/validation/{model}_{subject}.log",
    benchmark:
        "results/benchmarks/validation/{model}_{subject}.tsv"
    script:
        "../scripts/validate_subject.py"


rule cross_subject:
    input:
        rows=PLAN.validation_rows(),
        kernels=kernels("cross_subject.py"),
    output:
        "results/validation/cross_subject.csv",
    params:
        code=code("cross_subject.py"),
    resources:
        **JOB["short"],
    conda:
        ENV
    log:
        "results/logs/validation/cross_subject.log",
    benchmark:
        "results/benchmarks/validation/cross_subject.tsv"
    script:
        "../scripts/cross_subject.py"


rule mixed_effects:
    input:
        unpack(PLAN.mixed_inputs),
        kernels=kernels("mixed_effects.py"),
    output:
        "results/validation/mixed_effects.csv",
        margins="results/validation/mixed_relevance.csv",
    params:
        code=code("mixed_effects.py"),
        min_abs_theta=PLAN.validation["mixed_min_abs_theta_rad"],
        samples=PLAN.validation["mixed_samples"],
        skip_s=PLAN.validation["mixed_skip_s"],
        stride=PLAN.validation["mixed_stride"],
        alpha=PLAN.validation["mixed_alpha"],
        relevance=PLAN.validation["mixed_relevance"],
        margins=PLAN.validation["mixed_relevance_sensitivity"],
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        ENV
    log:
        "results/logs/validation/mixed_effects.log",
    benchmark:
        "results/benchmarks/validation/mixed_effects.tsv"
    script:
        "../scripts/mixed_effects.py"


for fig, table, kind, content in (
    ("cross_subject", "cross_subject", "cross", "laws on unseen trials"),
    ("mixed_effects", "mixed_effects", "mixed", "general vs subject-specific terms"),
):

    rule:
        name:
            f"fig_{fig}"
        input:
            f"results/validation/{table}.csv",
            kernels=kernels("fig_validation.py"),
        output:
            report(
                PLAN.figure(fig),
                caption=f"../report/{fig}.rst",
                category="Chapter 7: validation",
                labels={"figure": fig.replace("_", "-"), "content": content},
            ),
        params:
            code=code("fig_validation.py"),
            synthetic=PLAN.validation_synthetic(),
            kind=kind,
        resources:
            **JOB["short"],
        conda:
            ENV
        log:
            f"results/logs/figures/{fig}.log",
        benchmark:
            f"results/benchmarks/figures/{fig}.tsv"
        script:
            "../scripts/fig_validation.py"


# Imposed-position models on trials they were not fitted on: the strategies of validation.strategies the
# impedance paradigm has (as fitted; leave-one-trial-out with the terms kept, and with the whole method re-run).


rule validate_position:
    input:
        unpack(PLAN.position_validation_inputs),
        kernels=kernels("validate_position.py"),
    output:
        "results/validation/position/{model}.csv",
    params:
        code=code("validate_position.py"),
        train=lambda w: MODELS[w.model],
        position=config["position"],
        laws=PLAN.law_settings(),
        strategies=PLAN.validation["strategies"],
    resources:
        **JOB["short"],
    conda:
        ENV
    log:
        "results/logs/validation/position_{model}.log",
    benchmark:
        "results/benchmarks/validation/position_{model}.tsv"
    script:
        "../scripts/validate_position.py"
