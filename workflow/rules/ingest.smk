# Raw trials -> validated, anti-aliased 50 Hz Parquet with derivatives (thesis 2.3, 4.2).


rule ingest_trial:
    input:
        ingest_input,
    output:
        "results/trials/{subject}/{task}/trial{nn}.parquet",
    params:
        code=package_code("ingest_trial.py"),
        raw=raw_trial,
        analysis=config["analysis"],
        meta=trial_metadata,
    threads: 1
    resources:
        mem_mb=500,
        runtime=2,
    conda:
        "../envs/humanjoint.yaml"
    log:
        "results/logs/ingest/{subject}_{task}_trial{nn}.log",
    benchmark:
        "results/benchmarks/ingest/{subject}_{task}_trial{nn}.tsv"
    script:
        "../scripts/ingest_trial.py"
