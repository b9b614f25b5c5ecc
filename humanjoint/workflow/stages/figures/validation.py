"""The validation figures from the workflow's files."""

from __future__ import annotations

import pandas as pd

from ....figures import validation
from ...atomic import write_figure


def validation_figure(kind: str, csv_path, out_png, synthetic: bool) -> None:
    """The cross-subject (``kind`` ``cross``) or mixed-model (``mixed``) figure from its table."""
    draw = validation.fig_cross_subject if kind == "cross" else validation.fig_mixed_effects
    write_figure(draw(pd.read_csv(csv_path), synthetic), out_png)

