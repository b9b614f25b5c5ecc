"""Stiffness-law term names, evaluation, JSON round trip and unit conversion."""

from __future__ import annotations

import math

import numpy as np
import pytest

from humanjoint.nmm import LawError, StiffnessLaw, canonical, parse_term, term_unit
from humanjoint.nmm.law import SIGNALS
from humanjoint.workflow.atomic import write_json


@pytest.mark.parametrize(
    "name,expected",
    [("1", "1"), ("theta*dD*D", "D*dD*theta"), ("alpha^3", "alpha^3"), ("D*D*dD", "D^2*dD"), ("omega * D", "D*omega")],
)
def test_canonical_names(name, expected):
    assert canonical(name) == expected


@pytest.mark.parametrize("bad", ["beta", "theta^0", "theta^x", "", "D**2", "theta*"])
def test_unknown_or_malformed_terms_are_refused(bad):
    with pytest.raises(LawError):
        parse_term(bad)


def test_unknown_signal_message_lists_the_signals():
    with pytest.raises(LawError, match="unknown signal 'phi'.*theta, omega"):
        StiffnessLaw.from_dict({"phi*D": 1.0})


def test_thesis_units_of_table_5_2():
    assert term_unit(parse_term("1")) == "N m/rad"
    assert term_unit(parse_term("alpha^3")) == "N m s^6/rad^4"
    assert term_unit(parse_term("D*dD*theta")) == "s/(N m rad^2)"
    assert term_unit(parse_term("D*dD^2")) == "s^2/(N^2 m^2 rad)"
    assert term_unit(parse_term("D")) == "1/rad"


def test_evaluation_is_the_monomial_sum():
    law = StiffnessLaw.from_dict({"1": 2.0, "theta": -3.0, "D*dD*omega": 0.5, "alpha^2": 0.1})
    z = dict(zip(SIGNALS, [0.1, -0.4, 2.0, 1.5, -2.0, 0.3, 0.05]))
    expected = 2.0 - 3.0 * 0.1 + 0.5 * 1.5 * -2.0 * -0.4 + 0.1 * 4.0
    assert law.raw(np.array(list(z.values()))) == pytest.approx(expected)


def test_output_is_clipped_to_bounds():
    law = StiffnessLaw.from_dict({"theta": 1000.0})
    z = np.zeros((2, 7))
    z[0, 0], z[1, 0] = 1.0, -1.0
    np.testing.assert_array_equal(law(z), [100.0, -50.0])


def test_json_round_trip(tmp_path):
    law = StiffnessLaw.from_dict({"1": 1.25, "D*dD*theta": -0.0072, "alpha^3": -6.38e-10})
    path = tmp_path / "law.json"
    write_json(law.to_dict(), path)
    again = StiffnessLaw.load(path)
    assert again.to_dict() == law.to_dict()


def test_bad_law_file(tmp_path):
    path = tmp_path / "law.json"
    path.write_text('{"theta": "big"}')
    with pytest.raises(LawError, match="must be a number"):
        StiffnessLaw.load(path)
    path.write_text("{not json")
    with pytest.raises(LawError, match="not valid JSON"):
        StiffnessLaw.load(path)


def test_degree_regressors_round_trip_and_scale():
    law = StiffnessLaw.from_dict({"1": -0.251, "theta": -0.171, "alpha^3": -6.38e-10, "D*dD*omega": -0.0019})
    si = law.from_degree_regressors()
    d = math.degrees(1.0)
    assert si.to_dict()["theta"] == pytest.approx(-0.171 * d)
    assert si.to_dict()["alpha^3"] == pytest.approx(-6.38e-10 * d**3)
    assert si.to_dict()["1"] == -0.251
    back = si.to_degree_regressors()
    for term, c in law.to_dict().items():
        assert back.to_dict()[term] == pytest.approx(c)
    # the same physical state gives the same k either way
    z_si = np.array([0.1, 0.5, 3.0, 1.0, 2.0, 0.0, 0.0])
    z_deg = z_si.copy()
    z_deg[:3] = np.degrees(z_deg[:3])
    assert si.raw(z_si) == pytest.approx(law.raw(z_deg))


def test_fast_evaluator_agrees_with_the_simulators_law():
    rng = np.random.default_rng(4)
    law = StiffnessLaw.from_dict({"1": 1.8, "theta": 2.0, "omega": 0.25, "D": 0.7, "D*dD*theta": 1.0,
                                  "D*dD*omega": 0.15, "alpha^3": -6e-4, "err^2": 3.0})
    z = rng.normal(scale=[0.3, 2.0, 20.0, 1.0, 3.0, 10.0, 0.3], size=(500, 7))
    z[:5] *= 60  # some far outside, to hit both bounds
    fast = np.array([law.evaluate(*row) for row in z])
    np.testing.assert_allclose(fast, law(z), rtol=1e-12, atol=1e-12)
    assert fast.max() == 100.0 and fast.min() == -50.0


def test_fast_evaluator_matches_the_compiled_simulator(multisine_20s):
    """The k the simulator applied equals the evaluator's k on the signals it read."""
    from humanjoint.nmm import NMMParams, simulate

    t, D, dD, ddD = multisine_20s
    law = StiffnessLaw.from_dict({"1": 1.5, "theta": 2.0, "D*dD*omega": 0.2})
    res = simulate(NMMParams(), D, law=law, law_signals=np.column_stack([D, dD, ddD]))
    i = np.arange(1, t.size)
    k = [law.evaluate(res.theta[j - 1], res.omega[j - 1], res.alpha[j - 1], D[j - 1], dD[j - 1], ddD[j - 1],
                      -res.theta[j - 1]) for j in i]
    np.testing.assert_allclose(res.k[1:], k, rtol=1e-12)
