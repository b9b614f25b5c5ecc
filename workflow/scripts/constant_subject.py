"""Rule constant_subject: a subject's NMM constants fitted on its step trials."""

from humanjoint.nmm import NMMParams
from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.constant import write_subject_constants

with logged(snakemake.log[0]) as log:
    write_subject_constants(snakemake.input, NMMParams(**snakemake.params.start), snakemake.output[0],
                            free=snakemake.params.free, bounds=snakemake.params.bounds, log=log)
