"""Rule results_summary: results/summary.md, the build's measured numbers on one page."""

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.summary import write_summary

with logged(snakemake.log[0]):
    i, p = snakemake.input, snakemake.params
    models = p.models
    write_summary(
        snakemake.output[0], synthetic=p.synthetic,
        profiles={"summary": i.profile_summary, **({"recovery": i.profile_recovery} if "profile_recovery" in i.keys() else {})}
        if "profile_summary" in i.keys() else None,
        laws={"performance": dict(zip(models, i.performance)), "fits": dict(zip(models, i.fits)),
              "recovery": dict(zip(p.recovered, i.get("recovery", [])))} if models else None,
        validation={"cross": i.cross, **({"mixed": i.mixed, "mixed_margins": i.mixed_margins} if "mixed" in i.keys() else {})} if "cross" in i.keys() else None,
        bench_csv=i.bench if "bench" in i.keys() else None,
        targets_csv=i.get("recovery_targets"),
        position={"table": i.position_table, "background": i.position_background,
                  "noise_scaling": i.get("position_noise_scaling"),
                  "recovery": i.get("position_recovery"), "law_recovery": i.get("position_law_recovery", []),
                  "performance": i.get("position_performance", []), "fits": i.get("position_fits", []),
                  "validation": i.get("position_validation", [])} if "position_table" in i.keys() else None,
    )
