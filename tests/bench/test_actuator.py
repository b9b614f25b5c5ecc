"""The bench with a variable-stiffness actuator: range, rate limit, sign switch, blend; closed-form answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from humanjoint.bench import MotorBench, step_test
from humanjoint.bench.actuator import Actuator, run_test, simulate_vsa
from humanjoint.bench.studies import metrics
from humanjoint.nmm import StiffnessLaw

SETTINGS = {"step_deg": 20.0, "step_t_end": 6.0, "speed": 0.2, "amplitude": 0.4, "rotation_t_end": 10.0}
VSA = Actuator(k_min=1.0, k_max=100.0, rate=200.0)


def test_ideal_mode_is_the_chapter6_bench_step_for_step():
    law = StiffnessLaw.from_dict({"1": 1.7, "theta": 2.2, "omega": 0.3})
    a = step_test(MotorBench(), law=law, t_end=2.0)
    b = run_test(MotorBench(), "step", {**SETTINGS, "step_t_end": 2.0}, law=law)
    np.testing.assert_array_equal(a.theta, b.theta)
    np.testing.assert_array_equal(a.k, b.k)


@pytest.mark.parametrize(("k_cmd", "mode", "k_on_arm"), [(0.3, "clip", 1.0), (-2.0, "clip", 1.0),
                                                          (-2.0, "sign", -2.0), (-0.3, "sign", -1.0),
                                                          (250.0, "clip", 100.0)])
def test_the_arm_settles_where_the_actuator_stiffness_puts_it(k_cmd, mode, k_on_arm):
    bench = MotorBench()
    r = run_test(bench, "step", {**SETTINGS, "step_t_end": 10.0}, stiffness=k_cmd, mode=mode, actuator=VSA)
    assert np.all(r.k == k_on_arm)
    assert r.theta[-1] == pytest.approx(bench.steady_state(k_on_arm, math.radians(20.0)), rel=2e-3)


def test_a_negative_stiffness_beyond_the_loops_own_diverges_only_with_the_sign_switch():
    # -100 N m/rad against the loop's g P = 6 N m/rad: positive feedback, as the ideal law would have it
    assert run_test(MotorBench(), "step", SETTINGS, stiffness=-250.0, mode="sign", actuator=VSA).status == "diverged"
    assert run_test(MotorBench(), "step", SETTINGS, stiffness=-250.0, mode="clip", actuator=VSA).status == "ok"


def test_the_stiffness_changes_no_faster_than_the_rate_limit():
    # a blend switched from g = 0 to 1 at 1 s: the command jumps by 40 N m/rad, the actuator ramps
    law = StiffnessLaw.from_dict({"1": 2.0, "err": -400.0})
    r = simulate_vsa(MotorBench(), 2.0, lambda t: 0.1, lambda t: 0.0, lambda t: 0.0, lambda t: 0.0, lambda t: 0.0,
                     law=law, mode="clip", actuator=VSA, gain=lambda t: 0.0 if t < 1.0 else 1.0, record_dt=1e-4)
    slope = np.abs(np.diff(r.k)) / 1e-4
    assert slope.max() <= VSA.rate * (1 + 1e-9)
    assert slope.max() > 0.99 * VSA.rate  # the limit is reached, so it is what shapes the change
    jump = r.k_cmd[r.t > 1.0][0] - 2.0
    assert abs(jump) > 10
    # the actuator reaches the command within |jump| / rate of the switch
    late = r.t > 1.0 + abs(jump) / VSA.rate + 0.02
    np.testing.assert_allclose(r.k[late], np.clip(r.k_cmd[late], VSA.k_min, VSA.k_max), atol=1e-6)


def test_blend_zero_is_the_constant_term_and_one_is_the_law():
    law = StiffnessLaw.from_dict({"1": 1.7, "theta": 2.2, "D": 0.6})
    settings = {**SETTINGS, "rotation_t_end": 4.0}  # an identity: 4 s of the band's pull show it as 10 s do
    const = run_test(MotorBench(), "rotation", settings, stiffness=1.7)
    g0 = run_test(MotorBench(), "rotation", settings, law=law, gain=lambda t: 0.0)
    g1 = run_test(MotorBench(), "rotation", settings, law=law, gain=lambda t: 1.0)
    plain = run_test(MotorBench(), "rotation", settings, law=law)
    np.testing.assert_allclose(g0.theta, const.theta, atol=1e-12)
    np.testing.assert_allclose(g1.theta, plain.theta, atol=1e-9)


def test_step_metrics_match_the_second_order_answer():
    # a lightly damped loop: overshoot exp(-pi zeta / sqrt(1 - zeta^2)) of J s^2 + (B + g D) s + g P + k
    bench = MotorBench(D=0.002)
    r = run_test(bench, "step", {**SETTINGS, "step_t_end": 8.0}, stiffness=1.2)
    wn = math.sqrt((bench.control_gain * bench.P + 1.2) / bench.J)
    zeta = (bench.B + bench.control_gain * bench.D) / (2 * bench.J * wn)
    m = metrics("step", r)
    assert m["overshoot_pct"] == pytest.approx(100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)), rel=0.02)
    # settling into the 2 % band: about 4 / (zeta wn) for a lightly damped pair
    assert m["settling_s"] == pytest.approx(-math.log(0.02 * math.sqrt(1 - zeta**2)) / (zeta * wn), rel=0.15)
    assert metrics("step", run_test(MotorBench(), "step", SETTINGS, stiffness=1.2))["overshoot_pct"] == 0.0


def test_replay_reads_the_recorded_torque_and_bad_settings_fail_clearly():
    t = np.arange(0, 6.0, 0.02)
    D = 0.4 * np.sin(2 * np.pi * t)
    bench = MotorBench()
    r = run_test(bench, "replay", {**SETTINGS, "replay": (t, D, np.gradient(D, t), np.zeros_like(t))},
                 stiffness=1.2)
    # a 1 Hz torque through 1 / (J s^2 + (B + g D) s + g P + k), once the start has died out
    w = 2 * np.pi
    gain = abs(1 / (bench.J * (1j * w) ** 2 + (bench.B + bench.control_gain * bench.D) * 1j * w
                    + bench.control_gain * bench.P + 1.2))
    assert np.max(np.abs(r.theta[r.t > 4.0])) == pytest.approx(0.4 * gain, rel=0.02)
    with pytest.raises(ValueError, match="needs an actuator"):
        run_test(MotorBench(), "step", SETTINGS, stiffness=1.0, mode="clip")
    with pytest.raises(ValueError, match="k_min"):
        Actuator(k_min=-1.0, k_max=10.0, rate=1.0)
    with pytest.raises(ValueError, match="unknown bench test"):
        run_test(MotorBench(), "wobble", SETTINGS, stiffness=1.0)
