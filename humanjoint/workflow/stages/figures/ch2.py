"""Figures 2.5-2.7 from the workflow's files."""

from __future__ import annotations

from collections.abc import Sequence

import pandas as pd

from ....figures import ch2
from ....io.trial import Trial
from ....nmm import NMMParams
from ...atomic import write_figure


def fig2_5(trial_paths: Sequence, nmm_json, out_png) -> None:
    """Fig. 2.5 from a subject's step-trial Parquet files and ``{subject}_nmm.json``."""
    trials = [t for t in map(Trial.load, trial_paths) if t.task == "step"]
    write_figure(ch2.fig2_5(trials, NMMParams.load(nmm_json)), out_png)


def fig2_6(trial_path, nmm_json, fits_csv, out_png) -> None:
    """Fig. 2.6 from a disturbance trial, its subject's constants and ``{subject}.csv``."""
    trial = Trial.load(trial_path)
    fits = pd.read_csv(fits_csv)
    row = fits[(fits.task == trial.task) & (fits.trial == trial.number)]
    if len(row) != 1:
        raise ValueError(f"{fits_csv}: expected one row for {trial.task} trial {trial.number:02d}, found {len(row)}")
    write_figure(ch2.fig2_6(trial, NMMParams.load(nmm_json), row.iloc[0]), out_png)


def fig2_7(trial_path, out_png) -> None:
    """Fig. 2.7 from a disturbance trial."""
    write_figure(ch2.fig2_7(Trial.load(trial_path)), out_png)
