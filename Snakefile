# humanjoint: recordings of a human elbow -> a predictive stiffness model.
# This file is a table of contents; each stage of the thesis has its own rule file.
from snakemake.utils import min_version

min_version("9.0")


configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/synth.smk"
include: "workflow/rules/ingest.smk"


rule all:
    input:
        all_outputs(),
    default_target: True
