"""Known-answer checks of the NMM simulator (docs/model.md)."""

from __future__ import annotations

import numpy as np
import pytest
from reference_nmm import simulate_reference
from scipy.linalg import expm

from humanjoint.nmm import NMMParams, SimulationError, StiffnessLaw, simulate
from humanjoint.nmm.kernel import zoh_plant


def test_inertia_scales_with_height_and_mass():
    assert NMMParams().J == pytest.approx(0.065)
    p = NMMParams(height_m=1.75 * 1.1, mass_kg=75 * 0.8)
    assert p.J == pytest.approx(0.065 * 0.8 * 1.1**2)


@pytest.mark.parametrize("K,B", [(1.2, 0.25), (100.0, 0.05), (-50.0, 2.0), (0.0, 0.0), (0.0, 0.3)])
def test_zero_order_hold_matches_matrix_exponential(K, B):
    J, h = 0.05, 0.001
    A = np.array([[0, 1, 0], [-K / J, -B / J, 1 / J], [0, 0, 0]])
    E = expm(A * h)
    expected = [E[0, 0], E[0, 1], E[1, 0], E[1, 1], E[0, 2], E[1, 2]]
    np.testing.assert_allclose(zoh_plant(K, B, J, h), expected, rtol=1e-13, atol=1e-18)


@pytest.mark.parametrize("K", [1.2, 9.0, -0.8])
def test_free_response_of_the_plant(K):
    """No control (G = 0), no torque: a damped oscillator (or, K < 0, a divergent one)."""
    p = NMMParams(G=0.0 + 1e-300, K0=K)  # G must be a number; effectively zero
    B, J, theta0 = p.B0, p.J, 0.05
    t = np.arange(100) * 0.02
    res = simulate(p, np.zeros(t.size), theta0=theta0, theta_limit=1e6)
    lam = np.roots([J, B, K])  # J s^2 + B s + K = 0
    c = np.linalg.solve(np.array([[1, 1], lam]), [theta0, 0.0])
    expected = np.real(c[0] * np.exp(lam[0] * t) + c[1] * np.exp(lam[1] * t))
    np.testing.assert_allclose(res.theta, expected, rtol=1e-9, atol=1e-12)


def _window_gain(p: NMMParams, K: float) -> np.ndarray:
    """sum_c w_c int_0^tau_c expm(A s) b ds: the estimate error per N m of constant torque."""
    A = np.array([[0.0, 1.0], [-K / p.J, -p.B0 / p.J]])
    b = np.array([0.0, 1.0 / p.J])
    out = np.zeros(2)
    for w, tau in ((p.w_p, p.tau_p), (p.w_v, p.tau_v)):
        out += w * np.linalg.solve(A, (expm(A * tau) - np.eye(2)) @ b)
    return out


def test_steady_state_under_constant_torque_pid():
    """With integral action the fused estimate settles on the target, so theta = Y D0."""
    p = NMMParams()
    D0 = 0.5
    res = simulate(p, np.full(3000, D0))
    expected = _window_gain(p, p.K0)[0] * D0
    assert res.theta[-1] == pytest.approx(expected, rel=1e-6)
    assert abs(expected) > 1e-3  # the forward model's blind spot is visible


def test_steady_state_under_constant_torque_pd():
    p = NMMParams(Ki=0.0)
    D0 = -0.7
    res = simulate(p, np.full(2000, D0))
    Y = _window_gain(p, p.K0)
    expected = D0 * (1 + p.G * p.Kp * Y[0] + p.G * p.Kd * Y[1]) / (p.K0 + p.G * p.Kp)
    assert res.theta[-1] == pytest.approx(expected, rel=1e-6)


def test_no_disturbance_means_no_estimate_error():
    """Without D the loop is a plain PID on the true state with a delayed reference:
    compare with the closed-form step response of that LTI system."""
    p = NMMParams()
    dt, step_at, amp = 0.02, 0.5, 0.3
    t = np.arange(250) * dt
    target = np.where(t >= step_at, amp, 0.0)
    res = simulate(p, np.zeros(t.size), target, h=0.0001)
    J, G = p.J, p.G
    # state (theta, omega, I): I' = r - theta
    A = np.array([
        [0, 1, 0],
        [-(p.K0 + G * p.Kp) / J, -(p.B0 + G * p.Kd) / J, G * p.Ki / J],
        [-1, 0, 0],
    ])
    b = np.array([0, G * p.Kp / J, 1.0]) * amp
    onset = step_at + p.tau_v
    expected = np.zeros(t.size)
    for i, ti in enumerate(t):
        if ti > onset:
            expected[i] = (np.linalg.solve(A, (expm(A * (ti - onset)) - np.eye(3)) @ b))[0]
    np.testing.assert_allclose(res.theta, expected, atol=2e-3 * amp)


