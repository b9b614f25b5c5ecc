"""Rules fig5_2 ... fig5_6: data vs constant-stiffness NMM vs NMM with a model's law (thesis Figs 5.2-5.6)."""

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.figures.ch5 import law_figure

with logged(snakemake.log[0]) as log:
    p = snakemake.params
    law_figure(snakemake.input.trials, dict(zip(p.subjects, snakemake.input.nmm)),
               dict(zip(p.subjects, snakemake.input.constant)), snakemake.input.law, snakemake.output[0], p.title,
               law_label=f"law of model {p.model}", columns=p.columns, subject_nmm=p.subject_nmm, log=log)
