"""The validation figures draw every row, including failed and off-axis ones."""

from __future__ import annotations

import numpy as np
import pandas as pd

from humanjoint.figures.validation import fig_cross_subject, fig_mixed_effects

PNG = b"\x89PNG\r\n\x1a\n"


def test_cross_subject_figure_with_failed_and_very_negative_rows(tmp_path):
    rows = []
    for strategy, values in {"as_is": [-4.0, -3.0, np.nan], "refit_law": [0.4, 0.6, 0.5]}.items():
        for n, v in enumerate(values, start=1):
            rows.append({"model": "m", "subject": "A", "trial": n, "strategy": strategy, "improvement": v,
                         "status": "ok" if np.isfinite(v) else "diverged"})
    pd.DataFrame(rows).to_csv(tmp_path / "cross.csv", index=False)
    fig_cross_subject(tmp_path / "cross.csv", tmp_path / "cross.png", synthetic=True)
    assert (tmp_path / "cross.png").read_bytes()[:8] == PNG


def test_mixed_effects_figure_with_truth(tmp_path):
    table = pd.DataFrame({"term": ["1", "1", "D", "D"], "subject": ["A", "B", "A", "B"],
                          "coefficient": [1.5, 1.6, 0.0, 0.7], "stderr": [0.1, 0.1, 0.05, 0.05],
                          "verdict": ["general", "general", "subject-specific", "subject-specific"],
                          "true_coefficient": [1.5, 1.5, 0.0, 0.7],
                          "true_verdict": ["general", "general", "subject-specific", "subject-specific"]})
    table.to_csv(tmp_path / "mixed.csv", index=False)
    fig_mixed_effects(tmp_path / "mixed.csv", tmp_path / "mixed.png", synthetic=True)
    assert (tmp_path / "mixed.png").read_bytes()[:8] == PNG


def test_cross_subject_figure_when_every_trial_was_a_training_trial(tmp_path):
    from humanjoint.validation.cross import ROW_COLUMNS, write_cross_subject

    pd.DataFrame(columns=list(ROW_COLUMNS)).to_csv(tmp_path / "rows.csv", index=False)
    table = write_cross_subject([tmp_path / "rows.csv"], tmp_path / "cross.csv")
    assert table.empty and list(table.columns) == list(ROW_COLUMNS)
    fig_cross_subject(tmp_path / "cross.csv", tmp_path / "cross.png", synthetic=False)
    assert (tmp_path / "cross.png").read_bytes()[:8] == PNG
