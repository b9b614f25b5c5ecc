"""The measured torque noise and the discrepancy principle on rig-like trials whose truth is known."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import REALDATA

from humanjoint.io.position import PositionSettings, to_position_grid
from humanjoint.io.raw import RawTrial
from humanjoint.io.trial import Trial
from humanjoint.paradigms.impedance.constants import fit_constants
from humanjoint.paradigms.impedance.noise import MIN_WINDOW_S, SWITCHES, correlation_time, torque_noise, window_for
from humanjoint.paradigms.impedance.paradigm import ImpedanceParadigm
from humanjoint.paradigms.impedance.problem import PositionProblem
from humanjoint.synth.position_rig import RigTruth, generate_rig_trial, truth_on_grid

PARADIGM = ImpedanceParadigm()


def rig_profile(truth: RigTruth, seed: int = 3, noise: str | None = None):
    """A rig trial through the 200 Hz grid, the constant fit and the ``full`` profile with the discrepancy
    principle's σ² from ``noise``; (trial, profile, true k)."""
    raw, ground = generate_rig_trial(truth, seed)
    rec = RawTrial("rig.csv", "position", raw.time_s.to_numpy(), raw.theta_rad.to_numpy(), raw.torque_nm.to_numpy(),
                   np.zeros(len(raw)), truth.rate_hz, has_target=False)
    trial = Trial.from_frame(to_position_grid(rec, PositionSettings()), {"subject": "R9", "task": "position", "trial": 1})
    fit = fit_constants([trial])
    profile = PARADIGM.fit_profile(fit.values[0], trial, "full", regularization="discrepancy",
                                   regularization_settings={} if noise is None else {"noise": noise})
    return trial, profile, truth_on_grid(ground, trial.dt, trial.n).k.to_numpy()


@pytest.mark.parametrize("sd", [0.05, 0.4])
def test_the_estimate_recovers_a_known_white_noise_level_whatever_k_does(sd):
    rng = np.random.default_rng(5)
    n, dt = 12000, 0.005
    t = np.arange(n) * dt
    p = np.convolve(rng.choice([-0.02, 0.02], n), np.ones(4) / 4, mode="same")
    omega = np.gradient(p, dt)
    k = 50.0 + 45.0 * np.sin(2 * np.pi * t / 1.5)  # twelvefold within a cycle, no operating angle involved
    y = k * p + 0.7 * omega + rng.normal(0.0, sd, n)
    noise = torque_noise(p, omega, y, dt)
    # pooled over ~11 000 residual degrees of freedom the variance's relative SE is ~1.3 %
    assert noise.variance == pytest.approx(sd**2, rel=0.06)
    assert noise.dof == noise.windows * (100 - 4)


def test_the_window_spans_many_switches_of_the_perturbation():
    rng = np.random.default_rng(2)
    dt, clock = 0.005, 28  # a binary sequence switching every 140 ms, as the real ankle trials' does
    p = np.repeat(rng.choice([-0.02, 0.02], 2000), clock)
    # a random binary sequence's autocorrelation is the triangle 1 - lag / clock: one half at half a clock
    assert correlation_time(p, dt) == pytest.approx(0.5 * clock * dt, abs=2 * dt)
    assert window_for(p, dt) == pytest.approx(SWITCHES * correlation_time(p, dt))
    assert window_for(np.repeat(p[::clock], 2), dt) == MIN_WINDOW_S  # a fast sequence: the shortest window


def test_the_estimate_refuses_a_window_with_too_few_steps_and_an_unknown_source():
    x = np.ones(50)
    with pytest.raises(ValueError, match="window"):
        torque_noise(x, x, x, 0.005, window_s=0.01)
    rng = np.random.default_rng(1)
    problem = PositionProblem(rng.normal(size=400), rng.normal(size=400), rng.normal(size=400), np.zeros(400), 0.005,
                              0.5, 50.0, np.zeros(400))
    with pytest.raises(ValueError, match="operating_point, measured"):
        problem.noise_variance("spectrum")


def test_with_the_measured_noise_a_stiffness_changing_within_cycles_at_one_angle_is_not_flat():
    truth = RigTruth(kind="cycle", duration_s=20.0)
    trial, profile, k_true = rig_profile(truth, noise="measured")
    keep = (trial.t >= 1.0) & (trial.t <= trial.t[-1] - 1.0)
    k, k_true = profile.k[keep], k_true[keep]
    assert np.corrcoef(k, k_true)[0, 1] >= 0.95
    assert np.sqrt(np.mean((k - k_true) ** 2)) <= 0.25 * np.std(k_true)
    assert "local fits" in profile.message
    # the operating-point noise holds the whole variation: the profile is flat
    _, flat, _ = rig_profile(truth, noise="operating_point")
    assert np.ptp(flat.k[keep]) < 0.05 * np.ptp(k_true)


