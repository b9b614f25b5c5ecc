# Raw trials -> validated, anti-aliased analysis-grid Parquet with derivatives (thesis 2.3, 4.2):
# one job per subject (a rule each, ingest_<subject>), writing every trial's file.

for subject in PLAN.ingest_subjects():

    rule:
        name:
            subject_rule("ingest", subject)
        input:
            raw=PLAN.ingest_subject_input(subject),
            kernels=kernels("ingest_subject.py"),
        output:
            [job["out"] for job in PLAN.ingest_jobs(subject)],
        params:
            code=code("ingest_subject.py"),
            jobs=PLAN.ingest_jobs(subject),
            analysis=config["analysis"],
            position=config["position"],
        resources:
            mem_mb=500,
            runtime=PLAN.ingest_runtime(subject),
        conda:
            ENV
        log:
            f"results/logs/ingest/{subject}.log",
        benchmark:
            f"results/benchmarks/ingest/{subject}.tsv"
        script:
            "../scripts/ingest_subject.py"


# A recording published on the web (subjects.NAME.recordings.TASK.url): fetched once into raw_dir, pinned by
# its SHA-256 (humanjoint/workflow/fetch.py). The output is a record in results/, never the raw file, which
# Snakemake would delete before re-running the job (PLAN.downloads says when); the subject's ingest job takes
# the record as its input and reads the file.
for _download in PLAN.downloads():

    rule:
        name:
            f"fetch_raw_{_download['subject']}_{_download['task']}"
        localrule: True  # on a cluster, the head node (which has the network) downloads
        input:
            kernels=kernels("fetch_raw.py"),
        output:
            _download["record"],
        params:
            code=code("fetch_raw.py"),
            path=_download["path"],
            url=_download["url"],
            sha256=_download["sha256"],
        resources:
            mem_mb=500,
            runtime=10,
        conda:
            ENV
        log:
            f"results/logs/fetch/{_download['subject']}_{_download['task']}.log",
        script:
            "../scripts/fetch_raw.py"
