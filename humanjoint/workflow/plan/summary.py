"""The :class:`~humanjoint.workflow.plan.Plan` methods of one stage: the build's measured numbers on one page (summary.smk)."""

from __future__ import annotations

from .paths import PATHS


class SummaryPlan:
    """The build's measured numbers on one page (summary.smk). Mixed into :class:`~humanjoint.workflow.plan.Plan`, whose ``__init__`` sets the attributes read here."""

    # ---- the build's measured numbers on one page (summary.smk) ------------------

    def summary_inputs(self, wildcards) -> dict:
        """The result tables ``results/summary.md`` reads, those this config builds."""
        files = {}
        if self.disturbance_refs():
            files["profile_summary"] = "results/profiles/summary.csv"
            if self.synthetic_disturbance_refs():
                files["profile_recovery"] = "results/profiles/recovery.csv"
        if self.nmm_models:
            files["performance"] = [self.model_file(m, "performance.csv") for m in self.nmm_models]
            files["fits"] = [self.model_file(m, "fit.json") for m in self.nmm_models]
            files["recovery"] = [self.model_file(m, "recovery.csv") for m in self.recovery_models]
        validation = self.validation_outputs()
        if "results/validation/cross_subject.csv" in validation:
            files["cross"] = "results/validation/cross_subject.csv"
            if "results/validation/mixed_effects.csv" in validation:
                files["mixed"] = "results/validation/mixed_effects.csv"
                files["mixed_margins"] = "results/validation/mixed_relevance.csv"
        if self.recovery_targets_outputs():
            files["recovery_targets"] = self.recovery_targets_outputs()[0]
        if self.bench_outputs():
            files["bench"] = "results/bench/summary.csv"
            files["bench_robot"] = [f for f in self.bench_outputs() if f != files["bench"]]  # read beside it
        if self.position_subjects():
            files["profile_summary"] = "results/profiles/summary.csv"
            files["position_table"] = PATHS["table"].format(name="position_trials.csv")
            files["position_background"] = PATHS["table"].format(name="position_background.csv")
            files["position_noise_scaling"] = PATHS["table"].format(name="position_noise_scaling.csv")
            if self.synthetic_position_refs():
                files["position_recovery"] = "results/profiles/position_recovery.csv"
            files["position_performance"] = [self.model_file(m, "performance.csv") for m in self.position_models]
            files["position_fits"] = [self.model_file(m, "fit.json") for m in self.position_models]
            files["position_law_recovery"] = [self.model_file(m, "recovery.csv") for m in self.position_recovery_models()]
            files["position_validation"] = self.position_validation_outputs()
        return files

