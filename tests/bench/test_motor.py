"""The simulated motor bench of Chapter 6: closed-form step response, law vs constant."""

from __future__ import annotations

import numpy as np
import pytest

from humanjoint.bench import MotorBench, rotation_test, run_bench, step_test
from humanjoint.nmm import StiffnessLaw


def test_step_settles_where_the_transfer_function_says():
    bench = MotorBench()
    r = step_test(bench, stiffness=1.2, t_end=8.0)
    target = np.deg2rad(20.0)
    ss = bench.steady_state(1.2, target)
    assert ss == pytest.approx(target * 6.0 / 7.2)
    assert r.theta[-1] == pytest.approx(ss, rel=1e-3)
    # the whole response: second-order step from the poles of J s^2 + (B + gD) s + (gP + k)
    p1, p2 = bench.poles(1.2)
    t = r.t[r.t >= 0.5] - 0.5
    expected = ss * (1 - (p2 * np.exp(p1 * t) - p1 * np.exp(p2 * t)) / (p2 - p1))
    np.testing.assert_allclose(r.theta[r.t >= 0.5], expected.real, atol=2e-3 * target)


def test_constant_law_equals_constant_stiffness():
    bench = MotorBench()
    a = step_test(bench, stiffness=1.2)
    b = step_test(bench, law=StiffnessLaw.from_dict({"1": 1.2}))
    np.testing.assert_allclose(a.theta, b.theta, atol=1e-9)


def test_rotation_test_deviation_follows_the_band():
    bench = MotorBench()
    r = rotation_test(bench, stiffness=1.2, t_end=20.0)
    dev = r.deviation[r.t > 5]  # (5 s, 20 s]: one whole 15 s period of the band's pull, as in the 30 s test
    # quasi-static: the band's 0.4 N m against the loop's g P + k stiffness (plus the rate lag)
    assert 0.4 / 7.2 * 0.8 < np.max(np.abs(dev)) < 0.4 / 7.2 * 1.3


def test_run_bench_tables():
    law = StiffnessLaw.from_dict({"1": 1.2, "D": 0.5})
    step, rotation, summary = run_bench(MotorBench(), law, 1.2, 20.0, 3.0, 0.2, 0.4, 6.0)
    assert {"theta_constant", "theta_law", "theta_law_nmm_dt", "theta_ref"} <= set(step.columns)
    assert set(summary.case) == {"constant", "law", "law_nmm_dt"}
    assert (summary.status == "ok").all()
    assert rotation.k_law.std() > 0.05  # the law reacts to the band
