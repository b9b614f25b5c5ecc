"""The candidate library: its size, names, aliases, standardization."""

from __future__ import annotations

import numpy as np
import pytest

from humanjoint.laws.library import Library, Standardizer, design, drop_aliases, lagged, trial_signals
from humanjoint.nmm.law import canonical, parse_term


def test_default_library_follows_model_md():
    terms = Library().terms
    assert terms[0] == "1"
    assert len(terms) == len(set(terms)) == 323  # C(11, 4) monomials of degree <= 4, less the 7 fourth powers
    powers = np.array([parse_term(t) for t in terms])
    assert powers.sum(axis=1).max() == 4 and powers.max() == 3 and (powers > 0).sum(axis=1).max() == 4
    assert all(canonical(t) == t for t in terms)
    err = [i for i, t in enumerate(terms) if "err" in t]
    assert min(err) > max(i for i, t in enumerate(terms) if "err" not in t)  # err terms come last
    for name in ("D*dD*theta", "alpha^3", "D*dD^2", "theta", "omega", "D"):
        assert name in terms


def test_library_is_configurable():
    small = Library(signals=("theta", "D"), max_factors=2, max_power=2, max_degree=3)
    assert small.terms[0] == "1"
    assert set(small.terms) == {"1", "D", "theta", "D^2", "D*theta", "theta^2", "D^2*theta", "D*theta^2"}
    with pytest.raises(ValueError, match="max_power"):
        Library(max_power=0)
    with pytest.raises(ValueError, match="signals"):
        Library(signals=("theta", "phi"))


def test_err_terms_are_aliases_of_theta_terms_on_a_disturbance_trial(known_trial):
    trial, k = known_trial
    y, z = lagged(k, trial_signals(trial))
    assert y.size == trial.n - 1
    np.testing.assert_array_equal(z[:, 0], trial.theta[:-1])  # k(i) is paired with theta(i - 1)
    terms = list(Library().terms)
    kept, X, aliases = drop_aliases(terms, design(terms, z))
    # with target 0, err = -theta: an err term survives only where its theta twin is not in the library
    for term in kept:
        p = parse_term(term)
        if p[6]:
            assert p[0] + p[6] > 3, term  # e.g. err*theta^3 = -theta^4 (powers stop at 3)
    assert aliases["err"] == "theta" and aliases["err*theta"] == "theta^2"
    assert X.shape == (z.shape[0], len(kept))


def test_standardized_coefficients_map_back_to_si():
    rng = np.random.default_rng(1)
    X = np.column_stack([np.ones(200), rng.normal(3, 2, 200), rng.normal(-1, 0.01, 200)])
    coef = np.array([0.5, 2.0, 40.0])
    y = X @ coef
    std = Standardizer.fit(["1", "theta", "D"], X)
    beta, *_ = np.linalg.lstsq(std.transform(X), y, rcond=None)
    np.testing.assert_allclose(std.to_si(beta), coef, rtol=1e-9)
