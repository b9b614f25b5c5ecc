"""Synthetic cohort: ground truth -> raw trials. Never imported by the fitting stages."""

from .cohort import TASKS, SyntheticSubject, SynthSettings, generate_trial, truth_on_grid, truth_record

__all__ = ["TASKS", "SynthSettings", "SyntheticSubject", "generate_trial", "truth_on_grid", "truth_record"]
