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
