"""The screen's skip_s and sample rule decided by held-out prediction (humanjoint/laws/sample_decision.py)."""

from __future__ import annotations

import numpy as np
import pytest
from known_trials import BODY

from humanjoint.io.trial import Trial
from humanjoint.laws.decisions import decision_table
from humanjoint.laws.library import Library
from humanjoint.laws.model import ScreenSettings, TrainingTrial, fit_law
from humanjoint.nmm import NMMParams, StiffnessLaw, simulate
from humanjoint.synth import signals as sig

#: the hidden law (SI); the first seconds of each trial add a swing no law of the signals explains
HIDDEN = {"1": 1.8, "theta^2": 40.0, "D*theta": 5.0, "omega": -0.8}
SWING_NM_RAD, SWING_TAU_S = 6.0, 0.8


def _training(n_trials: int, seed: int) -> list[TrainingTrial]:
    """Trials on the 50 Hz grid whose true k(t) is the hidden law plus an early decaying swing; the
    profile handed to the screen is that true k(t) (a perfect Chapter 4 profile)."""
    rng = np.random.default_rng(seed)
    params, law = NMMParams(**BODY), StiffnessLaw.from_dict(HIDDEN)
    t = np.arange(1000) * 0.02
    swing = SWING_NM_RAD * np.exp(-t / SWING_TAU_S)
    out = []
    for number in range(1, n_trials + 1):
        D, dD, ddD = sig.multisine(t, (0.1, 2.0), 20, 1.2, rng)
        res = simulate(params, D, law=law, law_signals=np.column_stack([D, dD, ddD]), stiffness=swing)
        assert res.ok
        trial = Trial(t=t, theta=res.theta + rng.normal(0.0, 3e-4, t.size), omega=res.omega, alpha=res.alpha,
                      D=D, dD=dD, ddD=ddD, target=np.zeros(t.size), subject="X", task="disturbance",
                      number=number, synthetic=True)
        out.append(TrainingTrial(params, trial, res.k, float(np.mean(res.k))))
    return out


@pytest.mark.slow
def test_a_skip_that_keeps_an_early_swing_no_law_explains_predicts_worse_and_is_not_chosen():
    """Known answer: with skip_s 0 the screen and the refit fit the swing of the first seconds; the held-out
    trials (scored after the largest skip weighed) are predicted worse, so the 3 s skip is chosen and the
    law found is the hidden one."""
    training = _training(3, 11)
    fit = fit_law(training, library=Library(signals=("theta", "omega", "D"), max_degree=2),
                  screen=ScreenSettings(method="forward", options={"rule": "cv"}, skip_s=3.0, min_abs_theta_rad=0.0,
                                        samples="all"),
                  decide_samples={"skip_s": [0.0]})
    table = decision_table(fit.decisions)
    skip = table[table.choice == "screen.skip_s"].set_index("alternative")
    print(table.to_string())
    assert set(skip.index) == {"0 s", "3 s"} and skip.chosen.sum() == 1
    assert skip.loc["3 s", "chosen"] and skip.loc["0 s", "score"] < skip.loc["3 s", "score"]
    assert fit.screen_settings.skip_s == 3.0
    assert set(fit.final.law.terms) == set(HIDDEN)
    samples = table[table.choice == "screen.samples"]
    assert len(samples) == 1 and samples.rule.iloc[0] == "stated"


def test_without_alternatives_the_screen_runs_as_stated():
    from humanjoint.laws.sample_decision import decide_samples

    training = _training(1, 5)
    screen = ScreenSettings(method="forward", options={"rule": "cv"}, skip_s=3.0, min_abs_theta_rad=0.0,
                            samples="all")
    same, rows = decide_samples(training, screen, {}, ["1", "theta"], keep_constant=True, k_bounds=(0.0, 50.0),
                                nfev_per_term=5)
    assert same == screen and [r["rule"] for r in rows] == ["stated", "stated"]


def test_the_stated_setting_is_kept_unless_another_beats_it_by_more_than_the_paired_se():
    from humanjoint.laws.sample_decision import paired_choice

    # better on average through one fold only (the default cohort's model2 at 5 s): kept as stated
    assert paired_choice([[0.964, 0.775, 0.947, 0.944], [0.948, 0.874, 0.945, 0.942]], 0)[0] == 0
    # better in every fold by about the same: replaced
    assert paired_choice([[0.90, 0.80, 0.85], [0.93, 0.84, 0.88]], 0)[0] == 1
    # an alternative whose fit failed somewhere never replaces it
    assert paired_choice([[0.5, 0.5], [0.9, np.nan]], 0)[0] == 0
