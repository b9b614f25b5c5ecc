"""k(t) regularized by the data (the ``reml`` regularization): noise estimate, weights, bands, identifiability.

Two kinds of known-answer trials:

* *model* trials, simulated by the NMM itself on the 50 Hz grid with a known
  smooth k(t) and white angle noise (none, or some): the profile problem's
  own model, so the best weight in hindsight is well defined;
* *rig* trials, made as the synthetic cohort makes them: a hidden law
  simulated at 1 kHz with band-limited motor noise on the arm, encoder
  quantization and sensor noise on the angle, then the ingest filter and the
  50 Hz grid -- what the pipeline sees.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from profile_fits import reml_fit

from humanjoint import signals
from humanjoint.io.trial import Trial
from humanjoint.nmm import NMMParams, simulate
from humanjoint.paradigms.nmm.fit import NMMProfileProblem
from humanjoint.profiles import ProfileConstraints, reml
from humanjoint.profiles.methods import make_method
from humanjoint.profiles.noise import FilterRecord, sensor_noise
from humanjoint.profiles.regularization import REGULARIZATION, RestrictedLikelihood
from humanjoint.profiles.report import identifiable, profile_frame, recovery
from humanjoint.synth import SyntheticSubject, SynthSettings, generate_trial, truth_on_grid

P = NMMParams(height_m=1.7, mass_kg=68)
RIG = FilterRecord(raw_rate_hz=1000.0, cutoff_hz=10.0, order=4)
#: white noise added on the 50 Hz grid: no ingest filter
GRID = FilterRecord(raw_rate_hz=50.0, cutoff_hz=None)


def model_trial(noise_sd: float, seconds: float = 4.0, seed: int = 0):
    """The NMM's own answer to a known smooth k(t), with white angle noise of ``noise_sd`` [rad]."""
    N = int(round(seconds / 0.02))
    t = np.arange(N) * 0.02
    rng = np.random.default_rng(3)
    D = sum(np.sin(2 * np.pi * f * t + rng.uniform(0, 2 * np.pi)) / np.sqrt(f) for f in np.linspace(0.3, 2.0, 8))
    D = 1.2 * D / np.abs(D).max()
    k_true = 2.0 + 1.5 * np.sin(2 * np.pi * 0.4 * t)
    res = simulate(P, D, stiffness=k_true, damping=0.3)
    theta = res.theta + np.random.default_rng(seed).normal(0.0, noise_sd, N)
    dD = np.gradient(D, 0.02)
    trial = Trial(t=t, theta=theta, omega=res.omega, alpha=res.alpha, D=D, dD=dD, ddD=np.gradient(dD, 0.02),
                  target=np.zeros(N), subject="K1", task="disturbance", number=1, synthetic=True)
    return trial, k_true, P


def rig_trial(seconds: float = 3.0, seed: int = 1, peak: float = 1.2, motor: float = 0.01):
    """A trial as the synthetic cohort makes it (1 kHz, motor and sensor noise, ingest filter, 50 Hz grid)."""
    entry = {"height_m": 1.76, "mass_kg": 72.0,
             "synthetic": {"trials": {"disturbance": 1}, "transient_scale": 0.0,
                           "nmm": {"K0": 1.5, "B0": 0.25, "G": 1.0}, "law": {"1": 2.0, "theta": 3.0, "D": 0.6}}}
    subject = SyntheticSubject.from_config("R1", entry)
    settings = SynthSettings.from_config({
        "seed": seed, "disturbance_duration_s": seconds, "disturbance_peak_nm": peak,
        "noise": {"encoder_counts_per_rev": 4096, "theta_sd_rad": 3e-4, "torque_sd_nm": 0.0,
                  "motor_noise_sd_nm": motor, "motor_noise_band_hz": [0.3, 5.0]}})
    raw, truth = generate_trial(subject, "disturbance", 1, settings)
    grid = truth_on_grid(truth)
    idx = np.arange(len(grid)) * 20
    th = [x[idx] for x in signals.derivatives(raw.theta_rad.to_numpy(), 1000.0, signals.FilterSpec())]
    D = [x[idx] for x in signals.derivatives(raw.torque_nm.to_numpy(), 1000.0, signals.FilterSpec())]
    trial = Trial(t=grid.t.to_numpy(), theta=th[0], omega=th[1], alpha=th[2], D=D[0], dD=D[1], ddD=D[2],
                  target=np.zeros(len(grid)), subject="R1", task="disturbance", number=1, synthetic=True)
    clean = signals.lowpass(truth.theta.to_numpy(), 1000.0, signals.FilterSpec())[idx]
    return trial, grid.k.to_numpy(), subject.params, clean


