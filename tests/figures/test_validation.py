"""The validation figures draw every row, including failed and off-axis ones."""

from __future__ import annotations

import numpy as np
import pandas as pd

from humanjoint.figures.validation import fig_cross_subject, fig_mixed_effects
from humanjoint.validation.cross import ROW_COLUMNS


def _points(ax) -> np.ndarray:
    return np.vstack([c.get_offsets() for c in ax.collections if len(c.get_offsets())])


def test_cross_subject_figure_with_failed_and_very_negative_rows():
    rows = []
    for strategy, values in {"as_is": [-4.0, -3.0, np.nan], "refit_law": [0.4, 0.6, 0.5]}.items():
        for n, v in enumerate(values, start=1):
            rows.append({"model": "m", "subject": "A", "trial": n, "strategy": strategy, "improvement": v,
                         "status": "ok" if np.isfinite(v) else "diverged"})
    ax = fig_cross_subject(pd.DataFrame(rows), synthetic=True).axes[0]
    low = ax.get_ylim()[0]
    assert low == -1.5  # the axis stops at -1.5; the two as_is points below it are marked on its edge
    texts = [t.get_text() for t in ax.texts]
    assert any("2 below" in t and "median -3.50" in t for t in texts), texts
    assert any("1 failed" in t for t in texts), texts
    inside = _points(ax)
    assert sorted(inside[inside[:, 1] > 0, 1]) == [0.4, 0.5, 0.6]


def test_mixed_effects_figure_with_truth():
    table = pd.DataFrame({"term": ["1", "1", "D", "D"], "subject": ["A", "B", "A", "B"],
                          "coefficient": [1.5, 1.6, 0.0, 0.7], "stderr": [0.1, 0.1, 0.05, 0.05],
                          "verdict": ["general", "general", "subject-specific", "subject-specific"],
                          "true_coefficient": [1.5, 1.5, 0.0, 0.7],
                          "true_verdict": ["general", "general", "subject-specific", "subject-specific"]})
    ax = fig_mixed_effects(table, synthetic=True).axes[0]
    ticks = [t.get_text() for t in ax.get_xticklabels()]
    assert ticks == ["1\ngeneral", "D\nsubject-specific"]
    lines = [line for line in ax.get_lines() if line.get_marker() == "o"]
    assert len(lines) == 2  # one errorbar series per subject
    np.testing.assert_allclose(np.asarray(lines[1].get_ydata(), dtype=float), [1.6 / 1.6, 0.7 / 0.7])  # scaled by each term's largest


def test_cross_subject_figure_when_every_trial_was_a_training_trial():
    ax = fig_cross_subject(pd.DataFrame(columns=list(ROW_COLUMNS)), synthetic=False).axes[0]
    assert any("no disturbance trial" in t.get_text() for t in ax.texts)
