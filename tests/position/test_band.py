"""The position profile's band and the constant fit it rests on, on trials whose truth is known
(humanjoint/profiles/longrun.py, humanjoint/paradigms/impedance/background.py, docs/methods/position.md "The band")."""

from __future__ import annotations

import numpy as np
import pytest

from humanjoint import status as st
from humanjoint.io.position import PositionSettings, to_position_grid
from humanjoint.io.raw import RawTrial
from humanjoint.io.trial import Trial
from humanjoint.paradigms.impedance.constants import fit_constants
from humanjoint.paradigms.impedance.paradigm import ImpedanceParadigm
from humanjoint.profiles.longrun import long_run_factor
from humanjoint.synth.position import PositionTruth, generate_position_trial
from humanjoint.synth.position_rig import RigTruth, generate_rig_trial, truth_on_grid

PARADIGM = ImpedanceParadigm()
#: the coloured-noise trial's length [s]
DURATION_S = 10.0


def rig_grid_trial(kind: str, seed: int) -> tuple[Trial, object]:
    """A rig-generator trial of ``kind`` (:mod:`humanjoint.synth.position_rig`) on the 200 Hz grid, and its truth."""
    raw, ground = generate_rig_trial(RigTruth(kind=kind, duration_s=DURATION_S), seed)
    rec = RawTrial("rig.csv", "position", raw.time_s.to_numpy(), raw.theta_rad.to_numpy(), raw.torque_nm.to_numpy(),
                   np.zeros(len(raw)), RigTruth().rate_hz, has_target=False)
    trial = Trial.from_frame(to_position_grid(rec, PositionSettings()), {"subject": "R9", "task": "position",
                                                                         "trial": 1})
    return trial, ground


def test_the_long_run_factor_of_white_and_of_ar1_scores():
    rng = np.random.default_rng(2)
    white = rng.normal(size=20000)
    assert long_run_factor(white).factor == pytest.approx(1.0, abs=0.1)
    phi, ar = 0.5, np.zeros(20000)
    for i in range(1, ar.size):
        ar[i] = phi * ar[i - 1] + white[i]
    got = long_run_factor(ar)
    assert got.factor == pytest.approx((1 + phi) / (1 - phi), rel=0.1)  # the AR(1)'s spectrum at zero over its variance
    assert got.rho == pytest.approx(phi, abs=0.03) and 10 < got.lags < 100
    with pytest.raises(ValueError, match="finite vector"):
        long_run_factor(np.array([1.0, np.nan, 2.0, 3.0]))
    with pytest.raises(ValueError, match="lags must be"):
        long_run_factor(white, lags=0)


def test_a_coloured_noise_trials_band_covers_with_the_long_run_rule_and_not_with_white_noise():
    from dataclasses import replace

    from humanjoint.profiles.methods import make_method
    from humanjoint.profiles.regularization import Discrepancy

    # the rig generator (a second-order servo integrated exactly, 15 Hz coloured torque noise, a sensor pole):
    # k twelvefold within each 1.5 s cycle
    trial, ground = rig_grid_trial("cycle", 3)
    problem = PARADIGM.profile_problem(trial, fit_constants([trial]).values[0])
    full = make_method("full", {})
    smoothing = Discrepancy(noise="measured").choose(problem, full)  # one λ, two bands
    k_true = truth_on_grid(ground, trial.dt, trial.n).k.to_numpy()
    late = trial.t >= 1.0
    coverage, profiles = {}, {}
    for rule in ("long_run", "white"):
        profiles[rule] = profile = problem.fit(full, replace(smoothing, band=rule))
        assert profile.status == st.OK, profile.message
        inside = (k_true >= profile.k_lo) & (k_true <= profile.k_hi)
        coverage[rule] = float(inside[late].mean())
    assert 0.90 <= coverage["long_run"] <= 0.98
    assert coverage["white"] < 0.85
    assert np.array_equal(profiles["long_run"].k, profiles["white"].k)  # the rule widens the band, not the profile
    assert profiles["white"].noise == {}  # the white band records no factor
    assert profiles["long_run"].noise["band_factor"] > 1.5
    assert "long-run variance factor" in profiles["long_run"].message


