"""The recovery targets: one definition for both paradigms, checked on estimates whose scores are known."""

from __future__ import annotations

import logging

import numpy as np
import pandas as pd
import pytest

from humanjoint.profiles.targets import TARGET_COLUMNS, Targets, target_counts, target_row, target_table

T = np.arange(0.0, 10.0, 0.02)
K_TRUE = 50.0 + 20.0 * np.sin(2 * np.pi * 0.3 * T)
TRUTH = pd.DataFrame({"t": T, "k": K_TRUE})
META = {"subject": "X1", "trial": 1, "method": "full", "status": "ok"}


def profile(k, lo, hi) -> pd.DataFrame:
    return pd.DataFrame({"t": T, "k": k, "k_lo": lo, "k_hi": hi, "theta_data": np.zeros_like(T)})


def test_a_perfect_estimate_scores_corr_1_rms_0_coverage_1():
    row = target_row("position", profile(K_TRUE, K_TRUE - 1, K_TRUE + 1), META, TRUTH, Targets())
    assert row["corr"] == pytest.approx(1.0) and row["rms_over_sd"] == pytest.approx(0.0, abs=1e-12)
    assert row["coverage"] == 1.0
    assert row["n"] == int((T >= 1.0 - 1e-9).sum())  # every sample after the first second, whatever theta is
    # a band that holds the truth everywhere is too wide for the 0.90-0.98 target
    assert row["corr_met"] and row["rms_met"] and not row["coverage_met"] and not row["all_met"]


def test_an_offset_and_a_band_that_misses_give_the_known_scores():
    sd = np.std(K_TRUE[T >= 1.0 - 1e-9])
    offset = 0.2 * sd
    row = target_row("disturbance", profile(K_TRUE + offset, K_TRUE + 0.5 * offset, K_TRUE + 2 * offset), META, TRUTH,
                     Targets())
    assert row["corr"] == pytest.approx(1.0)
    assert row["rms_over_sd"] == pytest.approx(0.2, rel=1e-9)
    assert row["coverage"] == 0.0 and not row["coverage_met"] and row["rms_met"]


def test_coverage_is_the_share_of_samples_inside_the_band():
    inside = (np.arange(T.size) % 20) != 0  # 19 of every 20 samples: 0.95
    half = np.where(inside, 1.0, -1.0)  # outside: an empty band below the truth
    lo, hi = K_TRUE - np.abs(half) + (half < 0) * 3, K_TRUE + half
    row = target_row("position", profile(K_TRUE, lo, hi), META, TRUTH, Targets())
    late = T >= 1.0 - 1e-9
    assert row["coverage"] == pytest.approx(inside[late].mean()) and 0.94 < row["coverage"] < 0.96
    assert row["all_met"]


def test_a_scaled_estimate_is_correlated_but_not_accurate():
    row = target_row("position", profile(2.0 * K_TRUE, K_TRUE, 3 * K_TRUE), META, TRUTH, Targets())
    late = K_TRUE[T >= 1.0 - 1e-9]
    assert row["corr"] == pytest.approx(1.0)
    assert row["rms_over_sd"] == pytest.approx(np.sqrt(np.mean(late ** 2)) / np.std(late))
    assert row["corr_met"] and not row["rms_met"]


def test_a_failed_fit_or_no_band_meets_no_target():
    failed = target_row("position", profile(K_TRUE, K_TRUE - 1, K_TRUE + 1), {**META, "status": "failed"}, TRUTH,
                        Targets())
    assert np.isnan(failed["corr"]) and not (failed["corr_met"] or failed["rms_met"] or failed["all_met"])
    nan = np.full(T.size, np.nan)
    no_band = target_row("position", profile(K_TRUE, nan, nan), META, TRUTH, Targets())
    assert no_band["corr_met"] and np.isnan(no_band["coverage"]) and not no_band["coverage_met"]


def test_targets_come_from_config_and_bad_bounds_are_refused():
    targets = Targets.from_config({"method": "full", "corr_min": 0.9, "coverage": [0.8, 0.99]}, skip_s=2.0)
    assert targets.coverage == (0.8, 0.99) and targets.skip_s == 2.0
    assert targets.judge(0.91, 0.3, 0.85) == {"corr_met": True, "rms_met": False, "coverage_met": True,
                                              "all_met": False}
    with pytest.raises(ValueError, match=r"coverage must be \[lo, hi\]"):
        Targets(coverage=(0.98, 0.9))


def test_a_truth_without_k_is_named():
    with pytest.raises(ValueError, match=r"X1 position trial 1: the ground truth has no column k"):
        target_row("position", profile(K_TRUE, K_TRUE, K_TRUE), META, TRUTH.rename(columns={"k": "K"}), Targets())


def test_the_table_and_its_counts():
    good = target_row("position", profile(K_TRUE, K_TRUE - 1, K_TRUE + 1), META, TRUTH, Targets())
    other = target_row("disturbance", profile(2 * K_TRUE, K_TRUE, 3 * K_TRUE), {**META, "subject": "S1"}, TRUTH,
                       Targets())
    table = target_table([good, other])
    assert list(table.columns) == list(TARGET_COLUMNS) and list(table.paradigm) == ["disturbance", "position"]
    counts = target_counts(table).set_index("paradigm")
    assert counts.loc["position", "corr_met"] == 1 and counts.loc["disturbance", "rms_met"] == 0


def test_the_stage_scores_both_paradigms_from_files(tmp_path):
    from humanjoint.workflow.atomic import write_table as save_table_like
    from humanjoint.workflow.stages.targets import write_recovery_targets

    files = {}
    for paradigm, subject in (("disturbance", "S1"), ("position", "A3")):
        truth_dir = tmp_path / "synthetic" / subject
        (truth_dir / "truth" / paradigm).mkdir(parents=True)
        TRUTH.to_parquet(truth_dir / "truth" / paradigm / "trial01.parquet")
        path = tmp_path / f"{subject}.full.parquet"
        save_table_like(profile(K_TRUE, K_TRUE - 1, K_TRUE + 1), path, {**META, "subject": subject})
        files[paradigm] = [str(path)]
    truth = {s: str(tmp_path / "synthetic" / s) for s in ("S1", "A3")}
    table = write_recovery_targets(files, truth, Targets(), tmp_path / "t.csv", tmp_path / "t.md",
                                   logging.getLogger("t"))
    assert list(table.subject) == ["S1", "A3"] and table["corr"].tolist() == pytest.approx([1.0, 1.0])
    assert "corr >= 0.95" in (tmp_path / "t.md").read_text()
    with pytest.raises(ValueError, match="a interval profile; the recovery targets score full"):
        save_table_like(profile(K_TRUE, K_TRUE, K_TRUE), tmp_path / "i.parquet", {**META, "method": "interval"})
        write_recovery_targets({"position": [str(tmp_path / "i.parquet")]}, {"X1": truth["A3"]}, Targets(),
                               tmp_path / "u.csv", tmp_path / "u.md")
