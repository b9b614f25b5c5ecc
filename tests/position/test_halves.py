"""The halves validation of an imposed-position law (humanjoint/validation/position.py: ``halves``,
``halves_quadratic``): trained on the first half of a ramp-and-hold trial, scored on the second."""

from __future__ import annotations

import numpy as np
from conftest import position_trial

from humanjoint.laws.library import Library
from humanjoint.laws.samples import SampleRule
from humanjoint.paradigms.impedance.constants import fit_constants
from humanjoint.paradigms.impedance.law import POSITION_SIGNAL_SET, PositionLaw, PositionTraining
from humanjoint.synth.position import PositionTruth
from humanjoint.validation.position import PositionFold, halves, halves_of, halves_quadratic

#: a sweep up and down the five angles (each half visits every one), the stiffness a cubic of the angle (36 ->
#: 244 N m/rad) that no quadratic holds, no reflex: the default cohort's A6, shorter
SWEEP = PositionTruth(stiffness={"shape": "polynomial", "coefficients": [80.0, 200.0, 1500.0, 8000.0]},
                      reflex_gain=0.0, angles_rad=(-0.2, -0.1, 0.0, 0.1, 0.2, 0.2, 0.1, 0.0, -0.1, -0.2),
                      angle_order="as_given", hold_s=1.5, ramp_s=0.5)
SETTINGS = {"library": Library(over=POSITION_SIGNAL_SET, max_degree=3),
            "samples": SampleRule("all", skip_s=0.5, stride_s=0.02),
            "decide_signals": [["theta_op"], ["theta_op", "T0"]]}


def _fold(truth: PositionTruth, is_train: bool = True) -> PositionFold:
    trial, _, _ = position_trial(truth, 1, seed=5)
    item = PositionTraining(trial, None, fit_constants([trial]).values[0]["T0"])
    profiled = PositionTraining(trial, truth.k(trial.target), item.T0)  # the true k(t) as its profile
    law = PositionLaw(("1",), (100.0,), 0.0, 1000.0)
    return PositionFold(law, 0.9, 0.017, item, is_train, (), SETTINGS, profiled if is_train else None)


def test_a_sweeps_halves_each_visit_every_angle_and_only_training_ramp_and_hold_trials_are_cut():
    fold = _fold(SWEEP)
    first, second = halves_of(fold)
    assert first.trial.n + second.trial.n == fold.item.trial.n and abs(first.trial.n - second.trial.n) <= 1  # all in range
    assert first.k is not None and first.k.size == first.trial.n  # the first half trains with its profile
    for part in (first, second):
        assert np.isclose(part.trial.target.min(), -0.2) and np.isclose(part.trial.target.max(), 0.2)
    assert halves_of(_fold(SWEEP, is_train=False)) is None and halves(_fold(SWEEP, is_train=False)) is None
    one_angle = PositionTruth(stiffness={"shape": "polynomial", "coefficients": [80.0]}, reflex_gain=0.0,
                              angles_rad=(0.05,), length_s=6.0)
    assert halves_of(_fold(one_angle)) is None  # one operating angle: no ramp-and-hold trial to cut
    # angles visited once, in order: the second half lies outside the first half's range and is not scored
    upward = PositionTruth(stiffness=SWEEP.stiffness, reflex_gain=0.0, angles_rad=(-0.2, -0.1, 0.0, 0.1, 0.2),
                           angle_order="as_given", hold_s=1.5, ramp_s=0.5)
    assert halves_of(_fold(upward)) is None


def test_the_law_from_the_first_half_beats_a_quadratic_on_the_second_where_the_stiffness_is_a_cubic():
    """Known answer: the law method on the first half finds the cubic (θ_op³ among its terms) and predicts the
    second half's torque better than the quadratic k(θ_op) fitted by least squares on the first half."""
    fold = _fold(SWEEP)
    law, quadratic = halves(fold), halves_quadratic(fold)
    assert law["status"] == "ok" and quadratic["status"] == "ok" and not law["train"]
    assert "theta_op^3" in law["terms"].split() and quadratic["terms"] == "1 theta_op theta_op^2"
    assert law["improvement"] > quadratic["improvement"] + 0.02
    assert law["improvement"] > 0.9
