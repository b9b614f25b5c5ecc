"""The synthetic position generator's written stiffness stories: a cycle, a contraction ramp, a late reflex."""

from __future__ import annotations

import numpy as np
import pytest

from humanjoint.synth.position import PositionTruth, generate_position_trial, position_truth_on_grid

CYCLE = {"shape": "cycle", "k_low": 8.0, "k_high": 96.0, "cycle_s": 1.5}
RAMP = {"shape": "ramp", "k0": 25.0, "gain": 7.0, "T0_nm": [0.0, 12.0]}
QUIET = {"reflex_gain": 0.0, "theta_sd_rad": 0.0, "torque_sd_nm": 0.0}


def test_a_cycle_repeats_k_twelvefold_every_period_at_one_angle():
    truth = PositionTruth(stiffness=CYCLE, angles_rad=(0.05,), length_s=6.0, **QUIET)
    raw, ground, own = generate_position_trial("A9", truth, 1, 7)
    assert len(raw) == 6000 and np.all(raw.target_rad == 0.05)
    k = ground.k.to_numpy()
    assert k.min() == pytest.approx(8.0) and k.max() == pytest.approx(96.0, rel=1e-5)
    # k at t and t + 1.5 s agree; the peak is mid-cycle (0.75 s)
    assert np.allclose(k[:1500], k[1500:3000])
    assert ground.t[np.argmax(k[:1500])] == pytest.approx(0.75, abs=1e-3)
    assert np.ptp(ground.T0) == 0.0 and own["T0"] == pytest.approx(float(ground.T0[0]))


def test_a_ramp_raises_T0_over_the_trial_and_k_with_it():
    truth = PositionTruth(stiffness=RAMP, angles_rad=(0.05,), length_s=10.0, **QUIET)
    _, ground, own = generate_position_trial("A9", truth, 1, 7)
    T0 = ground.T0.to_numpy()
    assert T0[0] == pytest.approx(0.0) and T0[-1] == pytest.approx(12.0, abs=1e-5)
    assert np.all(np.diff(T0) >= 0)
    assert np.allclose(ground.k, 25.0 + 7.0 * T0)
    assert own["T0"] == pytest.approx(6.0, abs=1e-2)  # a raised cosine's mean is its midpoint
    # noise-free: the recorded torque is the written model, T0(t) included
    i = 5000
    assert ground.intrinsic[i] == pytest.approx(
        truth.inertia * np.gradient(np.gradient(ground.theta, 1e-3, edge_order=2), 1e-3, edge_order=2)[i]
        + truth.damping * np.gradient(ground.theta, 1e-3, edge_order=2)[i]
        + ground.k[i] * (ground.theta[i] - 0.05) + T0[i])


def test_the_angle_shapes_keep_k_a_function_of_the_angle_and_T0_constant():
    """An A1-like subject: k follows θ_op, T0 is one draw per trial."""
    truth = PositionTruth(hold_s=1.0, ramp_s=0.5)
    _, ground, own = generate_position_trial("A1", truth, 1, 20140501)
    assert np.allclose(ground.k, 90.0 * np.exp(4.0 * ground.theta_op))
    assert np.ptp(ground.T0) == 0.0 and 1.0 <= own["T0"] <= 10.0
    assert truth.angle_law and not PositionTruth(stiffness=CYCLE, angles_rad=(0.0,)).angle_law


def test_a_late_reflex_adds_torque_after_its_delay_only():
    truth = PositionTruth(reflex_gain=15.0, reflex_delay_s=0.06, theta_sd_rad=0.0, torque_sd_nm=0.0,
                          hold_s=1.0, ramp_s=0.5)
    _, ground, _ = generate_position_trial("A9", truth, 1, 3)
    assert np.all(ground.reflex[:60] == 0.0) and ground.reflex.max() > 0.05
    assert np.allclose(ground.torque, ground.intrinsic + ground.reflex)


def test_the_truth_on_the_grid_keeps_k_and_T0():
    truth = PositionTruth(stiffness=RAMP, angles_rad=(0.0,), length_s=2.0, **QUIET)
    _, ground, _ = generate_position_trial("A9", truth, 1, 7)
    grid = position_truth_on_grid(ground, 0.005)
    assert len(grid) == 400 and {"k", "T0"} <= set(grid.columns)
    assert grid.k[100] == pytest.approx(ground.k[500])


@pytest.mark.parametrize(("changes", "message"), [
    ({"stiffness": {"shape": "cycle", "k_low": 8.0, "k_high": 96.0}}, r"needs k_low, k_high, cycle_s; missing cycle_s"),
    ({"stiffness": CYCLE}, r"holds one operating angle; angles_rad has 5"),
    ({"stiffness": {**CYCLE, "k_low": 100.0}, "angles_rad": (0.0,)}, r"0 < k_low <= k_high"),
    ({"stiffness": {**RAMP, "gain": -10.0}, "angles_rad": (0.0,)}, r"k = k0 \+ gain T0 is not positive"),
    ({"stiffness": {**RAMP, "T0_nm": [1.0]}, "angles_rad": (0.0,)}, r"T0_nm must be \[start, end\]"),
    ({"length_s": -1.0}, r"length_s must be a positive"),
])
def test_a_bad_written_truth_is_refused_by_name(changes, message):
    with pytest.raises(ValueError, match=message):
        PositionTruth(**changes)


def test_a_time_varying_truth_has_no_curve_over_the_angle():
    with pytest.raises(ValueError, match="not a function of the operating angle"):
        PositionTruth(stiffness=RAMP, angles_rad=(0.0,)).k(np.zeros(3))
