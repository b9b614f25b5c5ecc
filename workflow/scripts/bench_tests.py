"""Rule bench_tests: the Chapter 6 step and rotation tests on the simulated bench."""

from humanjoint.bench import MotorBench, run_bench
from humanjoint.nmm import StiffnessLaw
from humanjoint.workflow.atomic import write_csv
from humanjoint.workflow.runner import logged

with logged(snakemake.log[0]) as log:
    cfg = snakemake.params.bench
    law = StiffnessLaw.load(snakemake.input.law)
    step, rotation, summary = run_bench(MotorBench(**cfg["motor"]), law, cfg["constant_k"], cfg["step_deg"],
                                        cfg["step_t_end"], cfg["speed"], cfg["amplitude"], cfg["rotation_t_end"])
    write_csv(step, snakemake.output.step)
    write_csv(rotation, snakemake.output.rotation)
    write_csv(summary, snakemake.output.summary)
    log.info("\n%s", summary.to_string(index=False))