def test_a_stationary_rig_trial_stays_flat():
    truth = RigTruth(kind="constant", duration_s=20.0)
    trial, profile, _ = rig_profile(truth, noise="measured")
    k = profile.k[trial.t >= 1.0]
    q1, med, q3 = np.percentile(k, [25, 50, 75])
    assert med == pytest.approx(truth.k_constant, rel=0.05)
    assert (q3 - q1) / med < 0.10


@pytest.mark.skipif(not (REALDATA / "position" / "trial02.csv").exists(), reason="the real recordings are not here")
def test_a_stationary_real_trial_stays_flat_with_the_measured_noise(tmp_path):
    from humanjoint.paradigms.impedance.constants import ols_fit
    from humanjoint.workflow.stages.ingest import ingest_trial

    out = tmp_path / "trial02.parquet"  # the widest k(t) of the five with the measured noise
    ingest_trial(REALDATA / "position" / "trial02.csv", out, "position", metadata={"subject": "RK1", "trial": 2})
    trial = Trial.load(out)
    fit = fit_constants([trial])
    profile = PARADIGM.fit_profile(fit.values[0], trial, "full", regularization_settings={"noise": "measured"})
    assert "local fits" in profile.message
    k = profile.k[trial.t >= 1.0]
    q1, med, q3 = np.percentile(k, [25, 50, 75])
    assert med == pytest.approx(ols_fit(trial)["K"], rel=0.05)
    assert (q3 - q1) / med < 0.25


def _cycle_signals(sd: float, k_amplitude: float, seed: int = 5):
    rng = np.random.default_rng(seed)
    n, dt = 12000, 0.005
    t = np.arange(n) * dt
    p = np.convolve(rng.choice([-0.02, 0.02], n), np.ones(4) / 4, mode="same")
    omega = np.gradient(p, dt)
    k = 50.0 + k_amplitude * np.sin(2 * np.pi * t / 1.5)
    return p, omega, k * p + 0.7 * omega + rng.normal(0.0, sd, n), dt


def test_held_out_blocks_raise_the_local_degree_where_a_quadratic_misses_k_within_a_window():
    """Known answer: k twelvefold within each 1.5 s cycle, 1.2 s windows (a cohort trial's), white noise of SD
    0.05 N m. A quadratic in time misses the cycle within a window and its σ² comes out high; the degree that
    best predicts held-out blocks inside the windows is higher and its σ² the noise's."""
    from humanjoint.paradigms.impedance.noise import choose_degree

    p, omega, y, dt = _cycle_signals(0.05, 45.0)
    assert torque_noise(p, omega, y, dt, window_s=1.2, degree=2).variance > 1.3 * 0.05**2
    choice = choose_degree(p, omega, y, dt, 1.2)
    assert choice.degree >= 3 and sorted(choice.scores) == [2, 3, 4] and "held-out blocks" in choice.describe()
    best = min(choice.scores.values())
    assert choice.scores[choice.degree] - best <= choice.se[choice.degree]  # the one-SE rule
    assert all(choice.scores[d] - best > choice.se[d] for d in choice.scores if d < choice.degree)
    assert torque_noise(p, omega, y, dt, window_s=1.2, degree=choice.degree).variance == pytest.approx(0.05**2,
                                                                                                      rel=0.06)
    # a constant k: every degree holds it, the quadratic stays, and its σ² is the noise's
    p, omega, y, dt = _cycle_signals(0.05, 0.0)
    flat = choose_degree(p, omega, y, dt, 1.2)
    assert flat.degree == 2
    assert torque_noise(p, omega, y, dt, window_s=1.2, degree=flat.degree).variance == pytest.approx(0.05**2,
                                                                                                    rel=0.06)
    # the noise sources: measured keeps the quadratic, measured_degree chooses (here the quadratic stays)
    problem = PositionProblem(p, omega, y, y, dt, 0.7, 50.0, np.zeros(p.size), t0_knot_s=None)
    assert "degree-2" in problem.noise_variance("measured")[1] and "held-out" not in problem.noise_variance()[1]
    assert "held-out blocks" in problem.noise_variance("measured_degree")[1]
    with pytest.raises(ValueError, match="degrees must be"):
        choose_degree(p, omega, y, dt, 1.2, degrees=())
    with pytest.raises(ValueError, match="window"):
        choose_degree(p[:50], omega[:50], y[:50], dt, 0.03)  # 6 steps for 6 unknowns
