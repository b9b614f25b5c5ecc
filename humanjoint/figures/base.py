"""Shared look of the figures and the synthetic-data label.

Every figure function returns its :class:`matplotlib.figure.Figure`; the
workflow writes it (:func:`humanjoint.workflow.atomic.write_figure`).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")  # figures are files; no display on the build machines

import matplotlib.pyplot as plt  # noqa: E402

DPI = 150
COLORS = {"data": "0.15", "nmm": "tab:blue", "law": "tab:red", "truth": "tab:green", "other": "tab:orange"}


def new_figure(width: float = 6.4, height: float = 4.0, **kwargs):
    """A figure and axes with the project's style."""
    fig, ax = plt.subplots(figsize=(width, height), constrained_layout=True, **kwargs)
    return fig, ax


def data_label(synthetic: bool) -> str:
    """How the data are named in titles and legends."""
    return "synthetic data" if synthetic else "data"


def mark_synthetic(fig, synthetic: bool) -> None:
    """Stamp a figure made from synthetic data, so that no copy of it can be mistaken."""
    if synthetic:
        engine = fig.get_layout_engine()
        if engine is not None and hasattr(engine, "set") and "rect" in engine.get():
            engine.set(rect=(0, 0.03, 1, 0.97))  # keep a strip below the axes for the stamp
        fig.text(0.995, 0.005, "SYNTHETIC DATA (generated from a written ground truth)",
                 ha="right", va="bottom", fontsize=7, color="0.4")

