"""Helpers to read back what a figure draws."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pytest


def legend_labels(ax) -> list[str]:
    legend = ax.get_legend()
    return [t.get_text() for t in legend.get_texts()] if legend is not None else []


def line_by_label(ax, fragment: str):
    """The one line whose legend label contains ``fragment``."""
    found = [line for line in ax.get_lines() if fragment in str(line.get_label())]
    assert len(found) == 1, [line.get_label() for line in ax.get_lines()]
    return found[0]


def data_lines(ax):
    """Lines that plot data (not the horizontal/vertical reference lines of axhline/axvline)."""
    return [line for line in ax.get_lines() if np.size(line.get_xdata()) > 2]


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")
