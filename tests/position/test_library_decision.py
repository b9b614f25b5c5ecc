"""An imposed-position model's library decided by held-out prediction (humanjoint/laws/position_decision.py)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import position_trial

from humanjoint.laws.decisions import decision_table
from humanjoint.laws.library import Library
from humanjoint.laws.position import fit_position_law
from humanjoint.laws.position_decision import library_folds
from humanjoint.laws.samples import SampleRule
from humanjoint.paradigms.impedance.constants import fit_constants, perturbation
from humanjoint.paradigms.impedance.law import POSITION_SIGNAL_SET, PositionLaw, PositionTraining, score_law
from humanjoint.synth.position import PositionTruth

#: a ramp-and-hold ankle whose stiffness rises about fivefold with the angle (90 exp(4 θ_op): 40 -> 200 N m/rad)
RAMP_AND_HOLD = PositionTruth(reflex_gain=0.0, angles_rad=(-0.2, -0.1, 0.0, 0.1, 0.2) * 2, hold_s=2.0, ramp_s=0.5)


def _halves():
    trial, _, _ = position_trial(RAMP_AND_HOLD, 1, seed=7)
    half = trial.n // 2
    items = []
    for rows in (np.arange(trial.n) < half, np.arange(trial.n) >= half):
        part = type(trial)(**{k: getattr(trial, k)[rows] for k in ("t", "theta", "omega", "alpha", "D", "dD",
                                                                    "ddD", "target")},
                           subject=trial.subject, task=trial.task, number=trial.number)
        T0 = fit_constants([part]).values[0]["T0"]
        items.append(PositionTraining(part, RAMP_AND_HOLD.k(part.target), T0))
    return items


def _quadratic_ols(item: PositionTraining) -> tuple[PositionLaw, float, float]:
    """The baseline a user would write: k a quadratic in θ_op, with B, I and T0, by least squares on the torque."""
    trial, p = item.trial, perturbation(item.trial)
    op = trial.target
    X = np.column_stack([p, p * op, p * op ** 2, trial.omega, trial.alpha, np.ones(trial.n)])
    coef, *_ = np.linalg.lstsq(X, trial.D, rcond=None)
    return PositionLaw(("1", "theta_op", "theta_op^2"), tuple(coef[:3]), 0.0, 1000.0), float(coef[3]), float(coef[4])


def test_a_single_trial_s_folds_score_only_inside_the_angles_fitted():
    train, _ = _halves()
    folds = library_folds([train])
    assert len(folds) >= 3
    for fitted, held, _ in folds:
        (fit_item,) = fitted
        assert held.trial.n > 0 and fit_item.trial.n + held.trial.n <= train.trial.n
        assert fit_item.trial.target.min() <= held.trial.target.min()
        assert held.trial.target.max() <= fit_item.trial.target.max()


@pytest.mark.slow
def test_the_library_decided_on_half_a_ramp_and_hold_trial_beats_a_quadratic_on_the_other_half():
    """Known answer: the stiffness follows the angle. The library is weighed on interpolation folds of the
    first half (decisions.csv rows), and the law found there predicts the second half's torque at least as
    well as a quadratic k(θ_op) fitted by least squares on the first half, scored the same way."""
    train, test = _halves()
    library = Library(over=POSITION_SIGNAL_SET, max_degree=3)
    fit = fit_position_law([train], library=library, samples=SampleRule("all", skip_s=0.5, stride_s=0.02),
                           decide_signals=[["theta_op"], ["theta_op", "T0"]])
    table = decision_table(fit.decisions)
    print(table.to_string())
    assert len(table) == 3 and table.chosen.sum() == 1 and np.isfinite(table.score).all()
    assert table.rule.str.contains("interpolation folds").all()
    assert any("theta_op" in term for term in fit.final.law.terms)
    law_score = score_law(fit.final.law, test, B=fit.final.B, inertia=fit.final.inertia)
    quad, B, inertia = _quadratic_ols(train)
    quad_score = score_law(quad, test, B=B, inertia=inertia)
    print("law", fit.final.law.to_dict(), law_score["improvement"], "quadratic", quad_score["improvement"])
    assert law_score["improvement"] >= quad_score["improvement"] - 1e-3
    assert law_score["improvement"] > 0.5
