"""The reflex pathway decided per subject by held-out torque (humanjoint/paradigms/impedance/reflex_decision.py)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import REALDATA, position_trial

from humanjoint.paradigms.impedance.reflex_decision import decide_reflex, trial_folds
from humanjoint.synth.position import PositionTruth


def _subject(gain: float):
    truth = PositionTruth(reflex_gain=gain, angles_rad=(-0.1, 0.0, 0.1), hold_s=6.0, ramp_s=1.0)
    return [position_trial(truth, n)[0] for n in (1, 2)]


def test_folds_hold_out_every_sample_once_and_keep_a_gap():
    folds = trial_folds(2000, 0.005, n_folds=5, blocks_per_fold=4, gap_s=0.05)
    assert len(folds) == 5
    assert np.all(np.sum([test for _, test in folds], axis=0) == 1)
    for fit, test in folds:
        assert not (fit & test).any()
        edges = np.flatnonzero(np.diff(test.astype(int)))  # a held-out block's neighbours are not fitted
        for e in edges:
            assert not fit[max(0, e - 9):e + 11].any()


def test_a_subject_with_a_reflex_gets_the_pathway_at_its_delay_and_one_without_does_not():
    """Known answers: the synthetic ankle's reflex (gain 6 N m s/rad, delay 40 ms, time constant 50 ms)
    raises the held-out torque VAF far beyond its SE and is found at its delay; with gain 0 the pathway
    predicts no better and is left off."""
    with_reflex = decide_reflex(_subject(6.0))
    assert with_reflex.on and with_reflex.gain > 3 * with_reflex.gain_se > 0
    assert np.median(with_reflex.table.delay_s) == pytest.approx(0.04, abs=0.01)
    assert with_reflex.summary["reflex_decided"] == "on"
    without = decide_reflex(_subject(0.0))
    assert not without.on and without.gain <= without.gain_se
    assert set(without.table.columns) >= {"trial", "fold", "vaf_off", "vaf_on", "gain", "delay_s", "tau_s", "at_edge"}


@pytest.mark.skipif(not (REALDATA / "position" / "trial01.csv").exists(), reason="the real recordings are not here")
def test_the_stationary_real_ankle_trials_are_decided_and_their_pathway_mostly_inside_its_grid(tmp_path):
    """Measured (real data, not a known answer): the verdict and its evidence are finite; with the widened
    grid the delay and time constant lie inside it in most folds (the old grid's edges held them all)."""
    from humanjoint.io.trial import Trial
    from humanjoint.workflow.stages.ingest import ingest_trial

    trials = []
    for i in range(1, 6):
        out = tmp_path / f"trial{i:02d}.parquet"
        ingest_trial(REALDATA / "position" / f"trial{i:02d}.csv", out, "position", metadata={"subject": "RK1", "trial": i})
        trials.append(Trial.load(out))
    decision = decide_reflex(trials)
    print(decision.summary, decision.table.groupby("trial")[["vaf_off", "vaf_on", "delay_s", "tau_s"]].mean())
    assert np.isfinite(decision.gain) and np.isfinite(decision.gain_se)
    assert decision.table.at_edge.mean() < 0.5
