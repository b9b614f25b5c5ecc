# Raw trials -> validated, anti-aliased analysis-grid Parquet with derivatives (thesis 2.3, 4.2).


rule ingest_trial:
    input:
        PLAN.ingest_input,
    output:
        "results/trials/{subject}/{task}/trial{nn}.parquet",
    params:
        code=code("ingest_trial.py"),
        raw=PLAN.raw_trial,
        analysis=config["analysis"],
        position=config["position"],
        options=PLAN.raw_options,
        meta=PLAN.trial_metadata,
    resources:
        mem_mb=500,
        runtime=2,
    conda:
        ENV
    log:
        "results/logs/ingest/{subject}_{task}_trial{nn}.log",
    benchmark:
        "results/benchmarks/ingest/{subject}_{task}_trial{nn}.tsv"
    script:
        "../scripts/ingest_trial.py"
