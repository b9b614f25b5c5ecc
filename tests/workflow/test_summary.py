"""results/summary.md reports what the tables hold, synthetic and measured subjects apart."""

from __future__ import annotations

import json

import pandas as pd

from humanjoint.workflow.stages.summary import write_summary


def test_synthetic_and_measured_subjects_are_reported_apart(tmp_path):
    perf = pd.DataFrame({"subject": ["S1", "S1", "P1"], "trial": [1, 2, 1], "train": [True, False, False],
                         "improvement": [0.9, 0.7, 0.25], "status": "ok"})
    perf.to_csv(tmp_path / "perf.csv", index=False)
    (tmp_path / "fit.json").write_text(json.dumps({"terms": ["1", "theta"], "status": "ok"}))
    text = write_summary(tmp_path / "summary.md", synthetic=["S1"],
                         laws={"performance": {"m": tmp_path / "perf.csv"}, "fits": {"m": tmp_path / "fit.json"}})
    synthetic, measured = text.split("## Chapter 5 and validation: measured subjects")
    assert "| S1 | yes | 0.9 |" in synthetic and "P1" not in synthetic
    assert "| P1 | no | 0.25 |" in measured and "S1" not in measured
    assert (tmp_path / "summary.md").read_text() == text
