# Laws on trials and subjects they were not fitted on (thesis Sections 5.4, 7.1), and the
# mixed model telling general from subject-specific terms (Section 7.3).


rule validate_subject:
    input:
        unpack(validation_inputs),
    output:
        "results/validation/rows/{model}_{subject}.csv",
    params:
        code=package_code("validate_subject.py"),
        train=lambda w: MODELS[w.model],
        strategies=VALIDATION["strategies"],
        max_train=VALIDATION["max_train"],
        free=VALIDATION["refit_constants_free"],
    threads: 1
    resources:
        mem_mb=1000,
        runtime=20,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/validation/{model}_{subject}.log",
    benchmark:
        "results/benchmarks/validation/{model}_{subject}.tsv"
    script:
        "../scripts/validate_subject.py"


rule cross_subject:
    input:
        validation_rows(),
    output:
        "results/validation/cross_subject.csv",
    params:
        code=package_code("cross_subject.py"),
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/validation/cross_subject.log",
    benchmark:
        "results/benchmarks/validation/cross_subject.tsv"
    script:
        "../scripts/cross_subject.py"


rule mixed_effects:
    input:
        unpack(mixed_inputs),
    output:
        "results/validation/mixed_effects.csv",
    params:
        code=package_code("mixed_effects.py"),
        min_abs_theta=VALIDATION["mixed_min_abs_theta_rad"],
        skip_s=VALIDATION["mixed_skip_s"],
        stride=VALIDATION["mixed_stride"],
        alpha=VALIDATION["mixed_alpha"],
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/validation/mixed_effects.log",
    benchmark:
        "results/benchmarks/validation/mixed_effects.tsv"
    script:
        "../scripts/mixed_effects.py"


rule fig_cross_subject:
    input:
        "results/validation/cross_subject.csv",
    output:
        report(
            "results/figures/cross_subject.png",
            caption="../report/cross_subject.rst",
            category="Chapter 7: validation",
            labels={"figure": "cross-subject", "content": "laws on unseen trials"},
        ),
    params:
        code=package_code("fig_validation.py"),
        synthetic=validation_synthetic(),
        kind="cross",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/figures/cross_subject.log",
    benchmark:
        "results/benchmarks/figures/cross_subject.tsv"
    script:
        "../scripts/fig_validation.py"


rule fig_mixed_effects:
    input:
        "results/validation/mixed_effects.csv",
    output:
        report(
            "results/figures/mixed_effects.png",
            caption="../report/mixed_effects.rst",
            category="Chapter 7: validation",
            labels={"figure": "mixed model", "content": "general vs subject-specific terms"},
        ),
    params:
        code=package_code("fig_validation.py"),
        synthetic=validation_synthetic(),
        kind="mixed",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/figures/mixed_effects.log",
    benchmark:
        "results/benchmarks/figures/mixed_effects.tsv"
    script:
        "../scripts/fig_validation.py"
