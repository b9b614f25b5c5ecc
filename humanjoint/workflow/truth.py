"""Reading the synthetic cohort's ground truth: only the recovery reports and their figures do."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd


def truth_trial(truth_dir, task: str, trial: int) -> pd.DataFrame:
    """A synthetic trial's ground truth on the analysis grid (``{truth_dir}/truth/{task}/trial{NN}.parquet``)."""
    return pd.read_parquet(Path(truth_dir) / "truth" / task / f"trial{int(trial):02d}.parquet")


def truth_subject(truth_dir) -> dict:
    """A synthetic subject's ground truth (``{truth_dir}/truth/subject.json``): constants, hidden law, settings."""
    return json.loads((Path(truth_dir) / "truth" / "subject.json").read_text())
