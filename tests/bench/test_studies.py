"""The Chapter 7 studies on the bench: each one's reference case is the plain run, each switch where it is set."""

from __future__ import annotations

import numpy as np
import pytest

from humanjoint.bench import MotorBench
from humanjoint.bench.actuator import Actuator, run_test
from humanjoint.bench.studies import actuator_study, blend_study, light_curtain, metrics, rate_study, term_study
from humanjoint.nmm import StiffnessLaw

#: Short tests (each a Python loop at the bench's 1e-4 s step): 1.5 s after the step, 3 s of rotation (the light
#: curtain below switches at 1 and 2.5 s).
SETTINGS = {"step_deg": 20.0, "step_t_end": 2.0, "speed": 0.2, "amplitude": 0.4, "rotation_t_end": 3.0}
VSA = Actuator(k_min=1.0, k_max=100.0, rate=200.0)
#: A law that asks for negative stiffness when the arm is pushed one way (D < 0).
LAW = StiffnessLaw.from_dict({"1": 1.5, "D": 6.0, "theta": 2.0})


def test_the_law_updated_every_bench_step_costs_nothing_and_a_hold_costs_something():
    bench = MotorBench()
    table = rate_study(bench, LAW, [bench.h, 0.02], SETTINGS)
    assert set(table.test) == {"step", "rotation"}
    every = table[table.period_s == bench.h]
    assert (every.rms_to_bench_rate == 0.0).all()  # the period of one step is the every-step run
    held = table[(table.period_s == 0.02) & (table.test == "rotation")]
    assert held.rms_to_bench_rate.iloc[0] > 0.0
    assert held.rate_hz.iloc[0] == pytest.approx(50.0)


def test_scaling_a_term_by_one_changes_nothing_and_by_zero_removes_it():
    bench = MotorBench()
    table = term_study(bench, LAW, [0.0, 1.0], SETTINGS)
    ones = table[table.scale == 1.0]
    assert (ones[[c for c in table if c.startswith("d_")]].abs().to_numpy() == 0.0).all()
    without_d = table[(table.term == "D") & (table.scale == 0.0)].iloc[0]
    reduced = StiffnessLaw.from_dict({"1": 1.5, "theta": 2.0})
    expected = metrics("rotation", run_test(bench, "rotation", SETTINGS, law=reduced))["rms_deviation"]
    assert without_d.rotation_rms == pytest.approx(expected, rel=1e-12)
    assert without_d.d_rotation_rms != 0.0


def test_the_blend_at_one_is_the_law_and_the_light_curtain_switches_at_its_times():
    bench = MotorBench()
    blend = blend_study(bench, LAW, [0.0, 1.0], SETTINGS)
    assert (blend[blend.g == 1.0].rms_to_law == 0.0).all()
    assert (blend[blend.g == 0.0].rms_to_law > 0.0).all()
    curtain = light_curtain(bench, LAW, VSA, SETTINGS, on_s=1.0, off_s=2.5)
    assert (curtain.g[curtain.t < 1.0] == 0.0).all() and (curtain.g[(curtain.t > 1.0) & (curtain.t < 2.5)] == 1.0).all()
    assert (curtain.g[curtain.t > 2.5] == 0.0).all()
    # g = 0 is the constant c_0 on the actuator: the run equals the one with g held at 0 until the switch
    before = curtain.t < 1.0
    np.testing.assert_array_equal(curtain.theta[before], curtain.theta_g0[before])
    # the stiffness on the arm never changes faster than the actuator's rate (10 ms trace)
    assert (np.abs(np.diff(curtain.k)) <= VSA.rate * 0.01 * (1 + 1e-9)).all()
    with pytest.raises(ValueError, match="on_s < off_s"):
        light_curtain(bench, LAW, VSA, SETTINGS, on_s=3.0, off_s=2.0)


def test_the_actuator_study_keeps_all_of_the_law_when_nothing_asks_below_the_floor():
    bench = MotorBench()
    positive = StiffnessLaw.from_dict({"1": 3.0, "theta": 1.0})  # 3 + theta stays well above 1 N m/rad here
    table, traces = actuator_study(bench, positive, None, 1.2, VSA, SETTINGS)
    clip = table[table.case == "clip"]
    assert (clip.share_below_k_min == 0.0).all()
    np.testing.assert_allclose(clip.retained, 1.0, atol=1e-12)
    assert (table[table.case == "constant"].retained.abs() < 1e-12).all()
    assert set(traces.columns) >= {"t", "theta_ideal", "theta_clip", "theta_sign", "k_clip"}
    # the sign switch of a law that asks for negative values differs from the clip
    negative = StiffnessLaw.from_dict({"1": 1.5, "D": 10.0})  # down to 1.5 - 10 * 0.4 = -2.5 N m/rad
    signed, _ = actuator_study(bench, negative, None, 1.2, VSA, {**SETTINGS, "step_t_end": 1.0})
    rot = signed[signed.test == "rotation"].set_index("case")
    assert rot.loc["clip", "share_below_k_min"] > 0.0 and (rot.loc["sign", "k_eff_min"] < 0.0)
    assert rot.loc["clip", "rms_to_ideal"] != rot.loc["sign", "rms_to_ideal"]


def test_the_verdict_names_the_case_that_keeps_most_and_rules_out_a_divergence():
    import pandas as pd

    from humanjoint.bench.studies import actuator_verdict

    rows = [("a", "step", "ideal", "ok", 1.0), ("a", "step", "clip", "ok", 0.2), ("a", "step", "sign", "ok", 0.9),
            ("a", "rotation", "ideal", "ok", 1.0), ("a", "rotation", "clip", "ok", 0.4),
            ("a", "rotation", "sign", "diverged", float("nan")),
            ("b", "step", "ideal", "diverged", float("nan")), ("b", "step", "sign", "diverged", float("nan")),
            ("b", "rotation", "ideal", "ok", 1.0), ("b", "rotation", "clip", "ok", 0.5),
            ("b", "rotation", "sign", "ok", 0.5)]
    table = pd.DataFrame(rows, columns=["law", "test", "case", "status", "retained"])
    a, b = actuator_verdict(table)
    assert a.startswith("a: clip keeps") and "sign diverged" in a and "clip 0.300" in a
    # the step, where the software law itself diverged, does not count against the sign switch
    assert b.startswith("b: clip and sign keep") and "over rotation" in b