def fit_reml(trial, params, record, method="full", lam=None, constraints=None):
    """The regularized fit; with ``lam`` the weights are held at it instead of estimated."""
    return reml_fit(method, params, trial, record, constraints, lam, k_start=2.0)


def rms_error(k, k_true, trial, skip_s=0.5):
    seen = (np.abs(trial.theta) >= 0.05) & (trial.t >= skip_s)
    return float(np.sqrt(np.mean((k[seen] - k_true[seen]) ** 2))), seen


# ---- the noise estimate ------------------------------------------------------------------------------------

def test_sensor_noise_is_estimated_from_the_spectrum_above_the_cut_off():
    """The raw noise SD (sensor noise and encoder quantization, which the rig adds) within 15 %, and its variance
    on the grid within 30 % of the filtered noise's own, with and without motor noise in the signal band."""
    step = 2 * np.pi / 4096
    raw_sd = np.sqrt(3e-4**2 + step**2 / 12)  # white noise plus the quantization's uniform error
    for seed, motor in ((1, 0.0), (2, 0.01), (3, 0.01)):
        trial, _, _, clean = rig_trial(seconds=6.0, seed=seed, motor=motor)
        est = sensor_noise(trial.theta, trial.dt, RIG)
        assert est.raw_sd == pytest.approx(raw_sd, rel=0.15)
        assert est.grid_var == pytest.approx(np.var(trial.theta - clean), rel=0.3)
        assert est.band_var > est.grid_var  # the noise's level in the pass band, above its mean over the grid


def test_unfiltered_white_noise_is_estimated_from_the_top_half_of_the_band():
    for sd in (1e-4, 1e-3):
        trial, _, _ = model_trial(sd, seconds=8.0)
        est = sensor_noise(trial.theta, trial.dt, GRID)
        assert est.raw_sd == pytest.approx(sd, rel=0.2)
        assert est.grid_var == pytest.approx(sd**2, rel=0.4)


def test_the_noise_estimate_refuses_what_it_cannot_read():
    with pytest.raises(ValueError, match="cut-off"):
        FilterRecord(raw_rate_hz=1000.0, cutoff_hz=600.0)
    with pytest.raises(ValueError, match="metadata lacks"):
        FilterRecord.from_metadata({"raw_rate_hz": 1000.0})
    trial, _, _ = model_trial(1e-4)
    with pytest.raises(ValueError, match="bins"):  # no bins between a 24 Hz cut-off and the 25 Hz Nyquist
        sensor_noise(trial.theta, trial.dt, FilterRecord(raw_rate_hz=1000.0, cutoff_hz=24.5))
    with pytest.raises(ValueError, match="filter"):
        NMMProfileProblem(P, trial, ProfileConstraints()).noise_model(RestrictedLikelihood(), make_method("full"))


# ---- the weights: the principle against the best in hindsight ---------------------------------------------

@pytest.mark.parametrize("noise_sd", [0.0, 1e-4, 1e-3])
def test_reml_weight_is_within_a_factor_of_the_best_in_hindsight(noise_sd):
    """On the model's own trials, noise-free and noisy: the k(t) error with the REML weights is within 2x of the
    best over smoothness weights 1e-3 .. 1e3 times REML's (the same torque weight)."""
    trial, k_true, params = model_trial(noise_sd)
    result, model = fit_reml(trial, params, GRID)
    assert result.status == "ok", result.message
    err, _ = rms_error(result.k, k_true, trial, skip_s=0.0)
    lam = model.lam
    hindsight = [rms_error(fit_reml(trial, params, GRID, lam=[lam[0] * f, lam[1]])[0].k, k_true, trial, 0.0)[0]
                 for f in (1e-3, 1e-2, 1e-1, 10.0, 1e2, 1e3)]
    assert err <= 2.0 * min(hindsight + [err])
    # and the weights meet REML's balance at the solution's linearization
    assert result.noise["edf"] > 0


