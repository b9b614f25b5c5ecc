"""The mixed model separates a term two subjects share from one they do not."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from humanjoint.io.trial import Trial
from humanjoint.nmm import NMMParams, StiffnessLaw, simulate
from humanjoint.validation.mixed import compare_with_truth, mixed_effects, projected_truth, stack_samples

LAWS = {"A": {"1": 1.5, "theta^2": 6.0, "D": 0.5}, "B": {"1": 1.5, "theta^2": 1.0, "D": 0.5}}


def _pairs():
    pairs = []
    rng = np.random.default_rng(11)
    t = np.arange(600) * 0.02
    for subject, law in LAWS.items():
        for n in range(1, 5):
            D = sum(np.sin(2 * np.pi * f * t + rng.uniform(0, 6.3)) / np.sqrt(f) for f in np.linspace(0.2, 1.5, 8))
            D *= 1.2 / np.abs(D).max()
            dD = np.gradient(D, 0.02)
            res = simulate(NMMParams(), D, law=StiffnessLaw.from_dict(law), law_signals=np.column_stack([D, dD, dD]))
            trial = Trial(t=t, theta=res.theta, omega=res.omega, alpha=res.alpha, D=D, dD=dD, ddD=dD,
                          target=np.zeros(t.size), subject=subject, task="disturbance", number=n, synthetic=True)
            k = res.k + rng.normal(0, 0.05, t.size)  # a profile's small error
            pairs.append((trial, pd.DataFrame({"t": t, "k": k})))
    return pairs


def test_shared_terms_are_general_and_the_differing_one_specific():
    terms = ["1", "theta^2", "D"]
    data = stack_samples(_pairs(), terms, min_abs_theta=0.02, t_min=1.0, stride=3)
    table = compare_with_truth(mixed_effects(data, terms), LAWS)
    verdict = table.groupby("term").verdict.first().to_dict()
    assert verdict == {"1": "general", "theta^2": "subject-specific", "D": "general"}
    assert table.agrees.all()
    a = table[(table.term == "theta^2") & (table.subject == "A")].coefficient.iloc[0]
    assert abs(a - 6.0) < 0.5


def test_identifiable_samples_come_from_the_profile_column():
    """``samples="identifiable"`` keeps the samples the profile marks so (after ``t_min``), whatever |theta|."""
    pairs = _pairs()[:2]
    marked = []
    for trial, profile in pairs:
        mask = np.zeros(trial.n, dtype=bool)
        mask[100:400] = True
        marked.append((trial, profile.assign(identifiable=mask)))
    data = stack_samples(marked, ["1"], min_abs_theta=10.0, t_min=1.0, stride=1, samples="identifiable")
    assert len(data) == 2 * 300  # steps 100-399 (all after 1 s), none by the impossible |theta| threshold
    assert stack_samples(marked, ["1"], min_abs_theta=10.0, t_min=1.0, stride=1).empty
    with pytest.raises(ValueError, match="identifiable"):
        stack_samples(pairs, ["1"], min_abs_theta=0.05, t_min=1.0, stride=1, samples="identifiable")


def test_a_hidden_term_outside_the_model_moves_the_projected_truth_not_the_law_inside_it():
    """Subject A's θ² is not among the model's terms: its projection lands on the constant (θ² > 0 on average);
    subject B's law lies within the terms, so its projection is its own law."""
    pairs = _pairs()
    terms = ["1", "D"]
    laws = {"A": LAWS["A"], "B": {"1": 1.5, "D": 0.5}}
    selection = {"min_abs_theta": 0.02, "t_min": 1.0, "stride": 3}
    pairs = [(t, p) for t, p in pairs if t.subject == "A"] + [(t, p) for t, p in pairs if t.subject == "B"]
    projected = projected_truth(pairs, laws, terms, **selection)
    assert projected["B"] == pytest.approx({"1": 1.5, "D": 0.5})
    data = stack_samples([(t, p) for t, p in pairs if t.subject == "A"], ["theta^2"], **selection)
    assert projected["A"]["1"] == pytest.approx(1.5 + 6.0 * data["theta^2"].mean(), rel=0.05)
    assert projected["A"]["1"] > 1.5 + 0.05
    table = compare_with_truth(mixed_effects(stack_samples(pairs, terms, **selection), terms), laws,
                               projected=projected)
    assert set(table.columns) >= {"true_coefficient", "projected_coefficient", "true_verdict"}
    assert table[table.subject == "A"].true_coefficient.tolist() == [1.5, 0.5]


def _two_subject_table(c_a: float, c_b: float, z: float) -> pd.DataFrame:
    """A fitted table's shape (two subjects, one term) with the coefficients and the shift's z given."""
    return pd.DataFrame({"term": ["1", "1"], "subject": ["A", "B"], "coefficient": [c_a, c_b],
                         "z": [np.nan, z]})


def test_a_significant_shift_smaller_than_the_margin_is_general():
    """Significance alone calls every shift of thousands of samples specific; the margin asks whether it matters."""
    from humanjoint.validation.mixed import relative_spread, verdicts

    small = _two_subject_table(2.0, 1.8, z=12.0)  # 10 % apart, far beyond alpha
    assert relative_spread(small.coefficient) == pytest.approx(0.1)
    assert verdicts(small, alpha=0.01, relevance=0.25) == {"1": "general"}
    assert verdicts(small, alpha=0.01, relevance=0.0) == {"1": "subject-specific"}
    large = _two_subject_table(2.0, 1.0, z=1.0)  # 50 % apart but within the noise
    assert verdicts(large, alpha=0.01, relevance=0.25) == {"1": "general"}
    assert verdicts(_two_subject_table(2.0, 1.0, z=4.0), alpha=0.01, relevance=0.25) == {"1": "subject-specific"}


def test_relevance_sensitivity_judges_model_and_truth_at_the_same_margin():
    from humanjoint.validation.mixed import relevance_sensitivity

    table = _two_subject_table(2.0, 1.8, z=12.0).assign(projected_coefficient=[2.05, 1.8])
    out = relevance_sensitivity(table, [0.0, 0.25, 0.5], alpha=0.01).set_index("margin")
    assert out.verdict.to_dict() == {0.0: "subject-specific", 0.25: "general", 0.5: "general"}
    assert out.true_verdict.to_dict() == {0.0: "subject-specific", 0.25: "general", 0.5: "general"}
    assert out.agrees.all() and out.significant.all()
    # truth 40 % apart, the estimates 10 %: they disagree at 0.25, not at 0 or 0.5
    wrong = relevance_sensitivity(table.assign(projected_coefficient=[2.0, 1.2]), [0.0, 0.25, 0.5], alpha=0.01)
    assert wrong.set_index("margin").agrees.to_dict() == {0.0: True, 0.25: False, 0.5: True}


def test_the_fitted_verdict_uses_the_margin():
    """On the cohort-like pairs, the shared constant stays general at any margin; θ² (6 against 1) is specific
    up to a margin of 0.8 and general beyond its own spread."""
    terms = ["1", "theta^2", "D"]
    data = stack_samples(_pairs(), terms, min_abs_theta=0.02, t_min=1.0, stride=3)
    strict = mixed_effects(data, terms, relevance=0.8)
    assert strict.groupby("term").verdict.first()["theta^2"] == "subject-specific"
    lax = mixed_effects(data, terms, relevance=0.9)
    assert lax.groupby("term").verdict.first()["theta^2"] == "general"
    assert set(strict.columns) >= {"relative_spread", "verdict"}
