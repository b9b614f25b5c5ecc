"""Figures 3.1-3.3 from the workflow's files."""

from __future__ import annotations

from collections.abc import Mapping

import pandas as pd

from ....figures import ch3
from ....io.trial import Trial
from ....nmm import NMMParams
from ...atomic import write_figure


def fig3_sweeps(sweep_csv, trial_path, nmm_json, out_pngs: Mapping[str, object]) -> None:
    """Figs 3.1-3.3 from a sweep table, its trial (subject, number, synthetic flag) and the subject's constants."""
    trial = Trial.load(trial_path)
    figures = ch3.sweep_figures(pd.read_csv(sweep_csv), NMMParams.load(nmm_json), list(out_pngs),
                                synthetic=trial.synthetic, subject=trial.subject, trial=trial.number)
    for name, fig in figures.items():
        write_figure(fig, out_pngs[name])