def test_reml_balance_holds_at_its_weights_on_a_linear_problem():
    """``choose_weights`` on a linear model y = theta(t) k(t) + B omega(t) + e: at its weights every block pays the
    penalty its prior allows less what the data take (the gradient of the criterion vanishes)."""
    rng = np.random.default_rng(0)
    n = 400
    t = np.arange(n) * 0.02
    theta, omega = 0.3 * np.sin(2 * np.pi * 0.7 * t), np.cos(2 * np.pi * 0.3 * t)
    Phi = reml.spline_basis(n, 3).toarray()
    A = np.column_stack([theta[:, None] * Phi, omega])
    k_true = 2.0 + np.sin(2 * np.pi * 0.2 * t)
    y = theta * k_true + 0.3 * omega + rng.normal(0.0, 0.01, n)
    D2 = reml.second_difference(n) @ reml.spline_basis(n, 3)
    blocks = [reml.Block("k", 0, Phi.shape[1], (D2.T @ D2).toarray(), Phi.shape[1] - 2)]
    fit, steps = reml.choose_weights(reml.gram(A), A.T @ y, float(y @ y), 0.01**2, blocks, [1.0], tol=1e-4)
    g, _ = reml.gradient_hessian(fit, blocks)
    assert steps < 30 and abs(g[0]) < 1e-4 * blocks[0].rank
    k_hat = Phi @ fit.z[: Phi.shape[1]]
    band = 1.96 * reml.pointwise_sd(reml.spline_basis(n, 3), fit.covariance()[: Phi.shape[1], : Phi.shape[1]])
    seen = np.abs(theta) > 0.1
    assert np.mean(np.abs(k_hat - k_true)[seen] <= band[seen]) > 0.8


# ---- bands -----------------------------------------------------------------------------------------------------

def test_band_covers_the_hidden_stiffness_on_many_seeds():
    """Rig trials on 8 seeds: the 95 % band holds the hidden k(t) on 85-99 % of the identifiable samples."""
    cover = []
    for seed in range(8):
        trial, k_true, params, _ = rig_trial(seed=seed)
        result, _ = fit_reml(trial, params, RIG)
        assert result.status == "ok", result.message
        _, seen = rms_error(result.k, k_true, trial)
        cover.append(np.mean((k_true[seen] >= result.k_lo[seen]) & (k_true[seen] <= result.k_hi[seen])))
    assert 0.85 <= np.mean(cover) <= 0.99, cover


def test_band_shrinks_as_the_perturbation_grows():
    widths = []
    for peak in (0.6, 1.2, 2.4):
        trial, _, params, _ = rig_trial(peak=peak)
        result, _ = fit_reml(trial, params, RIG)
        widths.append(np.median(result.k_hi - result.k_lo))
    assert widths[0] > widths[1] > widths[2], widths


def test_the_regularized_fit_keeps_the_thesis_constraints_and_interval_has_no_band():
    trial, _, params, _ = rig_trial()
    c = ProfileConstraints(k_max=3.0, ddk_max=0.05)
    result, _ = fit_reml(trial, params, RIG, constraints=c)
    assert result.status in ("ok", "not_converged")
    k = result.k
    assert k.max() <= 3.0 + 1e-7 and np.abs(np.diff(k, 2)).max() <= 0.05 + 1e-7
    assert k.max() == pytest.approx(3.0, abs=1e-4)  # the bound binds: a real test
    interval, _ = fit_reml(trial, params, RIG, method="interval")
    assert interval.status == "ok" and interval.k_lo is None and interval.noise["sigma2"] > 0


# ---- the registry, the reports ------------------------------------------------------------------------------

def test_reml_is_the_default_and_fixed_stays_available():
    assert REGULARIZATION.defaults() == ("reml",)
    assert "fixed" in REGULARIZATION
    trial, _, params = model_trial(1e-4, seconds=1.0)
    problem = NMMProfileProblem(params, trial, ProfileConstraints(), k_start=2.0, filter_record=GRID)
    result = REGULARIZATION.create("reml").fit(problem, make_method("interval_slsqp"))
    assert result.message.startswith("unregularized") and result.k_lo is None
    with pytest.raises(ValueError, match="knot_steps"):
        RestrictedLikelihood(knot_steps=0)


def test_identifiable_comes_from_the_band_or_else_from_theta():
    k = np.array([1.0, 2.0, 3.0, 2.0])  # SD 0.71
    lo, hi = k - np.array([0.1, 0.9, 0.2, 2.0]), k + np.array([0.1, 0.9, 0.2, 2.0])
    np.testing.assert_array_equal(identifiable(k, lo, hi, np.zeros(4), 0.05), [True, False, True, False])
    np.testing.assert_array_equal(identifiable(k, None, None, np.array([0.0, 0.1, -0.2, 0.01]), 0.05),
                                  [False, True, True, False])


