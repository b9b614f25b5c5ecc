"""Position laws: terms, the exact torque refit, the 3 % rule, scoring and leave-one-trial-out validation."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from conftest import EXACT

from humanjoint.laws.library import Library
from humanjoint.laws.position import fit_position_law, law_recovery
from humanjoint.laws.samples import SampleRule
from humanjoint.paradigms.impedance.law import (
    POSITION_SIGNAL_SET,
    PositionLaw,
    PositionLawError,
    PositionTraining,
    refit_law,
    score_law,
)
from humanjoint.synth.position import PositionTruth, position_truth_record
from humanjoint.validation.position import validate_position_model


def position_library(**limits) -> tuple[str, ...]:
    return Library(over=POSITION_SIGNAL_SET, **limits).terms


def test_terms_are_canonical_and_carry_their_units():
    over = POSITION_SIGNAL_SET
    assert over.canonical("theta_op*T0*theta_op") == "T0*theta_op^2"
    assert over.unit("T0") == "1/rad"
    assert over.unit("theta_op^2") == "N m/rad^3"
    with pytest.raises(PositionLawError, match="unknown signal 'D'"):
        over.parse("D*theta")
    library = position_library()
    assert library[0] == "1" and len(library) == len(set(library)) == 121
    assert position_library(max_degree=1) == ("1", "theta", "theta_op", "omega", "alpha", "T0")


def test_law_json_round_trip_and_clipping(tmp_path):
    law = PositionLaw(("1", "theta_op"), (100.0, 400.0), 0.0, 150.0)
    path = tmp_path / "law.json"
    path.write_text(json.dumps(law.to_dict()))
    again = PositionLaw.load(path, k_min=0.0, k_max=150.0)
    signals = np.array([[0.2, 0.2, 0, 0, 5.0], [-0.1, -0.1, 0, 0, 5.0]])
    np.testing.assert_allclose(again.raw(signals), [180.0, 60.0])
    np.testing.assert_allclose(again(signals), [150.0, 60.0])


def _training(exact_trials):
    from humanjoint.paradigms.impedance.constants import fit_constants

    trials = [t for t, _, _ in exact_trials]
    fit = fit_constants(trials)
    return [PositionTraining(t, EXACT.k(t.target), v["T0"]) for t, v in zip(trials, fit.values)]


def test_the_refit_is_exact_on_an_exact_model(exact_trials):
    training = _training(exact_trials)
    # k = 90 exp(4 theta_op) is no polynomial: a cubic in theta_op is close, a constant is far
    cubic = refit_law(["1", "theta_op", "theta_op^2", "theta_op^3"], training)
    const = refit_law(["1"], training)
    assert cubic.B == pytest.approx(EXACT.damping, rel=0.01) and cubic.inertia == pytest.approx(EXACT.inertia, rel=0.01)
    assert cubic.sse < 0.01 * const.sse
    np.testing.assert_allclose(cubic.offsets, [o["T0"] for _, _, o in exact_trials], atol=0.05)


def test_the_screen_and_the_three_percent_rule_keep_the_angle_terms(exact_trials):
    training = _training(exact_trials)
    fit = fit_position_law(training, library=position_library(max_degree=3),
                           samples=SampleRule("all", skip_s=0.5, stride_s=0.02))
    terms = set(fit.final.law.terms)
    assert terms <= {"1", "theta", "theta_op", "theta^2", "theta*theta_op", "theta_op^2", "theta^3",
                     "theta^2*theta_op", "theta*theta_op^2", "theta_op^3"}, terms
    assert len(terms) >= 2
    for item in training:
        score = score_law(fit.final.law, item, B=fit.final.B, inertia=fit.final.inertia)
        assert score["status"] == "ok" and score["vaf_law"] > 99 and score["improvement"] > 0.5
    truth = PositionTruth(**{**EXACT.__dict__})
    rows = law_recovery("m", "A9", fit.final.law, truth, {"B": fit.final.B, "I": fit.final.inertia},
                        [item.T0 for item in training])
    curve = rows[0]
    assert curve["kind"] == "curve" and curve["rmse_rel"] < 0.05 and curve["corr"] > 0.99
    assert {r["role"] for r in rows[1:]} <= {"constant", "angle"}
    record = position_truth_record("A9", truth, 3, [{"T0": 1.0}], 1)
    assert PositionTruth.from_config(record["position"]) == truth


def test_leave_one_trial_out_scores_the_trial_left_out(exact_trials):
    training = _training(exact_trials)
    terms = ["1", "theta_op", "theta_op^2", "theta_op^3"]
    fit = refit_law(terms, training)
    items = {("A9", t.trial.number): dataclasses.replace(t, k=None) for t in training}  # scored: no profile
    profiles = {("A9", t.trial.number): t for t in training}
    settings = {"library": position_library(max_degree=2), "samples": SampleRule("all", skip_s=0.5, stride_s=0.02)}
    default = validate_position_model("m", fit.law, fit.B, fit.inertia, items, list(items), profiles, settings)
    shown = list(dict.fromkeys(default.strategy))  # rescreen is opt-in; the halves score what they can cut
    assert shown[:2] == ["as_is", "leave_one_out"] and set(shown[2:]) <= {"halves", "halves_quadratic"}
    default = default[default.strategy.isin(["as_is", "leave_one_out"])].reset_index(drop=True)
    table = validate_position_model("m", fit.law, fit.B, fit.inertia, items, list(items), profiles, settings,
                                    strategies=["as_is", "leave_one_out", "rescreen"])
    assert list(dict.fromkeys(table.strategy)) == ["as_is", "leave_one_out", "rescreen"]
    assert table[table.strategy != "rescreen"].equals(default)
    for strategy in ("leave_one_out", "rescreen"):
        held = table[table.strategy == strategy]
        assert len(held) == 3 and (held.train == False).all() and (held.vaf_law > 99).all(), held  # noqa: E712
        assert (held.status == "ok").all()
    assert (table[table.strategy == "as_is"].train == True).all()  # noqa: E712
    # rescreen re-runs the method on the others' profiles: a flat k(t) has no angle term to find
    flat = {key: dataclasses.replace(t, k=np.full(t.trial.n, 120.0)) for key, t in profiles.items()}
    again = validate_position_model("m", fit.law, fit.B, fit.inertia, items, list(items), flat, settings,
                                    strategies=["rescreen", "refit_law"])  # refit_law: no impedance form, left out
    assert list(again.strategy) == ["rescreen"] * 3
    rescreened = table[table.strategy == "rescreen"]
    assert all(len(a.split()) < len(b.split()) for a, b in zip(again.terms, rescreened.terms))
    assert (again.vaf_law.to_numpy() < rescreened.vaf_law.to_numpy()).all()


def test_a_position_screen_can_read_its_profiles_band(exact_trials):
    training = _training(exact_trials)
    band = [dataclasses.replace(t, k_band=np.column_stack([t.k - 1.0, t.k + 1.0])) for t in training]
    library = position_library(max_degree=2)
    plain = fit_position_law(training, library=library, samples=SampleRule("all", skip_s=0.5, stride_s=0.02))
    banded = fit_position_law(band, library=library, samples=SampleRule("band", skip_s=0.5, stride_s=0.02))
    assert banded.n_samples == plain.n_samples  # a band of positive width everywhere keeps every sample
    with pytest.raises(ValueError, match="no k_lo, k_hi band; screen with samples: all"):
        fit_position_law(training, library=library, samples=SampleRule("band"))
    with pytest.raises(ValueError, match="abs_theta reads an angle"):
        fit_position_law(training, library=library, samples=SampleRule("abs_theta"))
