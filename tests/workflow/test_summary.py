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


def test_the_recovery_targets_are_counted_per_paradigm(tmp_path):
    table = pd.DataFrame({"paradigm": ["disturbance", "position", "position"], "subject": ["S1", "A1", "A3"],
                          "trial": [1, 1, 1], "corr": [0.99, 0.97, 0.5], "rms_over_sd": [0.1, 0.2, 0.9],
                          "coverage": [0.95, 0.5, 0.93], "corr_met": [True, True, False],
                          "rms_met": [True, True, False], "coverage_met": [True, False, True],
                          "all_met": [True, False, False]})
    table.to_csv(tmp_path / "targets.csv", index=False)
    text = write_summary(tmp_path / "summary.md", synthetic=["S1", "A1", "A3"], targets_csv=tmp_path / "targets.csv")
    assert "Recovery targets" in text
    # paradigm, trials, corr_met, rms_met, coverage_met, all_met, then the medians
    assert "| disturbance | 1 | 1 | 1 | 1 | 1 |" in text and "| position | 2 | 1 | 1 | 1 | 0 |" in text
