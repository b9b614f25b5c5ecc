"""The controller identified together with k(t) (humanjoint/paradigms/nmm/controller.py) on a subject whose
delays, weights and gains are not the defaults, against its known constants and known k(t)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from known_laws import law_trial
from known_trials import BODY, model_trial, step_target

from humanjoint.nmm import NMMParams, StiffnessLaw
from humanjoint.paradigms.base import paradigm_for
from humanjoint.paradigms.nmm.constants import fit_trials
from humanjoint.paradigms.nmm.controller import JointSettings, identify_controller, split_trials
from humanjoint.paradigms.nmm.free import auto_free
from humanjoint.profiles.constraints import ProfileConstraints
from humanjoint.profiles.noise import FilterRecord
from humanjoint.synth import signals as sig

#: the first new subject of config/examples/own_controllers.yaml: every controller constant off the defaults
TRUTH = NMMParams(**BODY, K0=1.4, B0=0.30, G=1.0, Kp=7.5, Ki=6.0, Kd=0.8, tau_p=0.12, tau_v=0.42, w_p=0.65, w_v=0.30)
LAW = {"1": 2.0, "D*theta": 2.5, "omega^2": 0.4, "dD*theta": 0.3}
NOISE_RAD = 2e-4


def _subject(seconds: float, n_trials: int):
    n = int(round(seconds / 0.02))
    t = np.arange(n) * 0.02
    law = StiffnessLaw.from_dict(LAW)
    trials, ks = [], []
    for i in range(n_trials):
        D, dD, ddD = sig.multisine(t, (0.1, 2.0), 20, 1.2, np.random.default_rng(10 + i))
        trial, k = law_trial(law, D, dD, ddD, TRUTH, number=i + 1)
        noise = np.random.default_rng(50 + i).normal(0.0, NOISE_RAD, n)
        trials.append(dataclasses.replace(trial, theta=trial.theta + noise))
        ks.append(k)
    steps = [model_trial(TRUTH, np.zeros(200), step_target(200, 0.5, a), noise_sd=NOISE_RAD, seed=i, task="step",
                         number=i + 1) for i, a in enumerate([0.3, -0.3, 0.5])]
    return trials, ks, steps


def test_held_profile_lets_the_refit_find_the_controller():
    """With k(t) and B held at the truth, the disturbance trials alone give back a delay and a gain."""
    trials, ks, _ = _subject(6.0, 1)
    held = [{"stiffness": ks[0], "damping": TRUTH.B0}]
    start = TRUTH.replace(tau_p=0.15, Kp=6.0)
    fit = fit_trials(start, trials, free=("tau_p", "Kp"), held=held, delay_rounds=15)
    assert fit.ok, fit.message
    assert fit.values["tau_p"] == pytest.approx(0.12, abs=0.002)
    assert fit.values["Kp"] == pytest.approx(7.5, rel=0.03)
    with pytest.raises(ValueError, match="one \\(or None\\) per trial"):
        fit_trials(start, trials, free=("Kp",), held=[None, None])


def test_settings_and_split():
    with pytest.raises(ValueError, match="unknown settings \\['rounds'\\]"):
        JointSettings.from_config({"rounds": 3})
    with pytest.raises(ValueError, match="max_iter"):
        JointSettings.from_config({"max_iter": 0})
    trials, _, steps = _subject(2.0, 3)
    train, test = split_trials(trials[::-1])
    assert [t.number for t in train] == [1, 3] and [t.number for t in test] == [2]
    one = identify_controller(TRUTH, trials[:1], steps, lambda p, t: None)
    assert one.params is TRUTH and "no held-out trial" in one.message


def _profile(params, trial):
    return paradigm_for("disturbance").fit_profile(
        params, trial, "interval", ProfileConstraints(), {"max_iter": 20}, k_start=params.K0,
        regularization="reml", regularization_settings={"knot_steps": 3, "torque_knot_steps": 4, "level": 0.95},
        filter_record=FilterRecord(raw_rate_hz=50.0, cutoff_hz=None))


def _k_error(params, trials, ks) -> np.ndarray:
    """RMS of k - k_true per trial [N m/rad] after the first second."""
    return np.array([np.sqrt(np.mean((_profile(params, tr).k[50:] - k[50:]) ** 2)) for tr, k in zip(trials, ks)])


@pytest.mark.slow
def test_joint_identification_beats_the_step_constants():
    """Known answer: the joint constants predict the held-out trials better, their profiles are nearer the true
    k(t), and the constants the step trials got wrong move toward the truth (the loop gain G scales Kp, Ki, Kd,
    so the gains are compared as the products the loop sees)."""
    trials, ks, steps = _subject(8.0, 4)
    start = NMMParams(**BODY)
    step = fit_trials(start, steps, free=auto_free(start, steps))
    assert step.ok, step.message
    result = identify_controller(step.params, trials, steps, _profile, settings=JointSettings(max_iter=2))
    assert result.best_round >= 1, result.rounds
    assert result.rounds[result.best_round]["heldout_sse"] < 0.5 * result.rounds[0]["heldout_sse"]
    before, after = step.params, result.params
    e_step, e_joint = _k_error(before, trials, ks), _k_error(after, trials, ks)
    assert np.median(e_joint) < 0.7 * np.median(e_step), (e_step, e_joint)

    def gap(p, name):
        if name in ("Kp", "Ki", "Kd"):
            return abs(p.G * getattr(p, name) - TRUTH.G * getattr(TRUTH, name))
        return abs(getattr(p, name) - getattr(TRUTH, name))

    for name in ("Kp", "Kd", "tau_p", "tau_v"):
        assert gap(after, name) < gap(before, name), (name, getattr(before, name), getattr(after, name))
