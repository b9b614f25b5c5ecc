"""Screening (Eq. 5.1): every selection method finds the terms of an exactly known law."""

from __future__ import annotations

import numpy as np
import pytest
from known_laws import KNOWN_LAW

from humanjoint.laws import SCREENS, Screen, make_screen
from humanjoint.laws.library import Library, design, drop_aliases, lagged, trial_signals
from humanjoint.laws.methods import screen_options


def library_data(trial, k, library=None):
    y, z = lagged(k, trial_signals(trial))
    terms = list((library or Library()).terms)
    kept, X, _ = drop_aliases(terms, design(terms, z))
    return kept, X, y


@pytest.mark.parametrize("method", sorted(SCREENS))
def test_screen_finds_the_terms_of_an_exact_law(method, known_trial):
    # PySINDy's estimators iterate over the whole library: the cubic one (119 terms) keeps this test short
    library = Library(max_degree=3) if method in ("stlsq", "sr3", "ssr") else None
    kept, X, y = library_data(*known_trial, library)
    screen = make_screen(method, **screen_options(method, {"criterion": "bic", "rule": "bic", "max_terms": 8})).fit(
        kept, X, y)
    assert isinstance(screen, Screen)
    found = dict(zip(screen.terms_, screen.coef_))
    assert set(KNOWN_LAW) <= set(found)
    for term, value in KNOWN_LAW.items():
        assert found[term] == pytest.approx(value, rel=1e-3)
    assert len(screen.stderr_) == len(screen.terms_) and np.all(np.isfinite(screen.stderr_))
    assert screen.result_.nobs == y.size  # the statsmodels fit behind the standard errors


def test_stepwise_keeps_exactly_the_law_and_reports_its_search(known_trial):
    kept, X, y = library_data(*known_trial)
    screen = make_screen("stepwise").fit(kept, X, y)
    assert set(screen.terms_) == set(KNOWN_LAW)
    assert [h["term"] for h in screen.history_ if h["move"] == "add"]
    assert screen.summary()[0]["term"] == screen.terms_[0]


def test_stepwise_with_noise_stops_by_the_criterion(known_trial):
    trial, k = known_trial
    noisy = k + np.random.default_rng(3).normal(0, 0.05, k.size)
    kept, X, y = library_data(trial, noisy)
    screen = make_screen("stepwise", criterion="bic", max_terms=12).fit(kept, X, y)
    assert set(KNOWN_LAW) <= set(screen.terms_)
    assert len(screen.terms_) < 12
    bic = np.log(y.size)
    # the criterion is statsmodels' BIC up to a constant: the last accepted move lowered it
    assert screen.history_[-1]["bic"] < screen.history_[-2]["bic"] and bic > 2


@pytest.mark.parametrize("bad", [{"criterion": "cp"}, {"max_terms": 0}])
def test_bad_settings_are_refused(bad):
    with pytest.raises(ValueError):
        make_screen("stepwise", **bad)
    with pytest.raises(ValueError, match="unknown screen method"):
        make_screen("backward")


def test_the_screen_reads_the_profiles_identifiable_samples(known_trial, params):
    """``samples: identifiable`` keeps the samples the profile's band marks (after skip_s), not |theta|'s."""
    from humanjoint.laws.model import ScreenSettings, TrainingTrial, screen_samples

    trial, k = known_trial
    mask = np.zeros(trial.n, dtype=bool)
    mask[200:500] = True
    item = TrainingTrial(params, trial, k, 1.5, mask)
    y, _ = screen_samples([item], ScreenSettings(samples="identifiable", skip_s=3.0))
    assert y.size == 300  # steps 200-499, all after 3 s
    y_theta, _ = screen_samples([item], ScreenSettings(skip_s=3.0))
    assert y_theta.size == int(((np.abs(trial.theta[:-1]) >= 0.05) & (trial.t[1:] >= 3.0)).sum())
    with pytest.raises(ValueError, match="identifiable column"):
        screen_samples([TrainingTrial(params, trial, k, 1.5)], ScreenSettings(samples="identifiable"))
    with pytest.raises(ValueError, match="samples"):
        ScreenSettings(samples="everything")


def test_a_profile_without_a_band_gives_the_screen_neither_band_nor_mask():
    """Its identifiable column is then the |theta| fallback; samples: identifiable must refuse it, not use it."""
    import pandas as pd

    from humanjoint.workflow.stages.laws import profile_band

    k = np.linspace(1.0, 2.0, 5)
    banded = pd.DataFrame({"k": k, "k_lo": k - 0.1, "k_hi": k + 0.1, "identifiable": [True, False, True, True, False]})
    ident, band = profile_band(banded)
    assert ident.tolist() == [True, False, True, True, False] and band.shape == (5, 2)
    no_band = banded.assign(k_lo=np.nan, k_hi=np.nan)
    assert profile_band(no_band) == (None, None)
    assert profile_band(banded.drop(columns=["k_lo", "k_hi"])) == (None, None)
