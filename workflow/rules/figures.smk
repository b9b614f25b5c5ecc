# Thesis figures as report items, one rule per figure (Chapter 3's three share one sweep and one axis).
# Which data each shows: config key `figures` and the first entry of `sensitivity.trials`.


rule fig2_5:
    input:
        unpack(step_figure_inputs),
    output:
        report(
            "results/figures/fig2_5.png",
            caption="../report/fig2_5.rst",
            category="Chapter 2",
            labels={"figure": "2.5", "content": "step response"},
        ),
    params:
        code=package_code("fig2_5.py"),
        **figure_params("step"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/figures/fig2_5.log",
    benchmark:
        "results/benchmarks/figures/fig2_5.tsv"
    script:
        "../scripts/fig2_5.py"


rule fig2_6:
    input:
        unpack(disturbance_figure_inputs),
    output:
        report(
            "results/figures/fig2_6.png",
            caption="../report/fig2_6.rst",
            category="Chapter 2",
            labels={"figure": "2.6", "content": "disturbance rejection"},
        ),
    params:
        code=package_code("fig2_6.py"),
        **figure_params("disturbance"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/figures/fig2_6.log",
    benchmark:
        "results/benchmarks/figures/fig2_6.tsv"
    script:
        "../scripts/fig2_6.py"


rule fig2_7:
    input:
        trial=lambda w: disturbance_figure_inputs(w)["trial"],
    output:
        report(
            "results/figures/fig2_7.png",
            caption="../report/fig2_7.rst",
            category="Chapter 2",
            labels={"figure": "2.7", "content": "torque disturbance"},
        ),
    params:
        code=package_code("fig2_7.py"),
        **figure_params("disturbance"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/figures/fig2_7.log",
    benchmark:
        "results/benchmarks/figures/fig2_7.tsv"
    script:
        "../scripts/fig2_7.py"


rule fig3_sweeps:
    input:
        unpack(sweep_figure_inputs),
    output:
        fig3_1=report(
            "results/figures/fig3_1.png",
            caption="../report/fig3_1.rst",
            category="Chapter 3",
            labels={"figure": "3.1", "content": "SSE vs control gain"},
        ),
        fig3_2=report(
            "results/figures/fig3_2.png",
            caption="../report/fig3_2.rst",
            category="Chapter 3",
            labels={"figure": "3.2", "content": "SSE vs damping"},
        ),
        fig3_3=report(
            "results/figures/fig3_3.png",
            caption="../report/fig3_3.rst",
            category="Chapter 3",
            labels={"figure": "3.3", "content": "SSE vs stiffness"},
        ),
    params:
        code=package_code("fig3_sweeps.py"),
        **figure_params("sweep"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/figures/fig3_sweeps.log",
    benchmark:
        "results/benchmarks/figures/fig3_sweeps.tsv"
    script:
        "../scripts/fig3_sweeps.py"


rule fig4_1:
    input:
        unpack(profile_figure_inputs),
    output:
        report(
            "results/figures/fig4_1.png",
            caption="../report/fig4_1.rst",
            category="Chapter 4",
            labels={"figure": "4.1", "content": "optimized stiffness"},
        ),
    params:
        code=package_code("fig4_1.py"),
        **figure_params("profile"),
        methods=PROFILE_METHODS,
        min_abs_theta=config["profiles"]["recovery_min_abs_theta_rad"],
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/figures/fig4_1.log",
    benchmark:
        "results/benchmarks/figures/fig4_1.tsv"
    script:
        "../scripts/fig4_1.py"


rule fig4_2:
    input:
        unpack(profile_figure_inputs),
    output:
        report(
            "results/figures/fig4_2.png",
            caption="../report/fig4_2.rst",
            category="Chapter 4",
            labels={"figure": "4.2", "content": "NMM response with optimized stiffness"},
        ),
    params:
        code=package_code("fig4_2.py"),
        **figure_params("profile"),
        methods=PROFILE_METHODS,
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/figures/fig4_2.log",
    benchmark:
        "results/benchmarks/figures/fig4_2.tsv"
    script:
        "../scripts/fig4_2.py"


# ---- Chapter 5: predictive stiffness laws (models and roles: config `models`, `laws.thesis_models`) ----


rule fig5_2:
    input:
        unpack(law_figure_inputs("model1")),
    output:
        report(
            "results/figures/fig5_2.png",
            caption="../report/fig5_2.rst",
            category="Chapter 5",
            labels={"figure": "5.2", "content": "Model 1 on its training trial"},
        ),
    params:
        code=package_code("fig5_law.py"),
        **law_figure_params("model1"),
        title="Model performance, predictive Model 1 (Table 5.2)",
        columns=1,
        subject_nmm=False,
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/figures/fig5_2.log",
    benchmark:
        "results/benchmarks/figures/fig5_2.tsv"
    script:
        "../scripts/fig5_law.py"


rule fig5_3:
    input:
        unpack(law_figure_inputs("model2")),
    output:
        report(
            "results/figures/fig5_3.png",
            caption="../report/fig5_3.rst",
            category="Chapter 5",
            labels={"figure": "5.3", "content": "Model 2 on its training trial"},
        ),
    params:
        code=package_code("fig5_law.py"),
        **law_figure_params("model2"),
        title="Model performance, predictive Model 2 (Table 5.3)",
        columns=1,
        subject_nmm=False,
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/figures/fig5_3.log",
    benchmark:
        "results/benchmarks/figures/fig5_3.tsv"
    script:
        "../scripts/fig5_law.py"


rule fig5_4:
    input:
        unpack(law_figure_inputs("combined")),
    output:
        report(
            "results/figures/fig5_4.png",
            caption="../report/fig5_4.rst",
            category="Chapter 5",
            labels={"figure": "5.4", "content": "Combined model on its training trials"},
        ),
    params:
        code=package_code("fig5_law.py"),
        **law_figure_params("combined"),
        title="Model performance, combined predictive model (Table 5.4)",
        columns=1,
        subject_nmm=False,
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/figures/fig5_4.log",
    benchmark:
        "results/benchmarks/figures/fig5_4.tsv"
    script:
        "../scripts/fig5_law.py"


rule fig5_5:
    input:
        unpack(law_figure_inputs("combined", "step")),
    output:
        report(
            "results/figures/fig5_5.png",
            caption="../report/fig5_5.rst",
            category="Chapter 5",
            labels={"figure": "5.5", "content": "step response, combined law vs constant"},
        ),
    params:
        code=package_code("fig5_law.py"),
        **law_figure_params("combined", "step"),
        title="Step response with the combined predictive law (Section 5.3.3) and with constant stiffness",
        columns=2,
        subject_nmm=True,
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/figures/fig5_5.log",
    benchmark:
        "results/benchmarks/figures/fig5_5.tsv"
    script:
        "../scripts/fig5_law.py"


rule fig5_6:
    input:
        unpack(law_figure_inputs("combined", "other")),
    output:
        report(
            "results/figures/fig5_6.png",
            caption="../report/fig5_6.rst",
            category="Chapter 5",
            labels={"figure": "5.6", "content": "other subject under the combined law"},
        ),
    params:
        code=package_code("fig5_law.py"),
        **law_figure_params("combined", "other"),
        title="Disturbance rejection of another subject under the combined predictive law",
        columns=1,
        subject_nmm=False,
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/figures/fig5_6.log",
    benchmark:
        "results/benchmarks/figures/fig5_6.tsv"
    script:
        "../scripts/fig5_law.py"


rule law_tables:
    input:
        unpack(law_table_inputs),
    output:
        law_table_outputs(),
    params:
        code=package_code("law_tables.py"),
        models=MODELS,
        roles=LAW_ROLES,
        tables=law_table_keys(),
        synthetic=any(hj.is_synthetic(SUBJECTS[r["subject"]]) for refs in MODELS.values() for r in refs),
    threads: 1
    resources:
        mem_mb=500,
        runtime=2,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/laws/tables.log",
    benchmark:
        "results/benchmarks/laws/tables.tsv"
    script:
        "../scripts/law_tables.py"


rule fig6_4:
    input:
        "results/bench/step.csv",
    output:
        report(
            "results/figures/fig6_4.png",
            caption="../report/fig6_4.rst",
            category="Chapter 6",
            labels={"figure": "6.4", "content": "bench step response"},
        ),
    params:
        code=package_code("fig6_4.py"),
        constant_k=config["bench"]["constant_k"],
        law_model=config["bench"]["law_model"],
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/figures/fig6_4.log",
    benchmark:
        "results/benchmarks/figures/fig6_4.tsv"
    script:
        "../scripts/fig6_4.py"


rule fig6_5:
    input:
        "results/bench/rotation.csv",
    output:
        report(
            "results/figures/fig6_5.png",
            caption="../report/fig6_5.rst",
            category="Chapter 6",
            labels={"figure": "6.5", "content": "bench disturbance rejection"},
        ),
    params:
        code=package_code("fig6_5.py"),
        constant_k=config["bench"]["constant_k"],
        law_model=config["bench"]["law_model"],
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/figures/fig6_5.log",
    benchmark:
        "results/benchmarks/figures/fig6_5.tsv"
    script:
        "../scripts/fig6_5.py"
