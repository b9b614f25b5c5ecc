"""The law's clock (humanjoint/nmm/clock.py, docs/model.md "The law's clock"): a law updated every 1 ms
substep or held over each 20 ms analysis step, both checked against the literal reference."""

from __future__ import annotations

import numpy as np
import pytest
from reference_nmm import simulate_reference

from humanjoint.nmm import NMMParams, StiffnessLaw, simulate
from humanjoint.nmm import clock as nmm_clock
from humanjoint.nmm.jacobian import simulate_jacobian

LAW = {"1": 1.0, "theta": 3.0, "D*dD*omega": 0.5, "alpha^2": 0.01, "err": -1.0}


def _reference(params, t, D, dD, ddD, target, law, clock, S=20, h=0.001):
    """The reference model on the inputs the simulator builds: torque and law signals linear between the
    analysis samples, the target held."""
    t_sub = np.arange(t.size * S) * h
    held = target[np.arange(t.size * S) // S]
    if clock == "hold":
        signals, delay, every = np.column_stack([D, dD, ddD, target]), 1, S
    else:
        signals = np.column_stack([*(np.interp(t_sub, t, x) for x in (D, dD, ddD)), held])
        delay, every = S, 1
    return simulate_reference(params, np.interp(t_sub, t, D), held, S, np.zeros(t.size), np.full(t.size, params.B0),
                              h, law=lambda z: float(law.raw(z)), law_signals=signals, law_delay=delay,
                              law_every=every)


@pytest.mark.parametrize("clock,tau_p", [("hold", 0.15), ("substep", 0.15), ("substep", 0.012)])
def test_a_law_on_either_clock_matches_the_literal_reference(multisine_20s, clock, tau_p):
    """tau_p = 12 ms puts a feedback window inside one analysis step, where K changes substep by substep."""
    t, D, dD, ddD = (x[:60] for x in multisine_20s)
    p = NMMParams(tau_p=tau_p)
    law = StiffnessLaw.from_dict(LAW)
    target = np.where(t > 0.4, 0.1, 0.0)
    res = simulate(p, D, target, law=law, law_signals=np.column_stack([D, dD, ddD]), law_clock=clock)
    ref = _reference(p, t, D, dD, ddD, target, law, clock)
    np.testing.assert_allclose(res.k, ref["k"], atol=1e-9)
    np.testing.assert_allclose(res.theta, ref["theta"], atol=1e-12)
    assert res.ok and np.ptp(res.k) > 1.0


def test_the_clocks_differ_only_with_a_law(multisine_20s):
    t, D, dD, ddD = multisine_20s
    p = NMMParams()
    law = StiffnessLaw.from_dict(LAW)
    signals = np.column_stack([D, dD, ddD])
    k, B = 2 + np.sin(3 * t), 0.25 + 0.1 * np.cos(t)
    a, b = (simulate(p, D, stiffness=k, damping=B, law_clock=c) for c in ("substep", "hold"))
    np.testing.assert_array_equal(a.theta, b.theta)  # a profile k(i) is held over its step on both clocks
    a, b = (simulate(p, D, law=law, law_signals=signals, law_clock=c) for c in ("substep", "hold"))
    assert np.max(np.abs(a.theta - b.theta)) > 1e-3 * np.max(np.abs(a.theta))


def test_the_one_khz_model_the_known_answers_are_made_with_matches_the_reference(multisine_20s):
    """Data of the known-answer tests come from the simulator at dt = h = 1 ms, the law read 20 ms old
    (tests/laws/test_data_decided.py); that path against the reference, which shares no code with it."""
    t, D, dD, ddD = (x[:40] for x in multisine_20s)
    h = 0.001
    t_fine = np.arange(t.size * 20) * h
    fine = [np.interp(t_fine, t, x) for x in (D, dD, ddD)]
    p = NMMParams()
    law = StiffnessLaw.from_dict(LAW)
    res = simulate(p, fine[0], dt=h, h=h, input_dt=h, law=law, law_signals=np.column_stack(fine), law_delay=0.02)
    ref = simulate_reference(p, fine[0], np.zeros(t_fine.size), 1, np.zeros(t_fine.size), np.full(t_fine.size, p.B0),
                             h, law=lambda z: float(law.raw(z)),
                             law_signals=np.column_stack([*fine, np.zeros(t_fine.size)]), law_delay=20, law_every=1)
    np.testing.assert_allclose(res.theta, ref["theta"], atol=1e-12)
    np.testing.assert_allclose(res.k, ref["k"], atol=1e-9)


def test_the_profile_jacobian_is_the_derivative_of_the_default_clock_s_simulation(multisine_20s):
    """The Jacobian's columns are k(i) of a profile (held per analysis step on either clock): its angles
    are the simulator's on the default clock and its columns central differences of it."""
    t, D, _, _ = (x[:100] for x in multisine_20s)
    p = NMMParams()
    k, B = 2 + np.sin(3 * t), 0.25 + 0.1 * np.cos(t)
    groups = np.arange(t.size) // 50
    theta, jac, status = simulate_jacobian(p, D, None, k, B, groups, theta0=0.01)
    assert status == 0 and nmm_clock.resolve(None) == "substep"

    def run(kk):
        return simulate(p, D, stiffness=kk, damping=B, theta0=0.01, law_clock="substep").theta

    np.testing.assert_allclose(theta[:t.size], run(k), atol=1e-14)
    eps = 1e-5
    for j in (2, 51):
        kp, km = k.copy(), k.copy()
        kp[j] += eps
        km[j] -= eps
        fd = (run(kp) - run(km)) / (2 * eps)
        np.testing.assert_allclose(jac[:t.size, j], fd, rtol=1e-5, atol=1e-6 * np.abs(fd).max())


def test_the_process_default_is_set_and_an_unknown_clock_refused(multisine_20s):
    t, D, dD, ddD = (x[:50] for x in multisine_20s)
    law = StiffnessLaw.from_dict(LAW)
    signals = np.column_stack([D, dD, ddD])
    previous = nmm_clock.set_law_clock("hold")
    try:
        assert previous == "substep"
        held = simulate(NMMParams(), D, law=law, law_signals=signals)
    finally:
        nmm_clock.set_law_clock(previous)
    np.testing.assert_array_equal(held.theta, simulate(NMMParams(), D, law=law, law_signals=signals,
                                                       law_clock="hold").theta)
    with pytest.raises(ValueError, match="law clock 'fast' is not one of"):
        simulate(NMMParams(), D, law=law, law_signals=signals, law_clock="fast")
    with pytest.raises(ValueError, match="not one of"):
        nmm_clock.set_law_clock("20ms")


@pytest.mark.parametrize("K,B,h", [(1.2, 0.25, 0.001), (-50.0, 0.05, 0.001), (0.0, 0.0, 0.001), (100.0, 2.0, 0.001),
                                   (30.0, 0.4, 0.005)])
def test_the_substep_zero_order_hold_equals_the_matrix_series(K, B, h):
    """The Cayley-Hamilton form the substep clock uses against the scaled matrix series of the held clock
    (the last two cases are beyond its range and take the series itself)."""
    from humanjoint.nmm.discrete import zoh_plant, zoh_plant_fast

    np.testing.assert_allclose(zoh_plant_fast(K, B, 0.065, h), zoh_plant(K, B, 0.065, h), rtol=1e-14, atol=1e-19)