def test_recovery_scores_after_the_first_second_and_counts_the_band():
    trial, k_true, params = model_trial(1e-3, seconds=3.0)
    result, _ = fit_reml(trial, params, GRID)
    frame = profile_frame(result, trial)
    assert {"k_lo", "k_hi", "identifiable"} <= set(frame.columns)
    meta = {"subject": "K1", "trial": 1, "method": "full", "status": "ok"}
    row = recovery(frame, meta, pd.DataFrame({"k": k_true}), 0.05, skip_s=1.0)
    late = (np.abs(trial.theta) >= 0.05) & (trial.t >= 1.0)
    assert row["n_identifiable"] == int(late.sum())
    inside = (k_true >= frame.k_lo) & (k_true <= frame.k_hi)
    assert row["coverage"] == pytest.approx(float(inside[late].mean()))
    assert 0.0 <= row["coverage"] <= 1.0 and np.isfinite(row["corr_identifiable"])
    bad = recovery(frame, {**meta, "status": "not_converged"}, pd.DataFrame({"k": k_true}), 0.05)
    assert np.isnan(bad["coverage"]) and np.isnan(bad["corr"])


def test_a_linear_profile_uses_the_same_principle_and_its_band_covers():
    """A model linear in k(t) (an imposed-position trial's torque, tau = I alpha + B omega + k theta + T0): the
    REML weights, the fixed coefficients within their bands, k(t)'s band covering the truth on many seeds."""
    n = 500
    t = np.arange(n) * 0.02
    theta = 0.2 * np.sin(2 * np.pi * 0.5 * t) + 0.1 * np.sin(2 * np.pi * 1.3 * t)
    omega, alpha = np.gradient(theta, 0.02), np.gradient(np.gradient(theta, 0.02), 0.02)
    k_true = 3.0 + 1.0 * np.sin(2 * np.pi * 0.15 * t)
    cover, fixed_ok = [], []
    for seed in range(20):
        tau = 0.06 * alpha + 0.3 * omega + k_true * theta + 0.05 + np.random.default_rng(seed).normal(0, 0.01, n)
        prof = reml.linear_profile(theta, np.column_stack([alpha, omega, np.ones(n)]), tau, 0.01**2)
        seen = np.abs(theta) > 0.05
        cover.append(np.mean((k_true[seen] >= prof.k_lo[seen]) & (k_true[seen] <= prof.k_hi[seen])))
        fixed_ok.append(np.all(np.abs(prof.fixed - [0.06, 0.3, 0.05]) < 3 * prof.fixed_sd))
    assert 0.85 <= np.mean(cover) <= 0.995, np.mean(cover)
    assert np.mean(fixed_ok) >= 0.8
    with pytest.raises(ValueError, match="sigma2"):
        reml.linear_profile(theta, np.ones((n, 1)), theta, 0.0)


# ---- a weight held: the subject's torque noise ---------------------------------------------------------------

def _two_block_problem(seed: int = 0):
    """y = theta k(t) + w(t) + e with a smooth k and a ridge-penalized unknown torque w: the profile's two blocks."""
    rng = np.random.default_rng(seed)
    n = 300
    t = np.arange(n) * 0.02
    theta = 0.3 * np.sin(2 * np.pi * 0.7 * t)
    Phi, Phi_w = reml.spline_basis(n, 3).toarray(), reml.spline_basis(n, 4).toarray()
    A = np.column_stack([theta[:, None] * Phi, Phi_w])
    y = theta * (2.0 + np.sin(2 * np.pi * 0.2 * t)) + Phi_w @ rng.normal(0, 0.01, Phi_w.shape[1]) \
        + rng.normal(0.0, 0.005, n)
    D2 = reml.second_difference(n) @ reml.spline_basis(n, 3)
    mk, mw = Phi.shape[1], Phi_w.shape[1]
    blocks = [reml.Block("k", 0, mk, (D2.T @ D2).toarray(), mk - 2), reml.Block("w", mk, mk + mw, np.eye(mw), mw)]
    return A, y, blocks


