"""Choices decided by held-out prediction (humanjoint/laws/decisions.py, docs/methods/decisions.md)."""

from __future__ import annotations

import numpy as np
import pytest
from known_trials import BODY

from humanjoint.io.trial import Trial
from humanjoint.laws.base import cv_folds, interpolation_folds
from humanjoint.laws.decisions import DECISION_COLUMNS, decision_table, held_out_folds, one_se_choice
from humanjoint.laws.library import Library
from humanjoint.laws.model import ControllerSettings, ScreenSettings, TrainingTrial, fit_law
from humanjoint.nmm import NMMParams, StiffnessLaw, simulate
from humanjoint.synth import signals as sig

#: a hidden law the project never tuned on (SI), with a term of each sign
HIDDEN = {"1": 1.8, "theta^2": 40.0, "D*theta": 5.0, "omega": -0.8}


def test_the_one_se_rule_takes_the_simplest_alternative_within_one_se_of_the_best():
    # the richest is best on average, but the simplest is within its standard error
    pick, means, ses = one_se_choice([[0.90, 0.92, 0.91], [0.91, 0.95, 0.90]], [0, 7])
    assert pick == 0 and means[1] > means[0] and means[0] >= means[1] - ses[1]
    # a clear winner is taken although it is the richer
    assert one_se_choice([[0.5, 0.52, 0.51], [0.9, 0.91, 0.92]], [0, 7])[0] == 1
    # an alternative whose fit failed on a fold is not taken while another has a score everywhere
    assert one_se_choice([[0.5, np.nan], [0.4, 0.41]], [0, 3])[0] == 1


def test_held_out_folds_leave_one_trial_out_or_stretches_of_a_single_trial(multisine_20s):
    _, D, dD, ddD = multisine_20s
    trials = [Trial(t=np.arange(1000) * 0.02, theta=np.zeros(1000), omega=np.zeros(1000), alpha=np.zeros(1000),
                    D=D, dD=dD, ddD=ddD, target=np.zeros(1000), subject="X", task="disturbance", number=i + 1)
              for i in range(3)]
    folds = held_out_folds(trials, skip_s=3.0)
    assert [f.test for f in folds] == [0, 1, 2] and all(f.test not in f.fit for f in folds)
    assert all(not f.test_mask[:150].any() and f.test_mask[150:].all() for f in folds)
    single = held_out_folds(trials[:1], skip_s=3.0)
    assert len(single) == 4
    tested = np.sum([f.test_mask for f in single], axis=0)
    assert np.all(tested[150:] == 1) and not tested[:150].any()  # every sample after skip_s held out once
    assert all(not (f.fit_masks[0] & f.test_mask).any() for f in single)


def test_interpolation_folds_never_score_an_input_outside_the_range_fitted():
    """A ramp through the angles: contiguous blocks hold out its ends (angles nothing else visits), the
    interpolation folds score only samples inside the range of the rest."""
    n = 2000
    theta_op = np.linspace(-0.2, 0.2, n)
    residual = np.random.default_rng(0).normal(size=n)
    for train, test in interpolation_folds(n, None, residual, theta_op[:, None]):
        assert test.any() and not (train & test).any()
        assert theta_op[train].min() <= theta_op[test].min() and theta_op[test].max() <= theta_op[train].max()
    blocked = cv_folds(n, None, residual)
    assert theta_op[blocked[0][1]].min() < theta_op[blocked[0][0]].min()  # the first block extrapolates


def test_decisions_csv_has_the_contract_s_columns():
    table = decision_table([{"choice": "controller.free", "alternative": "none", "score": 0.9, "score_se": 0.01,
                             "chosen": True, "rule": "one_se"}])
    assert tuple(table.columns) == DECISION_COLUMNS


