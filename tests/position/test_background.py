"""The background torque T0(t) of position profiles (humanjoint/paradigms/impedance/background.py) on trials whose
truth is known: a contraction ramp, a stationary trial, and the stationary real ankle trials."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from conftest import REALDATA
from scipy import sparse

from humanjoint import status as st
from humanjoint.io.position import PositionSettings, to_position_grid
from humanjoint.io.raw import RawTrial
from humanjoint.io.trial import Trial
from humanjoint.paradigms.impedance.background import SHARE_MAX, choose_knots, perturbation_share, spline_basis
from humanjoint.paradigms.impedance.banded import solve_window
from humanjoint.paradigms.impedance.constants import fit_constants, vaf
from humanjoint.paradigms.impedance.noise import measured_variance
from humanjoint.paradigms.impedance.paradigm import ImpedanceParadigm
from humanjoint.paradigms.impedance.report import background_summary, share_in_band
from humanjoint.synth.position_rig import RigTruth, generate_rig_trial, truth_on_grid

PARADIGM = ImpedanceParadigm()


def rig_grid(kind: str, duration_s: float = 20.0, seed: int = 3):
    """A rig trial on the 200 Hz grid (the analysis trial's table), its raw-rate truth and its RigTruth."""
    truth = RigTruth(kind=kind, duration_s=duration_s)
    raw, ground = generate_rig_trial(truth, seed)
    rec = RawTrial("rig.csv", "position", raw.time_s.to_numpy(), raw.theta_rad.to_numpy(), raw.torque_nm.to_numpy(),
                   np.zeros(len(raw)), truth.rate_hz, has_target=False)
    return to_position_grid(rec, PositionSettings()), ground, truth


def rig(kind: str, duration_s: float = 20.0, seed: int = 3):
    """A rig trial on the 200 Hz grid, its constant fit and its truth on the grid."""
    grid, ground, truth = rig_grid(kind, duration_s, seed)
    trial = Trial.from_frame(grid, {"subject": "R9", "task": "position", "trial": 1})
    return trial, fit_constants([trial]).values[0], truth_on_grid(ground, trial.dt, trial.n), truth


def inner(trial):
    return (trial.t >= 1.0) & (trial.t <= trial.t[-1] - 1.0)


@pytest.fixture(scope="module")
def ramp():
    return rig("ramp")


def test_a_contraction_ramp_goes_to_T0_and_k_follows_its_truth(ramp):
    trial, constants, truth, _ = ramp
    profile = PARADIGM.fit_profile(constants, trial, "full", regularization_settings={"noise": "measured"})
    assert profile.status == st.OK, profile.message
    keep = inner(trial)
    k, k_true = profile.k[keep], truth.k.to_numpy()[keep]
    assert np.corrcoef(k, k_true)[0, 1] >= 0.95
    assert np.sqrt(np.mean((k - k_true) ** 2)) <= 0.25 * np.std(k_true)
    # T0(t) follows the 0 -> 12 N m ramp (its truth) to a few per cent of its range
    T0, T0_true = profile.extras["T0"][keep], truth.T0.to_numpy()[keep]
    assert np.sqrt(np.mean((T0 - T0_true) ** 2)) <= 0.03 * np.ptp(T0_true)
    assert math.isfinite(profile.extras["T0_knot_s"]) and "T0(t) a cubic spline" in profile.message
    assert vaf(trial.D, profile.model) > 99.0


def test_with_T0_held_at_one_constant_the_ramp_bends_k_and_swells_the_noise(ramp):
    trial, constants, truth, _ = ramp
    held = PARADIGM.profile_problem(trial, constants, t0_knot_s=None)
    free = PARADIGM.profile_problem(trial, constants)
    # the drift is not noise when the profile's T0(t) holds it: the ramp's noise is the stationary trial's
    stationary = PARADIGM.profile_problem(*rig("constant")[:2])
    assert measured_variance(free)[0] == pytest.approx(measured_variance(stationary)[0], rel=0.1)
    assert measured_variance(held)[0] > 20 * measured_variance(free)[0]
    assert measured_variance(free, "local")[0] == pytest.approx(measured_variance(free)[0], rel=0.15)


def test_a_stationary_rig_trial_keeps_one_constant_background_and_a_flat_k():
    trial, constants, _, truth = rig("constant")
    profile = PARADIGM.fit_profile(constants, trial, "full", regularization_settings={"noise": "measured"})
    assert profile.status == st.OK
    assert profile.extras["T0_knot_s"] == math.inf
    assert np.ptp(profile.extras["T0"]) < 1e-9
    assert profile.extras["T0"][0] == pytest.approx(truth.background_nm, abs=0.05)
    k = profile.k[trial.t >= 1.0]
    q1, med, q3 = np.percentile(k, [25, 50, 75])
    assert med == pytest.approx(truth.k_constant, rel=0.05)
    assert (q3 - q1) / med < 0.10


def test_the_interval_method_holds_the_choices_T0_and_follows_the_ramp(ramp):
    trial, constants, truth, _ = ramp
    profile = PARADIGM.fit_profile(constants, trial, "interval", regularization_settings={"noise": "measured"})
    keep = inner(trial)
    assert profile.status == st.OK
    assert np.corrcoef(profile.k[keep], truth.k.to_numpy()[keep])[0, 1] >= 0.9
    assert np.sqrt(np.mean((profile.extras["T0"] - truth.T0.to_numpy())[keep] ** 2)) <= 0.03 * 12.0


def test_the_choice_keeps_a_constant_background_constant_and_follows_a_slow_one():
    rng = np.random.default_rng(4)
    n, dt = 6000, 0.005
    t = np.arange(n) * dt
    p = np.repeat(rng.choice([-0.02, 0.02], n // 2), 2)
    omega = np.gradient(p, dt)
    base = 60.0 * p + 0.5 * omega + rng.normal(0.0, 0.3, n)
    flat = choose_knots(p, omega, base, dt, 0.5)
    assert flat.knot_s == math.inf and np.ptp(flat.offset) == 0.0
    slow = choose_knots(p, omega, base + 3.0 * np.sin(2 * np.pi * t / 15.0), dt, 0.5)
    assert slow.knot_s <= 8.0
    assert np.sqrt(np.mean((slow.offset - 3.0 * np.sin(2 * np.pi * t / 15.0)) ** 2)) < 0.15
    assert len(slow.held_out_sse) == len(slow.candidates)


def test_a_spline_that_would_span_much_of_a_slow_perturbation_is_not_tried():
    rng = np.random.default_rng(6)
    n, dt = 12000, 0.005
    fast = np.repeat(rng.choice([-0.02, 0.02], n // 2), 2)
    slow = np.repeat(rng.choice([-0.02, 0.02], n // 28 + 1), 28)[:n]  # a switch every 140 ms
    assert perturbation_share(fast, spline_basis(n, dt, 1.0)) < SHARE_MAX
    assert perturbation_share(slow, spline_basis(n, dt, 1.0)) > SHARE_MAX
    choice = choose_knots(slow, np.gradient(slow, dt), 80.0 * slow + rng.normal(0, 0.3, n), dt, 4.0)
    assert 1.0 in choice.excluded and 1.0 not in choice.candidates and math.inf in choice.candidates
    assert choose_knots(fast, np.gradient(fast, dt), 80.0 * fast, dt, 0.5).excluded == ()  # a fast one: all tried
    assert "not tried" in choice.describe()


def test_the_banded_solve_with_a_background_spline_is_the_least_squares_solution():
    rng = np.random.default_rng(8)
    n, lam, dt = 120, 3.0, 0.05
    p, w = rng.normal(size=n), rng.normal(size=n)
    groups = np.repeat(np.arange(3), 40)
    F = spline_basis(n, dt, 2.0)
    c_true = rng.normal(size=F.shape[1])
    y = 40 * p + 0.5 * w + F @ c_true + 0.01 * rng.normal(size=n)
    got = solve_window(p, w, y, lam, groups, basis=F)
    # dense normal equations of |y - p k - w B_g - F c|^2 + lam |D k|^2
    Cb = np.zeros((n, 3))
    Cb[np.arange(n), groups] = w
    X = np.column_stack([np.diag(p), Cb, F.toarray()])
    D = np.diff(np.eye(n), axis=0)
    P = np.zeros((X.shape[1], X.shape[1]))
    P[:n, :n] = lam * D.T @ D
    x = np.linalg.solve(X.T @ X + P, X.T @ y)
    assert np.allclose(got.k, x[:n], atol=1e-6) and np.allclose(got.B, x[n:n + 3], atol=1e-6)
    assert np.allclose(got.free, x[n + 3:], atol=1e-6)
    assert np.allclose(got.offset(), F @ x[n + 3:], atol=1e-6)
    # its H^-1 is the inverse of the normal matrix, and the Hessian handed to the solver libraries the matrix
    H = X.T @ X + P
    e = rng.normal(size=H.shape[0])
    assert np.allclose(got.inverse.solve(e), np.linalg.solve(H, e), atol=1e-6)
    assert np.allclose(sparse.csc_matrix(got.hessian_of()).toarray(), H, atol=1e-8)


def test_a_binding_constraint_is_met_with_the_background_spline_free():
    from humanjoint.profiles.constraints import Constraints

    trial, constants, _, _ = rig("ramp", duration_s=6.0)
    cap = Constraints(k_min=0.0, k_max=105.0, B_min=0.0, B_max=20.0)  # the ramp's k reaches ~109 N m/rad
    profile = PARADIGM.fit_profile(constants, trial, "full", cap, regularization="fixed",
                                   regularization_settings={"weight": 1e4})
    assert profile.status == st.OK, profile.message
    assert profile.k.max() <= 105.0 + 1e-6 and np.sum(profile.k > 104.9) > 20  # the cap binds
    # the background still follows the ramp: the cap is taken by k, not by T0
    assert np.ptp(profile.extras["T0"][inner(trial)]) > 10.0


def test_the_trial_tables_background_columns():
    import pandas as pd

    frame = pd.DataFrame({"t": np.arange(400) * 0.005, "T0": np.linspace(0.0, 4.0, 400),
                          "torque_data": np.sin(np.arange(400)), "torque_model": np.sin(np.arange(400))})
    frame.attrs["T0_knot_s"] = 8.0
    got = background_summary(frame)
    assert got["T0_knot_s"] == 8.0 and got["vaf_full"] == pytest.approx(100.0)
    assert got["T0_full_range"] == pytest.approx(4.0 * (frame.t.iloc[-1] - 1.0) / frame.t.iloc[-1], rel=1e-2)
    assert all(np.isnan(v) for v in background_summary(None).values())


def test_the_share_of_a_profile_whose_band_holds_the_constant_K():
    t = np.arange(1000) * 0.005  # 5 s at 200 Hz; the first second is left out
    k = np.where(t < 3.0, 50.0, 70.0)  # a step of 20 N m/rad at 3 s
    frame = pd.DataFrame({"t": t, "k": k, "k_lo": k - 5.0, "k_hi": k + 5.0})
    late = t >= 1.0
    assert share_in_band(frame, 52.0) == pytest.approx(np.mean(t[late] < 3.0))  # inside before the step only
    assert share_in_band(frame, 60.0) == 0.0  # between the two levels: in neither band
    frame.loc[:, ["k_lo", "k_hi"]] = np.column_stack([np.full_like(t, 40.0), np.full_like(t, 80.0)])
    assert share_in_band(frame, 60.0) == 1.0  # a band wider than the step holds the constant throughout
    assert np.isnan(share_in_band(None, 60.0)) and np.isnan(share_in_band(frame.drop(columns="k_lo"), 60.0))
    assert np.isnan(share_in_band(frame, float("nan")))


@pytest.mark.skipif(not (REALDATA / "position" / "trial01.csv").exists(), reason="the real recordings are not here")
@pytest.mark.parametrize("number", [1, 2, 3, 4, 5])
def test_the_stationary_real_trials_stay_flat_with_a_background_spline(number, tmp_path):
    from humanjoint.paradigms.impedance.constants import ols_fit
    from humanjoint.workflow.stages.ingest import ingest_trial

    out = tmp_path / f"trial{number:02d}.parquet"
    ingest_trial(REALDATA / "position" / f"trial{number:02d}.csv", out, "position",
                 metadata={"subject": "RK1", "trial": number})
    trial = Trial.load(out)
    profile = PARADIGM.fit_profile(fit_constants([trial]).values[0], trial, "full",
                                   regularization_settings={"noise": "measured"})
    assert profile.status == st.OK
    k = profile.k[trial.t >= 1.0]
    q1, med, q3 = np.percentile(k, [25, 50, 75])
    assert med == pytest.approx(ols_fit(trial)["K"], rel=0.05)
    assert (q3 - q1) / med <= 0.25


@pytest.mark.parametrize("kind", ["ramp", "constant"])
def test_the_position_stage_writes_T0_and_its_knot_spacing(kind, tmp_path):
    from humanjoint.io.trials import read_table
    from humanjoint.paradigms.impedance.constants import constants_table
    from humanjoint.paradigms.impedance.report import trial_table_rows
    from humanjoint.workflow.atomic import write_table
    from humanjoint.workflow.stages.position import run_position_profile

    grid, _, _ = rig_grid(kind, duration_s=8.0)
    write_table(grid, tmp_path / "trial01.parquet", {"subject": "R9", "task": "position", "trial": 1})
    trial = Trial.load(tmp_path / "trial01.parquet")
    fit = fit_constants([trial])
    constants_table("R9", fit, "subject", False).to_csv(tmp_path / "constant.csv", index=False)
    run_position_profile(tmp_path / "trial01.parquet", tmp_path / "constant.csv", "full", {},
                         tmp_path / "full.parquet", tmp_path / "row.json")
    profile, meta = read_table(tmp_path / "full.parquet")
    assert "T0" in profile and np.all(np.isfinite(profile["T0"]))
    assert (meta["T0_knot_s"] == math.inf) == (kind == "constant")
    assert meta["band_factor"] > 1.0  # the rig's coloured torque noise widens the band
    profile.attrs["T0_knot_s"] = meta["T0_knot_s"]
    from humanjoint.paradigms.impedance.constants import fit_constants as refit
    from humanjoint.paradigms.impedance.reflex import ReflexSpec

    rows = trial_table_rows("R9", True, "ankle", [trial], pd.read_csv(tmp_path / "constant.csv"), {1: profile},
                            refit([trial], reflex=ReflexSpec()))
    assert rows[0]["T0_knot_s"] == meta["T0_knot_s"]
    assert (rows[0]["T0_full_range"] > 5.0) == (kind == "ramp")


def test_the_knot_choices_held_out_sums_are_scipy_sparses_to_the_bit():
    from humanjoint.paradigms.impedance.compiled import fold_grams, fold_residuals

    rng = np.random.default_rng(11)
    n, dt = 4000, 0.005
    p, omega, y = rng.normal(0, 0.02, n), rng.normal(0, 0.3, n), rng.normal(0, 1.0, n)
    X = sparse.hstack([sparse.diags(p) @ spline_basis(n, dt, 0.5), sparse.csr_matrix(omega[:, None]),
                       spline_basis(n, dt, 4.0)], format="csr")  # the choice's design: p N_k, ω, the T0 spline
    fold = (np.arange(n) // 50) % 4
    grams, moments = fold_grams(X.indptr, X.indices, X.data, X.shape[1], y, fold, 4)
    assert np.array_equal(grams[0], (X.T @ X).toarray()) and np.array_equal(moments[0], X.T @ y)
    coef = rng.normal(size=X.shape[1])
    for f in range(4):
        out = fold == f
        Xo = X[out]
        assert np.array_equal(grams[f + 1], (Xo.T @ Xo).toarray())
        assert np.array_equal(moments[f + 1], Xo.T @ y[out])
        assert np.array_equal(fold_residuals(X.indptr, X.indices, X.data, np.flatnonzero(out), y, coef),
                              y[out] - Xo @ coef)