def test_a_held_weight_stays_and_the_other_is_reml_given_it():
    """With the torque's weight held, the smoothness weight is the criterion's minimum over it alone (a grid
    search agrees), and the held weight is returned unchanged."""
    A, y, blocks = _two_block_problem()
    G, Aty, yty, s2 = reml.gram(A), A.T @ y, float(y @ y), 0.005**2
    held_w = 1.0 / 0.02**2
    fit, steps = reml.choose_weights(G, Aty, yty, s2, blocks, [1.0, held_w], held=(False, True), tol=1e-5,
                                     max_steps=60)
    assert fit.lam[1] == held_w and steps < 60
    grid = np.exp(np.linspace(np.log(fit.lam[0]) - 1.0, np.log(fit.lam[0]) + 1.0, 41))
    crit = [reml.solve(G, Aty, yty, s2, blocks, [lk, held_w]).criterion for lk in grid]
    assert abs(np.log(grid[int(np.argmin(crit))]) - np.log(fit.lam[0])) <= 0.06  # within one grid step
    g, _ = reml.gradient_hessian(fit, blocks)
    assert abs(g[0]) < 1e-4 * blocks[0].rank and abs(g[1]) > 1e-3  # k's balance holds, the torque's need not
    free, _ = reml.choose_weights(G, Aty, yty, s2, blocks, [1.0, held_w], tol=1e-5, max_steps=60)
    assert free.lam[1] != pytest.approx(held_w, rel=0.05)  # free, the torque's weight moves
    everything, n0 = reml.choose_weights(G, Aty, yty, s2, blocks, [3.0, held_w], held=(True, True))
    assert n0 == 0 and list(everything.lam) == [3.0, held_w]
    with pytest.raises(ValueError, match="flags"):
        reml.choose_weights(G, Aty, yty, s2, blocks, [1.0, held_w], held=(True,))


def test_a_held_torque_sd_reaches_the_noise_model_and_the_fit_reports_it():
    trial, k_true, params, _ = rig_trial()
    problem = NMMProfileProblem(params, trial, ProfileConstraints(), filter_record=RIG, k_start=2.0)
    model = problem.noise_model(RestrictedLikelihood(torque_sd=0.02), make_method("full"))
    assert model.held == (False, True) and model.lam[1] == pytest.approx(1.0 / 0.02**2)
    assert problem.noise_model(RestrictedLikelihood(), make_method("full")).held is None
    from profile_fits import fit_nmm

    from humanjoint.profiles.base import Smoothing

    result = fit_nmm("full", params, trial, filter_record=RIG, k_start=2.0,
                     smoothing=Smoothing(noise_model=model, regularized=True))
    assert result.status == "ok"
    assert result.noise["sigma_w_nm"] == pytest.approx(0.02, rel=1e-9)
    with pytest.raises(ValueError, match="torque"):
        RestrictedLikelihood(torque="session")
    with pytest.raises(ValueError, match="torque_sd"):
        RestrictedLikelihood(torque_sd=-1.0)


def test_the_subject_torque_noise_is_the_median_of_its_trials_own(monkeypatch, caplog):
    """A trial whose own estimate runs off (k flat, the torque explaining it) does not move the subject's;
    with a single estimate each trial keeps its own."""
    import logging
    from types import SimpleNamespace

    from humanjoint.workflow.stages import profiles as stage

    own = {1: 0.012, 2: 0.063, 3: 0.014, 4: float("nan")}
    seen = []

    def fake(path, nmm, csv, method, constraints, solver, steps, regularization, settings):
        seen.append((method, regularization, settings["torque"], settings["torque_sd"]))
        n = int(path)
        status = "ok" if np.isfinite(own[n]) else "diverged"
        return (SimpleNamespace(status=status, message="m"), {"sigma_w": own[n]},
                SimpleNamespace(subject="Q1", number=n))

    monkeypatch.setattr(stage, "fit_trial_profile", fake)
    d = {"regularization_settings": {"knot_steps": 3}, "solver": {}, "analysis_steps": 1000}
    log = logging.getLogger("t")
    with caplog.at_level(logging.INFO):
        sd = stage.subject_torque_sd(["1", "2", "3", "4"], "nmm", "csv", ProfileConstraints(), d, log)
    assert sd == pytest.approx(0.014)  # median of 0.012, 0.014, 0.063; the diverged trial has none
    assert all(s == ("full", "reml", "trial", None) for s in seen)
    assert "trial 04: no torque-noise estimate" in caplog.text
    assert stage.subject_torque_sd(["1"], "nmm", "csv", ProfileConstraints(), d, log) is None
