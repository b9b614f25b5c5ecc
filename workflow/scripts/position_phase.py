"""Rule position_phase: k, B and T0 over the cycle phase of every position trial that declares a movement cycle."""

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.position_phase import write_position_phase

with logged(snakemake.log[0]) as log:
    p = snakemake.params
    write_position_phase(p.subjects, p.trials, p.cycles, snakemake.input.trials, snakemake.output.phase,
                         snakemake.output.table, log, figure_files=snakemake.output.figures,
                         synthetic=p.synthetic, profile_files=snakemake.input.profiles)
