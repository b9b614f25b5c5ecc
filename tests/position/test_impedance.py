"""The impedance fit, the profile QP and its bands, on trials whose answers are known."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import EXACT, position_trial

from humanjoint.paradigms.impedance.banded import banded_inverse_diagonal, difference_band, solve_window
from humanjoint.paradigms.impedance.constants import constants_table, fit_constants, ols_fit, window_lstsq
from humanjoint.paradigms.impedance.paradigm import LIMITS, ImpedanceParadigm
from humanjoint.paradigms.impedance.problem import PositionProblem
from humanjoint.paradigms.impedance.reflex import ReflexSpec
from humanjoint.profiles.constraints import Constraints, violations
from humanjoint.profiles.methods import make_method
from humanjoint.profiles.regularization import Discrepancy
from humanjoint.profiles.schedules import interval_starts

PARADIGM = ImpedanceParadigm()


def test_constant_fit_recovers_the_exact_models_constants_with_one_inertia(exact_trials):
    trials = [t for t, _, _ in exact_trials]
    fit = fit_constants(trials)
    assert fit.status == "ok"
    k_mean = [float(np.mean(EXACT.k(g.theta_op))) for _, g, _ in exact_trials]
    for values, own, vaf in zip(fit.values, [o for _, _, o in exact_trials], fit.vaf):
        # k varies with the angle, so the constant K is an average of it; B, I, T0 are the truth's
        assert values["B"] == pytest.approx(EXACT.damping, rel=0.1)
        assert values["I"] == pytest.approx(EXACT.inertia, rel=0.1)  # a constant K for a k(theta_op) biases it a little
        assert values["T0"] == pytest.approx(own["T0"], abs=0.3)
        assert vaf < 100
    assert len({v["I"] for v in fit.values}) == 1
    assert np.all(np.abs(np.array([v["K"] for v in fit.values]) - np.array(k_mean)) < 0.25 * np.array(k_mean))
    per_trial = fit_constants(trials, inertia="trial")
    assert len({v["I"] for v in per_trial.values}) == 3


def test_constant_stiffness_is_recovered_exactly_and_ols_agrees():
    truth = dataclasses.replace(EXACT, stiffness={"shape": "polynomial", "coefficients": [120.0]})
    trial, _, own = position_trial(truth, 1)
    fit = fit_constants([trial])
    assert fit.values[0]["K"] == pytest.approx(120.0, rel=0.01) and fit.vaf[0] > 99
    ols = ols_fit(trial)
    assert ols["K"] == pytest.approx(fit.values[0]["K"], rel=1e-9)
    windows = window_lstsq(trial, 200)
    np.testing.assert_allclose(windows[:, 0], 120.0, rtol=0.03)


def test_the_reflex_pathway_is_found_where_it_is():
    truth = dataclasses.replace(EXACT, reflex_gain=6.0, reflex_delay_s=0.04, reflex_wn_hz=5.0, reflex_zeta=0.8,
                                stiffness={"shape": "polynomial", "coefficients": [100.0]})
    trial, _, _ = position_trial(truth, 1)
    plain = fit_constants([trial])
    with_reflex = fit_constants([trial], reflex=ReflexSpec())
    path = with_reflex.reflex[0]
    assert path["delay_s"] == pytest.approx(0.04, abs=0.003) and path["gain_pos"] == pytest.approx(6.0, rel=0.1)
    assert path["wn_hz"] == pytest.approx(5.0, rel=0.05) and path["zeta"] == pytest.approx(0.8, abs=0.08)
    assert not path["at_bound"] and path["converged"]
    row = constants_table("A9", with_reflex, "subject", True).iloc[0]
    assert row.reflex_wn_hz == pytest.approx(path["wn_hz"]) and row.reflex_zeta == pytest.approx(path["zeta"])
    assert row.reflex_at_bound == ""
    assert abs(path["gain_neg"]) < 0.5
    assert with_reflex.values[0]["K"] == pytest.approx(100.0, rel=0.03)
    assert plain.values[0]["K"] > 105  # without it the reflex passes for stiffness
    assert with_reflex.vaf[0] > plain.vaf[0]


def test_banded_inverse_diagonal_is_the_dense_inverses():
    from scipy.linalg import cholesky_banded

    rng = np.random.default_rng(1)
    n, lam = 40, 3.0
    d0, d1, d2 = difference_band(n)
    p2 = rng.uniform(0.1, 1.0, n)
    ab = np.zeros((3, n))
    ab[2], ab[1, 1:], ab[0, 2:] = p2 + lam * d0, lam * d1, lam * d2
    dense = np.diag(ab[2]) + np.diag(ab[1, 1:], 1) + np.diag(ab[1, 1:], -1)
    np.testing.assert_allclose(banded_inverse_diagonal(cholesky_banded(ab)), np.diag(np.linalg.inv(dense)), rtol=1e-10)


def _window(n=300, seed=2, k=None):
    rng = np.random.default_rng(seed)
    p = rng.normal(0, 0.01, n)
    w = rng.normal(0, 0.3, n)
    k = np.full(n, 100.0) if k is None else k
    y = p * k + 0.8 * w + rng.normal(0, 0.05, n)
    return p, w, y


def test_the_row_by_row_tridiagonal_solve_gives_lapacks_pttrs_to_the_bit():
    from scipy.linalg.lapack import dpttrf, dpttrs

    from humanjoint.paradigms.impedance.compiled import pttrs_rows

    p, w, _ = _window(n=3000)
    rng = np.random.default_rng(3)
    for lam in (1e-6, 0.5, 1e4):  # from a diagonal-dominated A to a penalty-dominated one
        d0, d1, _ = difference_band(p.size)
        d, e, info = dpttrf(p * p + lam * d0, lam * d1)
        assert info == 0
        R = np.asfortranarray(rng.normal(size=(p.size, 40)) * (rng.random((p.size, 40)) < 0.3))
        want, info = dpttrs(d, e, R.copy(order="F"))
        assert info == 0
        got = R.copy(order="F")
        pttrs_rows(d, e, got)
        assert np.array_equal(got, want)
        assert not np.array_equal(got, R)  # it solved in place


def test_the_compiled_banded_inverse_diagonal_is_takahashis_recursion_in_python_to_the_bit():
    from scipy.linalg import cholesky_banded

    p, _, _ = _window(n=2000)
    for lam in (1e-6, 0.5, 1e4):
        d0, d1, d2 = difference_band(p.size)
        cb = cholesky_banded(np.array([lam * np.r_[0.0, 0.0, d2], lam * np.r_[0.0, d1], p * p + lam * d0]))
        u0, u1, u2 = cb[2].tolist(), cb[1, 1:].tolist() + [0.0], cb[0, 2:].tolist() + [0.0, 0.0]
        s0, s1, s2 = ([0.0] * (p.size + 2) for _ in range(3))
        for i in range(p.size - 1, -1, -1):  # the recursion as the band computed it in Python
            a, b, c = u0[i], u1[i], u2[i]
            s2[i] = -(b * s1[i + 1] + c * s0[i + 2]) / a
            s1[i] = -(b * s0[i + 1] + c * s1[i + 1]) / a
            s0[i] = 1.0 / (a * a) - (b * s1[i] + c * s2[i]) / a
        assert np.array_equal(banded_inverse_diagonal(cb), np.array(s0[: p.size]))


def test_the_eliminated_solve_is_the_dense_normal_equations_and_its_band_the_dense_curvature():
    p, w, y = _window()
    groups = np.arange(p.size) // 100
    lam = 0.5
    got = solve_window(p, w, y, lam, groups)
    n, m = p.size, 3
    X = np.zeros((n, n + m))
    X[np.arange(n), np.arange(n)] = p
    X[np.arange(n), n + groups] = w
    L = np.diff(np.eye(n), axis=0)
    H = X.T @ X
    H[:n, :n] += lam * L.T @ L
    x = np.linalg.solve(H, X.T @ y)
    np.testing.assert_allclose(got.k, x[:n], rtol=1e-8)
    np.testing.assert_allclose(got.B, x[n:], rtol=1e-8)
    np.testing.assert_allclose(got.k_variance(), np.diag(np.linalg.inv(H))[:n], rtol=1e-7)


def test_active_set_and_osqp_agree_on_a_constrained_trial(exact_trials):
    """A k'' limit the unconstrained minimizer breaks: the window QP by the active set and by OSQP (the one
    backend registry) meet the constraints and agree."""
    trial = exact_trials[0][0]
    fit = fit_constants([trial])
    tight = Constraints(k_min=0.0, k_max=1000.0, B_min=0.0, B_max=20.0, ddk_max_per_s2=20000.0)
    problem = PositionProblem.from_trial(trial, fit.values[0], None, tight)
    lam = problem.scale() * 10.0
    free = problem.run(make_method("interval"), lam)
    assert violations(free["k"], free["B"], problem.c) > 0
    got = {b: problem.run(make_method("interval", {"qp_backend": b}), lam, enforce=True)
           for b in ("active_set", "osqp")}
    for out in got.values():
        assert out["status"] == "ok" and "constrained" in out["message"]
        assert violations(out["k"], out["B"], problem.c, tol=1e-6) == 0
    np.testing.assert_allclose(got["active_set"]["k"], got["osqp"]["k"], atol=1e-6 * np.ptp(free["k"]))


def test_discrepancy_matches_the_noise_sse_and_recovers_a_hidden_k(exact_trials):
    noisy = dataclasses.replace(EXACT, torque_sd_nm=0.3)
    trial, ground, _ = position_trial(noisy, 1)
    fit = fit_constants([trial])
    problem = PositionProblem.from_trial(trial, fit.values[0], None, LIMITS)
    noise, what = problem.noise_variance("operating_point")
    assert "cubic in theta_op" in what
    choice = Discrepancy(noise="operating_point").choose(problem, make_method("full"))
    assert "matched to the noise SSE" in choice.message
    assert problem.run(make_method("full"), choice.weight)["sse"] <= problem.n * noise * (1 + 1e-9)
    for method in ("full", "interval"):
        profile = PARADIGM.fit_profile(fit.values[0], trial, method)
        assert profile.status == "ok"
        truth = ground.k.to_numpy()[::5][: trial.n]
        keep = trial.t >= 1.0
        rel = np.sqrt(np.mean((profile.k - truth)[keep] ** 2)) / np.mean(truth)
        assert rel < (0.15 if method == "full" else 0.3), (method, rel)
        assert np.all(profile.k_lo <= profile.k) and np.all(profile.k <= profile.k_hi)
        assert violations(profile.k, profile.B, problem.c, tol=1e-6) == 0


def test_a_constant_stiffness_trial_gets_a_flat_profile():
    truth = dataclasses.replace(EXACT, stiffness={"shape": "polynomial", "coefficients": [120.0]}, torque_sd_nm=0.3)
    trial, _, _ = position_trial(truth, 2)
    fit = fit_constants([trial])
    profile = PARADIGM.fit_profile(fit.values[0], trial, "full")
    k = profile.k[trial.t >= 1.0]
    q1, med, q3 = np.percentile(k, [25, 50, 75])
    assert med == pytest.approx(120.0, rel=0.03) and (q3 - q1) / med < 0.05
    # weight 100: rough (k's range ~9 N m/rad here) and a solve that converges; at weight 1 the QP fails after 2 s
    by_hand = PARADIGM.fit_profile(fit.values[0], trial, "full", regularization="fixed",
                                   regularization_settings={"weight": 100.0})
    assert by_hand.status == "ok"
    assert np.ptp(by_hand.k[trial.t >= 1.0]) > 5 * np.ptp(k)  # a rough weight by hand fits the noise


def test_a_smaller_noise_estimate_chooses_a_rougher_profile():
    from humanjoint.paradigms.impedance.report import noise_scaling

    truth = dataclasses.replace(EXACT, torque_sd_nm=0.3)
    trial, _, _ = position_trial(truth, 3)
    fit = fit_constants([trial])
    rows = noise_scaling("A9", True, trial, fit.values[0], LIMITS)
    assert [r["noise_scale"] for r in rows] == [0.8, 0.9, 0.95, 1.0]
    lams = [r["lambda"] for r in rows]
    assert lams == sorted(lams) and lams[0] < lams[-1]


def test_the_schedules_share_one_problem(exact_trials):
    trial = exact_trials[0][0]
    fit = fit_constants([trial])
    problem = PositionProblem.from_trial(trial, fit.values[0], None, LIMITS)
    big = problem.scale() * 1e12
    full = problem.run(make_method("full"), big, enforce=True)
    assert np.ptp(full["k"]) < 1e-3 * np.mean(full["k"])  # the smoothest profile is a constant
    inter = problem.run(make_method("interval"), problem.scale() * 1e3, enforce=True)
    assert inter["solves"] == len(interval_starts(trial.n, problem.c.interval_steps)) and inter["k"].shape == (trial.n,)
