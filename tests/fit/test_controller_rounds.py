"""The round logic of the joint controller identification (humanjoint/paradigms/nmm/controller.py) with stubbed
profiles: a failed profile is retried or left out and written in the rounds' table, and the held-out step trials
veto a refit that predicts them worse (docs/methods/controller.md)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from known_laws import law_trial
from known_trials import BODY, model_trial, step_target

from humanjoint.nmm import NMMParams, StiffnessLaw
from humanjoint.paradigms.nmm.controller import JointSettings, identify_controller, step_guard_passes
from humanjoint.synth import signals as sig

#: the disturbance trials' controller; the step trials' (STEPS) differs in Kp only
TRUTH = NMMParams(**BODY, K0=1.4, B0=0.30, Kp=7.5)
STEPS = TRUTH.replace(Kp=6.0)
LAW = StiffnessLaw.from_dict({"1": 1.4, "D*theta": 2.0})
FAST = {"max_iter": 1, "candidates": ("Kp",), "delay_rounds": 1}


def _trials(controller: NMMParams):
    """Four 3 s disturbance trials under ``controller`` (and their true k), four step trials under STEPS."""
    t = np.arange(150) * 0.02
    trials, ks = [], {}
    for i in range(4):
        D, dD, ddD = sig.multisine(t, (0.1, 2.0), 10, 1.2, np.random.default_rng(30 + i))
        trial, k = law_trial(LAW, D, dD, ddD, controller, number=i + 1)
        trials.append(trial)
        ks[i + 1] = k
    steps = [model_trial(STEPS, np.zeros(150), step_target(150, 0.4, a), noise_sd=3e-4, seed=i, task="step",
                         number=i + 1)
             for i, a in enumerate([0.3, -0.3, 0.5, -0.5])]
    return trials, ks, steps


def _profiles(ks, failing=()):
    """A stub profile method: the true k of each trial, ``diverged`` for the trial numbers in ``failing``."""
    calls = []

    def fit(params, trial):
        calls.append(trial.number)
        if trial.number in failing:
            return SimpleNamespace(status="diverged", sse=float("inf"), k=None, B_steps=None)
        return SimpleNamespace(status="ok", sse=1e-6, k=ks[trial.number], B_steps=np.full(150, TRUTH.B0))
    fit.calls = calls
    return fit


def test_step_guard_rule():
    assert step_guard_passes([1.0, 1.0], [1.1, 1.1], 0.10)        # +10 %: at the tolerance, passes
    assert not step_guard_passes([1.0, 1.0], [1.1, 1.11], 0.10)   # +10.5 %: fails
    assert step_guard_passes([1.0, 1.0], [0.2, 0.3], 0.0)         # better always passes
    assert not step_guard_passes([1.0], [float("inf")], 10.0)     # a diverged step trial fails
    assert step_guard_passes([], [], 0.0)                         # nothing held out: nothing to guard by
    with pytest.raises(ValueError, match="failed_profile: 'skip'"):
        JointSettings.from_config({"failed_profile": "skip"})
    with pytest.raises(ValueError, match="step_tolerance"):
        JointSettings.from_config({"step_tolerance": -0.1})


@pytest.fixture(scope="module")
def same_controller():
    return _trials(STEPS)


def test_failed_profile_is_retried_and_written(same_controller):
    """Trial 1's profile fails; the retry's profile (the true k) is used and the row says so."""
    trials, ks, steps = same_controller
    start = STEPS.replace(Kp=5.0)  # off the truth, so that a refit has something to gain
    retry = _profiles(ks)
    result = identify_controller(start, trials, steps, _profiles(ks, failing={1}), retry_profile=retry,
                                 settings=JointSettings(**FAST))
    row = result.rounds[1]
    assert retry.calls == [1]
    assert row["retried"] == "1" and row["left_out"] == "" and "retried" in row["message"]
    assert result.best_round == 1 and result.params.Kp == pytest.approx(6.0, rel=0.02)


def test_failed_profile_left_out(same_controller):
    """No retry (or ``drop``): trial 1 is left out of the profile-held refit, the round still runs; with every
    training profile failing the round fails and stops, said so."""
    trials, ks, steps = same_controller
    start = STEPS.replace(Kp=5.0)
    for kwargs in ({"retry_profile": _profiles(ks, failing={1})}, {"settings": JointSettings(**FAST,
                                                                                             failed_profile="drop")}):
        settings = kwargs.pop("settings", JointSettings(**FAST))
        result = identify_controller(start, trials, steps, _profiles(ks, failing={1}), settings=settings, **kwargs)
        row = result.rounds[1]
        assert row["left_out"] == "1" and "left out" in row["message"]
        assert row["status"] != "failed" and np.isfinite(row["heldout_sse"])
    result = identify_controller(start, trials, steps, _profiles(ks, failing={1, 3}), settings=JointSettings(**FAST))
    assert result.best_round == 0 and result.rounds[1]["status"] == "failed"
    assert result.rounds[1]["left_out"] == "1 3" and "fewer than half" in result.message


def test_step_trials_veto_a_refit_they_contradict():
    """The disturbance trials' Kp (7.5) is not the step trials' (6.0): the refit lowers the held-out disturbance
    SSE but predicts the step trials worse (all of them, or with ``step_split`` the held-out half), so with the
    guard round 0 is kept; without it the round is."""
    trials, ks, steps = _trials(TRUTH)
    settings = {**FAST, "use_steps": False}
    free = identify_controller(STEPS, trials, steps, _profiles(ks), settings=JointSettings(**settings,
                                                                                          step_guard=False))
    assert free.best_round == 1 and free.params.Kp == pytest.approx(7.5, rel=0.02)
    guarded = identify_controller(STEPS, trials, steps, _profiles(ks), settings=JointSettings(**settings))
    row = guarded.rounds[1]
    assert guarded.best_round == 0 and guarded.params == STEPS
    assert row["heldout_gain"] > 0.5 and row["step_sse"] > 1.1 * guarded.rounds[0]["step_sse"]
    assert "step_tolerance" in guarded.message and guarded.rounds[0]["step_trials"] == "1 2 3 4"
    split = identify_controller(STEPS, trials, steps, _profiles(ks), settings=JointSettings(**settings,
                                                                                           step_split=True))
    assert split.best_round == 0 and split.rounds[0]["step_trials"] == "2 4"
