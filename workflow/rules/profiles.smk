# Chapter 4: optimized time-varying stiffness k(i) and per-interval damping B of every trial
# and method, one job per subject (a rule each, profiles_<subject>: its disturbance trials and
# its imposed-position trials); the summary; for synthetic subjects the recovery of the hidden
# k(t); Figs 4.1 and 4.2.


# With profiles.controller: joint, a subject's controller constants identified with its profiles
# (docs/methods/controller.md); its profile job and its laws then use them.
rule controller_subject:
    input:
        unpack(PLAN.controller_inputs),
        kernels=kernels("controller_subject.py"),
    output:
        nmm="results/constant/{subject}/controller_joint.json",
        rounds="results/constant/{subject}/controller_joint.csv",
    params:
        code=code("controller_subject.py"),
        profile=PLAN.profile_params(),
        joint=PLAN.controller_params(),
        bounds=config["constant"]["bounds"],
    resources:
        mem_mb=1000,
        runtime=30,
    conda:
        ENV
    log:
        "results/logs/constant/{subject}_controller.log",
    benchmark:
        "results/benchmarks/constant/{subject}_controller.tsv"
    script:
        "../scripts/controller_subject.py"


for subject in PLAN.profile_subjects():

    rule:
        name:
            subject_rule("profiles", subject)
        input:
            **PLAN.profile_subject_inputs(subject),
            kernels=kernels("profile_subject.py"),
        output:
            PLAN.profile_subject_outputs(subject),
        params:
            code=code("profile_subject.py"),
            jobs=PLAN.profile_jobs(subject),
            disturbance=PLAN.profile_params(),
            position=PLAN.position_profile_params(),
        resources:
            mem_mb=1000,
            runtime=PLAN.profile_runtime(subject),
        conda:
            ENV
        log:
            f"results/logs/profiles/{subject}.log",
        benchmark:
            f"results/benchmarks/profiles/{subject}.tsv"
        script:
            "../scripts/profile_subject.py"


rule profile_summary:
    input:
        rows=PLAN.profile_rows(),
        kernels=kernels("profile_summary.py"),
    output:
        "results/profiles/summary.csv",
    params:
        code=code("profile_summary.py"),
    resources:
        **JOB["short"],
    conda:
        ENV
    log:
        "results/logs/profiles/summary.log",
    benchmark:
        "results/benchmarks/profiles/summary.tsv"
    script:
        "../scripts/profile_summary.py"


rule profile_recovery:
    input:
        unpack(PLAN.recovery_inputs),
        kernels=kernels("profile_recovery.py"),
    output:
        "results/profiles/recovery.csv",
    params:
        code=code("profile_recovery.py"),
        min_abs_theta=config["profiles"]["recovery_min_abs_theta_rad"],
        skip_s=config["profiles"]["recovery_skip_s"],
    resources:
        **JOB["short"],
    conda:
        ENV
    log:
        "results/logs/profiles/recovery.log",
    benchmark:
        "results/benchmarks/profiles/recovery.tsv"
    script:
        "../scripts/profile_recovery.py"


rule fig4_1:
    input:
        unpack(PLAN.profile_figure_inputs),
        kernels=kernels("fig4_1.py"),
    output:
        report(
            PLAN.figure("fig4_1"),
            caption="../report/fig4_1.rst",
            category="Chapter 4",
            labels={"figure": "4.1", "content": "optimized stiffness"},
        ),
    params:
        code=code("fig4_1.py"),
        **PLAN.figure_params("profile"),
        methods=PLAN.profile_methods,
        min_abs_theta=config["profiles"]["recovery_min_abs_theta_rad"],
    resources:
        **JOB["figure"],
    conda:
        ENV
    log:
        "results/logs/figures/fig4_1.log",
    benchmark:
        "results/benchmarks/figures/fig4_1.tsv"
    script:
        "../scripts/fig4_1.py"


