# humanjoint: recordings of a human elbow -> a predictive stiffness model.
# This file is a table of contents; each stage of the thesis has its own rule file.
from snakemake.utils import min_version

min_version("9.0")


configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/synth.smk"
include: "workflow/rules/ingest.smk"
include: "workflow/rules/constant.smk"
include: "workflow/rules/sensitivity.smk"
include: "workflow/rules/profiles.smk"
include: "workflow/rules/laws.smk"
include: "workflow/rules/validation.smk"
include: "workflow/rules/bench.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/speed.smk"


rule all:
    input:
        all_outputs(),
        "results/benchmarks/summary.csv",
    default_target: True
