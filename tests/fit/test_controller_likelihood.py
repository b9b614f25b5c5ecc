"""The likelihood scheme of the controller (criterion ``likelihood``, humanjoint/paradigms/nmm/controller.py) with
stubbed profiles whose REML criterion is a known function of the constants: Nelder-Mead finds its minimum, the
held-out trials decide whether it is kept, and a failed profile is no answer (docs/methods/controller.md)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from humanjoint.nmm import NMMParams
from humanjoint.paradigms.nmm.controller import (
    LIKELIHOOD_FREE,
    JointSettings,
    identify_by_likelihood,
    profile_criterion,
)

START = NMMParams(height_m=1.75, mass_kg=70.0)  # the model's defaults: Kp 6, Ki 8, Kd 0.6, G 1
#: the constants the stub's likelihood is highest at (the loop's gains, delays, weights)
BEST = {"Kp": 7.5, "Ki": 6.0, "Kd": 0.8, "tau_p": 0.12, "tau_v": 0.42, "w_p": 0.65, "w_v": 0.30}
SCALE = {"Kp": 1.0, "Ki": 1.0, "Kd": 0.1, "tau_p": 0.02, "tau_v": 0.04, "w_p": 0.05, "w_v": 0.05}


def _trials(n=4):
    return [SimpleNamespace(number=i + 1, subject="Q1") for i in range(n)]


def _criterion(params, best):
    return 1000.0 + 50.0 * sum(((getattr(params, k) * (params.G if k in ("Kp", "Ki", "Kd") else 1.0) - best[k])
                                / SCALE[k]) ** 2 for k in LIKELIHOOD_FREE)


def _stub(best_train, best_test, fail=()):
    """Training trials (1, 3) prefer ``best_train``, held-out ones (2, 4) ``best_test``; trials in ``fail`` fail."""
    calls = []

    def fit_profile(params, trial):
        calls.append(trial.number)
        if trial.number in fail:
            return SimpleNamespace(status="failed", noise={}, sse=float("inf"))
        best = best_train if trial.number % 2 else best_test
        return SimpleNamespace(status="ok", noise={"reml_criterion": _criterion(params, best)}, sse=1.0)

    return fit_profile, calls


def test_the_likelihood_finds_the_constants_its_profiles_prefer_and_the_held_out_trials_confirm():
    fit_profile, calls = _stub(BEST, BEST)
    result = identify_by_likelihood(START, _trials(), [], fit_profile,
                                    settings=JointSettings(criterion="likelihood", max_evals=600))
    assert result.best_round == 1 and result.params.G == 1.0
    for name, value in BEST.items():
        assert getattr(result.params, name) == pytest.approx(value, abs=0.1 * SCALE[name] * 10), name
    assert [row["kept"] for row in result.rounds] == [False, True]
    assert result.rounds[1]["heldout_sse"] < result.rounds[0]["heldout_sse"]  # the held-out criterion
    assert set(calls) == {1, 2, 3, 4}  # trained on 1 and 3, judged on 2 and 4


def test_constants_the_held_out_trials_do_not_confirm_are_not_kept():
    fit_profile, _ = _stub(BEST, {k: getattr(START, k) for k in LIKELIHOOD_FREE})  # held-out trials: the start
    result = identify_by_likelihood(START, _trials(), [], fit_profile,
                                    settings=JointSettings(criterion="likelihood", max_evals=200))
    assert result.best_round == 0 and result.params == START
    assert "step constants kept" in result.message
    assert result.rounds[1]["kept"] is False or not result.rounds[1]["kept"]


def test_a_failed_profile_is_no_likelihood():
    fit_profile, _ = _stub(BEST, BEST, fail=(2,))
    assert profile_criterion(START, _trials()[:1], fit_profile) < np.inf
    assert profile_criterion(START, _trials()[:2], fit_profile) == np.inf
    result = identify_by_likelihood(START, _trials(), [], fit_profile,
                                    settings=JointSettings(criterion="likelihood", max_evals=50))
    assert result.best_round == 0 and "not ok" in result.message


def test_one_trial_has_nothing_to_hold_out_and_settings_are_checked():
    fit_profile, _ = _stub(BEST, BEST)
    result = identify_by_likelihood(START, _trials(1), [], fit_profile)
    assert result.best_round == 0 and "held-out" in result.message
    with pytest.raises(ValueError, match="criterion"):
        JointSettings.from_config({"criterion": "aic"})
    with pytest.raises(ValueError, match="max_evals"):
        JointSettings.from_config({"max_evals": 3})


def test_the_step_trials_likelihood_prefers_their_own_controller_with_its_k0_and_b0_refitted():
    """Step trials made with one controller: its own constants (K0, B0 refitted from elsewhere) give the lower
    ``n log(SSE/n)`` than a controller with traded channel weights; the refit recovers K0 and B0."""
    from known_trials import BODY, model_trial, step_target

    from humanjoint.paradigms.nmm.controller import step_criterion

    truth = NMMParams(**BODY, K0=1.6, B0=0.35, Kp=8.0, Ki=9.0, Kd=0.9, tau_p=0.17, tau_v=0.45, w_p=0.70, w_v=0.25)
    steps = [model_trial(truth, np.zeros(200), step_target(200, 0.4, a), noise_sd=3e-4, seed=i, task="step",
                         number=i + 1) for i, a in enumerate([0.3, -0.3, 0.5, -0.5])]
    own, refit = step_criterion(truth.replace(K0=1.2, B0=0.5), steps)
    traded, _ = step_criterion(truth.replace(K0=1.2, B0=0.5, w_p=0.45, w_v=0.40), steps)
    assert own < traded - 100.0
    assert refit.K0 == pytest.approx(1.6, rel=0.05) and refit.B0 == pytest.approx(0.35, rel=0.1)
    assert step_criterion(truth, []) == (0.0, truth)