def _subject(params: NMMParams, law: StiffnessLaw, n_trials: int, seed: int, clock: str):
    """Disturbance trials and two step trials of a subject with ``law``, read on the 50 Hz grid with
    encoder-sized angle noise. ``clock``: ``rig``, the model at 1 kHz, the law updated every 1 ms from signals
    20 ms old, as the synthetic rig runs it; ``pipeline``, the pipeline's NMM on the 50 Hz grid on its default
    law clock (docs/model.md, "The law's clock")."""
    h, rng = 0.001, np.random.default_rng(seed)
    t = np.arange(20000) * h
    g = slice(0, None, 20)

    def run(D, dD, ddD, target):
        if clock == "rig":
            res = simulate(params, D, target, dt=h, h=h, input_dt=h, stiffness=0.0, law=law,
                           law_signals=np.column_stack([D, dD, ddD]), law_delay=0.02)
            return res.ok, res.theta[g], res.omega[g], res.alpha[g], res.k[g]
        res = simulate(params, D[g], target[g], law=law, law_signals=np.column_stack([D[g], dD[g], ddD[g]]))
        return res.ok, res.theta, res.omega, res.alpha, res.k

    trials = []
    for number in range(1, n_trials + 1):
        D, dD, ddD = sig.multisine(t, (0.1, 2.0), 20, 1.2, rng)
        ok, theta, omega, alpha, k = run(D, dD, ddD, np.zeros_like(t))
        assert ok
        trial = Trial(t=t[g], theta=theta + rng.normal(0.0, 3e-4, theta.size), omega=omega, alpha=alpha, D=D[g],
                      dD=dD[g], ddD=ddD[g], target=np.zeros(1000), subject="X", task="disturbance", number=number,
                      synthetic=True)
        trials.append((trial, k))
    steps = []
    for number, amp in enumerate((0.3, -0.25), start=1):
        n = 4000
        target = np.where(np.arange(n) * h >= 0.9, amp, 0.0)
        zeros = np.zeros(n)
        ok, theta, omega, alpha, _ = run(zeros, zeros, zeros, target)
        steps.append(Trial(t=np.arange(200) * 0.02, theta=theta, omega=omega, alpha=alpha, D=np.zeros(200),
                           dD=np.zeros(200), ddD=np.zeros(200), target=target[g], subject="X", task="step",
                           number=number, synthetic=True))
    return trials, steps


@pytest.mark.slow
@pytest.mark.parametrize("clock", ["pipeline", "rig"])
def test_a_default_controller_subject_keeps_its_gain_and_its_law_s_signs(clock):
    """Known answer: a subject with the default controller and a hidden law, three training trials whose
    k(t) is the true one. On the pipeline's data the law is exactly representable; on the rig's (1 ms law
    updates, D exact between the 50 Hz samples) the pipeline's substep clock differs from the rig only by
    reading D linearly between samples. Either way freeing constants cannot predict the held-out trials
    better: the simplest alternative (none) is kept, or one with G within 3 % of the truth (printed with
    -s), and the law's terms keep their signs. (On the thesis's 20 ms hold the rig's data made the freed
    constants absorb the clocks' difference, G 7.6 % off.)"""
    params = NMMParams(**BODY)
    hidden = StiffnessLaw.from_dict(HIDDEN)
    trials, steps = _subject(params, hidden, 3, 3, clock)
    training = [TrainingTrial(params, trial, k, float(np.mean(k))) for trial, k in trials]
    fit = fit_law(training, library=Library(signals=("theta", "omega", "D"), max_degree=2),
                  screen=ScreenSettings(method="forward", options={"rule": "cv"}, skip_s=0.0, min_abs_theta_rad=0.0),
                  controller=ControllerSettings(free="auto", skip_s=0.0), steps=steps)
    table = decision_table(fit.decisions)
    controller = table[table.choice == "controller.free"]
    print(table[table.choice == "controller.free"].to_string())
    print("law:", fit.final.law.to_dict(), "constants:", fit.params)
    assert controller.chosen.sum() == 1 and len(controller) >= 2
    assert np.isfinite(controller.score).all() and (controller.score_se >= 0).all()
    chosen = controller[controller.chosen].iloc[0]
    best = controller.loc[controller.score.idxmax()]
    assert chosen.score >= best.score - best.score_se  # the one-SE rule
    G = params.G if fit.params is None else fit.params.G
    assert G == pytest.approx(params.G, rel=0.03)
    law = fit.final.law.to_dict()
    for term, coef in HIDDEN.items():
        assert term in law and np.sign(law[term]) == np.sign(coef), (term, law)


def test_the_summary_quotes_each_choice_taken(tmp_path):
    from humanjoint.workflow.stages.summary import decision_notes

    rows = [{"choice": "screen.size", "alternative": f"{n} terms", "score": -1.0 / n, "score_se": 0.01,
             "chosen": n == 2, "rule": "one_se"} for n in (1, 2, 3)]
    rows += [{"choice": "controller.free", "alternative": a, "score": s, "score_se": 0.001, "chosen": a == "none",
              "rule": "one_se"} for a, s in (("none", 0.99), ("auto: G", 0.98))]
    path = tmp_path / "decisions.csv"
    decision_table(rows).to_csv(path, index=False)
    notes = decision_notes(path)
    assert len(notes) == 2 and "2 terms" in notes[0] and "2 other sizes" in notes[0]
    assert "none" in notes[1] and "auto: G 0.98" in notes[1]
    assert decision_notes(tmp_path / "missing.csv") == []
