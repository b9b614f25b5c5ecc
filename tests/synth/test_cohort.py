"""The synthetic cohort: reproducible, in the raw format, and faithful to its ground truth."""

from __future__ import annotations

import numpy as np
import pytest

from humanjoint.io import read_raw_trial, to_analysis_grid
from humanjoint.synth import SyntheticSubject, SynthSettings, generate_trial, truth_on_grid
from humanjoint.workflow.stages.synth import write_subject

ENTRY = {
    "height_m": 1.76,
    "mass_kg": 72,
    "synthetic": {
        "trials": {"step": 1, "disturbance": 2},
        "nmm": {"K0": 1.5},
        "law": {"1": 1.5, "theta": 3.0, "omega": 0.3, "D": 0.8, "D*dD*theta": 1.0, "D*dD*omega": 0.2},
    },
}


@pytest.fixture(scope="module")
def subject():
    return SyntheticSubject.from_config("T2", ENTRY)


def test_trials_are_reproducible_and_distinct(subject):
    settings = SynthSettings()
    a, ta = generate_trial(subject, "disturbance", 1, settings)
    b, _ = generate_trial(subject, "disturbance", 1, settings)
    c, tc = generate_trial(subject, "disturbance", 2, settings)
    assert a.equals(b)
    assert not np.allclose(ta.D, tc.D)  # new multisine phases each trial
    assert np.max(np.abs(ta.D)) == pytest.approx(settings.disturbance_peak_nm)


def test_raw_files_follow_the_contract(subject, tmp_path):
    write_subject(subject, SynthSettings(), tmp_path)
    raw = read_raw_trial(tmp_path / "raw" / "disturbance" / "trial01.csv", "disturbance")
    assert raw.rate_hz == pytest.approx(1000.0)
    assert raw.duration_s == pytest.approx(20.0)
    step = 2 * np.pi / 4096
    np.testing.assert_allclose(np.round(raw.theta_rad / step) * step, raw.theta_rad, atol=1e-8)
    assert (tmp_path / "truth" / "subject.json").exists()
    assert (tmp_path / "truth" / "step" / "trial01.parquet").exists()


def test_degree_files(tmp_path):
    entry = {**ENTRY, "synthetic": {**ENTRY["synthetic"], "angle_unit": "deg", "trials": {"step": 1}}}
    raw, truth = generate_trial(SyntheticSubject.from_config("T3", entry), "step", 1, SynthSettings())
    assert {"theta_deg", "target_deg"} <= set(raw.columns)
    assert np.max(np.abs(raw.target_deg)) >= 10.0  # a 10-30 degree step


def test_ingested_trial_matches_ground_truth(subject, tmp_path):
    write_subject(subject, SynthSettings(), tmp_path)
    raw = read_raw_trial(tmp_path / "raw" / "disturbance" / "trial02.csv", "disturbance")
    grid = to_analysis_grid(raw)
    _, truth = generate_trial(subject, "disturbance", 2, SynthSettings())
    g = truth_on_grid(truth)
    assert len(grid) == len(g) == 1000
    inner = slice(25, -25)  # filter edge effects
    assert np.sqrt(np.mean((grid.theta - g.theta)[inner] ** 2)) < 2e-3  # sensor noise + quantization only
    np.testing.assert_allclose(grid.D[inner], g.D[inner], atol=0.01)
    np.testing.assert_allclose(grid.dD[inner], g.dD[inner], atol=0.05 * np.abs(g.dD).max())


def test_hidden_law_drives_the_true_stiffness(subject):
    """k_law in the truth is the hidden law evaluated on the subject's own signals 20 ms earlier."""
    _, truth = generate_trial(subject, "disturbance", 1, SynthSettings())
    h = 0.001
    alpha = np.gradient(np.gradient(truth.theta, h), h)
    omega = np.gradient(truth.theta, h)
    z = np.column_stack([truth.theta, omega, alpha, truth.D, truth.dD, truth.ddD, -truth.theta])
    delay = 20
    predicted = subject.law(z[:-delay])
    np.testing.assert_allclose(truth.k_law[delay:][100:], predicted[100:], atol=0.05)


def test_a_diverging_ground_truth_is_refused():
    entry = {**ENTRY, "synthetic": {**ENTRY["synthetic"], "law": {"1": -40.0}}}
    with pytest.raises(RuntimeError, match="diverged"):
        generate_trial(SyntheticSubject.from_config("T4", entry), "disturbance", 1, SynthSettings())
