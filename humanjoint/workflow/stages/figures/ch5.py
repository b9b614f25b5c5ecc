"""Figures 5.2-5.6 from the workflow's files."""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence

import pandas as pd

from ....figures import ch5
from ....io.trial import Trial
from ....nmm import NMMParams, StiffnessLaw
from ....nmm.params import K_MAX, K_MIN
from ...atomic import write_figure


def law_figure(trial_paths: Sequence, nmm: Mapping, constant: Mapping, law_path, out_png, title: str,
               law_label: str = "predictive law", columns: int = 1, subject_nmm: bool = False,
               log: logging.Logger | None = None) -> list[dict]:
    """Figs 5.2-5.6: a model's law on trials (``nmm``, ``constant``: subject -> its files)."""
    law = StiffnessLaw.load(law_path, k_min=K_MIN, k_max=K_MAX)
    fig, scores = ch5.law_response_figure([Trial.load(p) for p in trial_paths],
                                          {s: NMMParams.load(p) for s, p in nmm.items()},
                                          {s: pd.read_csv(p) for s, p in constant.items()}, law, title,
                                          law_label=law_label, columns=columns, subject_nmm=subject_nmm)
    write_figure(fig, out_png)
    if log is not None:
        log.info("panels: %s", scores)
    return scores