def ramp_trial(seed: int) -> Trial:
    """An A4-like contraction (the cohort's generator): T0 0 -> 12 N m over 20 s, k = 25 + 7 T0, I 0.017."""
    truth = PositionTruth(stiffness={"shape": "ramp", "k0": 25.0, "gain": 7.0, "T0_nm": [0.0, 12.0]},
                          angles_rad=(0.05,), length_s=20.0, inertia=0.017, damping=0.7, reflex_gain=0.0)
    raw, _, _ = generate_position_trial("A9", truth, 1, seed)
    rec = RawTrial("a.csv", "position", raw.time_s.to_numpy(), raw.theta_rad.to_numpy(), raw.torque_nm.to_numpy(),
                   raw.target_rad.to_numpy(), truth.rate_hz, has_target=True)
    return Trial.from_frame(to_position_grid(rec, PositionSettings()), {"subject": "A9", "task": "position",
                                                                        "trial": 1})


@pytest.mark.parametrize("seed", [1, 2])
def test_the_constant_fit_recovers_the_inertia_of_a_contraction_ramp_with_a_moving_background(seed):
    trial = ramp_trial(seed)
    fit = fit_constants([trial])
    assert fit.values[0]["I"] == pytest.approx(0.017, rel=0.02)
    assert np.isfinite(fit.t0_knot_s[0]) and "T0(t) a cubic spline" in fit.message
    # one constant T0 leaves the drift to the other columns: the inertia is off by more than 10 %
    held = fit_constants([trial], background="constant")
    assert abs(held.values[0]["I"] / 0.017 - 1) > 0.10 and held.t0_knot_s == [float("inf")]
    with pytest.raises(ValueError, match="background must be one of"):
        fit_constants([trial], background="spline")


def test_the_coverage_measurement_scores_both_rules_on_rig_trials(tmp_path, monkeypatch):
    from humanjoint.benchmark import band_coverage as bc

    monkeypatch.setattr(bc, "RIG_SEEDS", (3,))
    monkeypatch.setattr(bc, "RIG_DURATION_S", 6.0)
    table = bc.band_coverage(tmp_path)  # no built cohort there: the rig trials alone
    assert sorted(table.subject) == ["rig-constant"] * 2 + ["rig-cycle"] * 2 + ["rig-ramp"] * 2
    assert (table.set == "rig").all() and sorted(table.I_refit) == [False] * 3 + [True] * 3
    assert (table.f > 1).all()  # the rig's torque noise is coloured
    # the same profile, one λ: the long-run band is the white one widened by sqrt(f)
    assert np.allclose(table.half_long_run, table.half_white * np.sqrt(table.f), rtol=0.05)
    assert (table.cov_long_run >= table.cov_white).all()


def test_the_whole_trial_window_refits_a_wrong_inertia_and_the_background_keeps_its_own():
    """Known answer: a rig trial (k constant) whose held I is 40 % larger than its constant fit's. Held, the
    error α ΔI lands on k(t); refitted by the whole-trial window, I comes back to what the data give (the
    constant fit's; the rig's sensor pole puts it 9 % above the generator's 0.017 kg m^2) and k(t) to its
    level, and T0 reports the background alone (the I correction is not T0)."""
    from humanjoint.profiles.methods import make_method
    from humanjoint.profiles.regularization import Discrepancy

    trial, _ = rig_grid_trial("constant", 4)
    values = dict(fit_constants([trial]).values[0])
    fitted_I, values["I"] = values["I"], 1.4 * values["I"]
    late = trial.t >= 1.0
    full = make_method("full", {})
    error, T0 = {}, {}
    for refit in (False, True):
        problem = PARADIGM.profile_problem(trial, values, refit_held=refit)
        profile = problem.fit(full, Discrepancy(noise="measured").choose(problem, full))
        assert profile.status == st.OK
        error[refit] = abs(np.median(profile.k[late]) / values["K"] - 1)  # the constant fit's K, its right I
        T0[refit] = np.asarray(profile.extras["T0"])
        if refit:
            assert profile.extras["held"]["I"] == pytest.approx(fitted_I, rel=0.01)
            assert "refitted with k(t): I" in profile.message
        else:
            assert profile.extras["held"] == {}
    assert error[True] < 0.01 and error[False] > 0.5  # held, α ΔI moves the level of k(t) far from K
    # T0 is the held constant plus the background spline in both: the inertia's correction is not in it
    assert np.ptp(T0[True] - T0[False]) < 0.05 * np.ptp(trial.D)