def test_matches_literal_reference_with_varying_stiffness_damping_and_target():
    rng = np.random.default_rng(0)
    p = NMMParams(height_m=1.6, mass_kg=60)
    N, S, h = 60, 20, 0.001
    t = np.arange(N) * 0.02
    D = 0.8 * np.sin(2 * np.pi * 0.7 * t) + 0.5 * np.sin(2 * np.pi * 1.9 * t + 1)
    k = np.clip(4 + np.cumsum(rng.normal(0, 1.5, N)), -8, 30)
    B = 0.25 + 0.2 * np.sin(t)
    target = np.where(t > 0.3, 0.2, 0.0)
    res = simulate(p, D, target, stiffness=k, damping=B)
    t_sub = np.arange(N * S) * h
    ref = simulate_reference(p, np.interp(t_sub, t, D), target[np.arange(N * S) // S], S, k, B, h)
    np.testing.assert_allclose(res.theta, ref["theta"], atol=1e-12)
    np.testing.assert_allclose(res.alpha, ref["alpha"], rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("dt,h", [(0.005, 0.005), (0.02, 0.004), (0.01, 0.001)])
def test_matches_literal_reference_at_other_steps(dt, h):
    p = NMMParams()
    N = int(round(1.2 / dt))
    S = int(round(dt / h))
    t = np.arange(N) * dt
    D = 0.8 * np.sin(2 * np.pi * 0.7 * t)
    k = np.linspace(-3, 10, N)
    res = simulate(p, D, stiffness=k, damping=0.3, dt=dt, h=h)
    ref = simulate_reference(p, np.interp(np.arange(N * S) * h, t, D), np.zeros(N * S), S, k, np.full(N, 0.3), h)
    np.testing.assert_allclose(res.theta, ref["theta"], atol=1e-12)


def test_law_matches_literal_reference(multisine_20s):
    t, D, dD, ddD = (x[:60] for x in multisine_20s)
    p = NMMParams()
    law = StiffnessLaw.from_dict({"1": 1.0, "theta": 3.0, "D*dD*omega": 0.5, "alpha^2": 0.01, "err": -1.0})
    target = np.where(t > 0.4, 0.1, 0.0)
    signals = np.column_stack([D, dD, ddD])
    res = simulate(p, D, target, law=law, law_signals=signals, law_clock="hold")  # both clocks: test_clock.py
    S = 20
    t_sub = np.arange(t.size * S) * 0.001
    ref = simulate_reference(p, np.interp(t_sub, t, D), target[np.arange(t.size * S) // S], S,
                             np.zeros(t.size), np.full(t.size, p.B0), law=lambda z: float(law.raw(z)),
                             law_signals=np.column_stack([signals, target]))
    np.testing.assert_allclose(res.k, ref["k"], atol=1e-9)
    np.testing.assert_allclose(res.theta, ref["theta"], atol=1e-12)


def test_fidelity_against_continuously_updated_law(multisine_20s):
    """docs/model.md: the pipeline's simulator on either law clock vs the model integrated at 1 kHz with the law
    updated every 1 ms, on a 20 s trial; the substep clock differs from it only by reading D, D', D'' linearly
    between the 50 Hz samples."""
    t, D, dD, ddD = multisine_20s
    p = NMMParams()
    law = StiffnessLaw.from_dict({"1": 1.5, "theta": 3.0, "omega": 0.3, "D": 0.8, "D*dD*theta": 1.0, "D*dD*omega": 0.2})
    fine_t = np.arange(20000) * 0.001
    fine = [np.interp(fine_t, t, x) for x in (D, dD, ddD)]
    continuous = simulate(p, fine[0], dt=0.001, input_dt=0.001, law=law,
                          law_signals=np.column_stack(fine), law_delay=0.02)
    reference = continuous.theta[::20]
    rel_rms = {}
    for clock in ("substep", "hold"):
        res = simulate(p, D, law=law, law_signals=np.column_stack([D, dD, ddD]), law_clock=clock)
        assert res.ok and np.ptp(res.k) > 1.0  # the law really varies k
        rel_rms[clock] = np.sqrt(np.mean((res.theta - reference) ** 2) / np.mean(reference**2))
        print(f"\nfidelity: relative RMS of theta, law clock {clock} vs 1 ms law update = {rel_rms[clock]:.4%}")
    assert continuous.ok
    # the same inputs, the same law updates: only round-off apart
    assert rel_rms["substep"] < 1e-9
    assert rel_rms["hold"] < 0.03


def test_diverging_law_is_reported_not_scored(multisine_20s):
    t, D, dD, ddD = multisine_20s
    law = StiffnessLaw.from_dict({"1": -45.0})
    res = simulate(NMMParams(), D, law=law, law_signals=np.column_stack([D, dD, ddD]))
    assert res.status == "diverged"
    assert 0 < res.fail_time < 20
    assert np.isnan(res.theta[-1])
    assert res.sse(np.zeros(t.size)) == float("inf")


def test_law_output_is_clipped_and_counted(multisine_20s):
    t, D, dD, ddD = multisine_20s
    law = StiffnessLaw.from_dict({"1": 500.0})
    res = simulate(NMMParams(), D, law=law, law_signals=np.column_stack([D, dD, ddD]))
    assert res.ok
    assert np.all(res.k == 100.0)
    assert res.n_pinned == t.size


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"dt": 0.02, "h": 0.003}, "whole multiple"),
        ({"h": 0.01}, "at most|must lie"),
        ({"stiffness": 150.0}, "bounds"),
    ],
)
def test_bad_arguments_are_refused(kwargs, match):
    with pytest.raises(SimulationError, match=match):
        simulate(NMMParams(), np.zeros(100), **kwargs)


def test_non_finite_input_is_refused():
    D = np.zeros(100)
    D[17] = np.nan
    with pytest.raises(SimulationError, match="sample 17"):
        simulate(NMMParams(), D)


def test_the_substep_torque_is_linear_interpolation_bit_for_bit():
    """The simulator's torque on its substeps is ``np.interp`` at the substep times, exactly (the law refit
    resamples with ``np.interp`` and must see the same simulation), including past the last sample."""
    from humanjoint.nmm.kernel import grid_to_substeps

    rng = np.random.default_rng(0)
    for _ in range(60):
        S = int(rng.choice([1, 4, 5, 20]))
        dt = float(rng.choice([0.02, 0.01, 0.03]))
        M = int(rng.integers(2, 400))
        N = M + int(rng.integers(-1, 3))  # up to two steps past the last sample
        D = rng.normal(size=M)
        expected = np.interp(np.arange(N * S) * (dt / S), np.arange(M) * dt, D)
        np.testing.assert_array_equal(grid_to_substeps(D, dt, N, S, dt / S), expected)
