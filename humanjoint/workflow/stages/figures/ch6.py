"""Figures 6.4 and 6.5 from the workflow's files."""

from __future__ import annotations

import pandas as pd

from ....figures import ch6
from ...atomic import write_figure


def bench_figure(kind: str, csv_path, out_png, constant_k: float, law_model: str) -> None:
    """Fig. 6.4 (``kind`` ``step``) or 6.5 (``rotation``) from the bench's table."""
    draw = ch6.fig6_4 if kind == "step" else ch6.fig6_5
    write_figure(draw(pd.read_csv(csv_path), constant_k, law_model), out_png)