rule fig4_2:
    input:
        unpack(PLAN.profile_figure_inputs),
        kernels=kernels("fig4_2.py"),
    output:
        report(
            PLAN.figure("fig4_2"),
            caption="../report/fig4_2.rst",
            category="Chapter 4",
            labels={"figure": "4.2", "content": "NMM response with optimized stiffness"},
        ),
    params:
        code=code("fig4_2.py"),
        **PLAN.figure_params("profile"),
        methods=PLAN.profile_methods,
    resources:
        **JOB["figure"],
    conda:
        ENV
    log:
        "results/logs/figures/fig4_2.log",
    benchmark:
        "results/benchmarks/figures/fig4_2.tsv"
    script:
        "../scripts/fig4_2.py"


# Imposed-position trials (docs/methods/position.md; their profiles, a quadratic program on the task's
# grid, are made by the subject's profile rule above): for synthetic subjects the recovery of the
# hidden k(theta_op); the trial table of the constant fits, the full k(t) and least squares.


rule position_recovery:
    input:
        unpack(PLAN.position_recovery_inputs),
        kernels=kernels("position_recovery.py"),
    output:
        "results/profiles/position_recovery.csv",
    params:
        code=code("position_recovery.py"),
        reflex=config["position"]["constant"]["reflex"],
        inertia=config["position"]["constant"]["inertia"],
        constraints=PLAN.position_profile_params()["constraints"],
    resources:
        **JOB["short"],
    conda:
        ENV
    log:
        "results/logs/profiles/position_recovery.log",
    benchmark:
        "results/benchmarks/profiles/position_recovery.tsv"
    script:
        "../scripts/position_recovery.py"


# The recovery targets (docs/methods/recovery.md): every synthetic trial of both paradigms, one definition.
rule recovery_targets:
    input:
        unpack(PLAN.recovery_targets_inputs),
        kernels=kernels("recovery_targets.py"),
    output:
        csv=report(
            "results/tables/recovery_targets.csv",
            caption="../report/recovery_targets.rst",
            category="Chapter 4",
            labels={"table": "recovery targets", "content": "synthetic k(t) of both paradigms against the targets"},
        ),
        md="results/tables/recovery_targets.md",
    params:
        code=code("recovery_targets.py"),
        targets=config["profiles"]["recovery_targets"],
        skip_s=config["profiles"]["recovery_skip_s"],
    resources:
        **JOB["short"],
    conda:
        ENV
    log:
        "results/logs/tables/recovery_targets.log",
    benchmark:
        "results/benchmarks/tables/recovery_targets.tsv"
    script:
        "../scripts/recovery_targets.py"


rule position_table:
    input:
        unpack(PLAN.position_table_inputs),
        kernels=kernels("position_table.py"),
    output:
        report(
            "results/tables/position_trials.csv",
            caption="../report/position_trials.rst",
            category="Imposed-position trials",
            labels={"table": "position trials", "content": "constant fits, full k(t), least squares, reflex"},
        ),
        "results/tables/position_trials.md",
        "results/tables/position_background.csv",
        "results/tables/position_noise_scaling.csv",
    params:
        code=code("position_table.py"),
        **PLAN.position_table_params(),
        inertia=config["position"]["constant"]["inertia"],
        constraints=PLAN.position_profile_params()["constraints"],
        noise=PLAN.position_profile_params()["settings"].get("noise"),
    resources:
        **JOB["fit"],
    conda:
        ENV
    log:
        "results/logs/tables/position_trials.log",
    benchmark:
        "results/benchmarks/tables/position_trials.tsv"
    script:
        "../scripts/position_table.py"


# Movement cycles (docs/methods/position.md, "Movement cycles"): the phase model of every position
# trial whose subject or trial declares cycle_s (in the default cohort, the synthetic A3).
rule position_phase:
    input:
        unpack(PLAN.position_phase_inputs),
        kernels=kernels("position_phase.py"),
    output:
        phase=[f for f in PLAN.position_phase_outputs() if f.endswith(".phase.csv")],
        table="results/tables/position_phase.csv",
        figures=PLAN.position_phase_figures(),
    params:
        code=code("position_phase.py"),
        **PLAN.position_phase_params(),
    resources:
        **JOB["short"],
    conda:
        ENV
    log:
        "results/logs/tables/position_phase.log",
    benchmark:
        "results/benchmarks/tables/position_phase.tsv"
    script:
        "../scripts/position_phase.py"
