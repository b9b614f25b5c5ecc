"""Synthetic cohort: ground truth -> raw trials. Never imported by the fitting stages."""

from .cohort import (
    SyntheticSubject,
    SynthSettings,
    generate_trial,
    truth_on_grid,
    write_subject,
    write_trial,
    write_truth,
)

__all__ = [
    "SynthSettings",
    "SyntheticSubject",
    "generate_trial",
    "truth_on_grid",
    "write_subject",
    "write_trial",
    "write_truth",
]
