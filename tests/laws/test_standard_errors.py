"""Standard errors that allow for autocorrelated residuals (humanjoint/laws/uncertainty.py, config ``laws.se``)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import lfilter

from humanjoint.laws.methods import SE_METHODS
from humanjoint.laws.uncertainty import HacErrors, IidErrors, from_config, make_standard_errors, segment_labels

N = 1000


def ar1(rng, size: int, rho: float) -> np.ndarray:
    """A unit-variance AR(1) series."""
    return lfilter([1.0], [1.0, -rho], rng.normal(size=size)) * np.sqrt(1.0 - rho**2)


def _design(seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.column_stack([np.ones(N), ar1(rng, N, 0.8), ar1(rng, N, 0.9)])


def _true_se(X: np.ndarray, rho: float) -> np.ndarray:
    """The exact standard errors of OLS under unit-variance AR(1) errors: sqrt diag((X'X)^-1 X' Sigma X (X'X)^-1)."""
    i = np.arange(X.shape[0])
    sigma = rho ** np.abs(i[:, None] - i[None, :])
    bread = np.linalg.inv(X.T @ X)
    return np.sqrt(np.diag(bread @ X.T @ sigma @ X @ bread))


def _monte_carlo(method: str, rho: float, reps: int = 100, seed: int = 7):
    """Median SE / true SE per coefficient, and the share of coefficients within 2 SE of the truth."""
    X, beta = _design(), np.array([1.0, 2.0, -0.5])
    true = _true_se(X, rho)
    rng = np.random.default_rng(seed)
    se_method = make_standard_errors(method)
    ratios, hits = [], []
    for _ in range(reps):
        y = X @ beta + ar1(rng, N, rho)
        b = np.linalg.lstsq(X, y, rcond=None)[0]
        se = se_method.linear(X, y, b)
        ratios.append(se / true)
        hits.append(np.abs(b - beta) <= 2 * se)
    return np.median(ratios, axis=0), float(np.mean(hits))


def test_on_ar1_residuals_hac_and_the_block_bootstrap_match_the_true_se_and_iid_is_far_too_small():
    """Known answer: OLS with AR(1) errors (rho 0.8) on autocorrelated regressors; the true SE is exact
    (the errors' covariance is known). Measured: hac 0.91-0.92 of it, block_bootstrap 0.89-0.92, iid 0.33-0.46."""
    for method in ("hac", "block_bootstrap"):
        ratio, coverage = _monte_carlo(method, 0.8)
        assert np.all((ratio > 0.8) & (ratio < 1.2)), (method, ratio)
        assert coverage >= 0.85, (method, coverage)
    ratio, coverage = _monte_carlo("iid", 0.8)
    assert np.all(ratio < 0.6) and coverage < 0.75, (ratio, coverage)


def test_on_independent_residuals_hac_agrees_with_iid():
    ratio_hac, _ = _monte_carlo("hac", 0.0, reps=40)
    ratio_iid, _ = _monte_carlo("iid", 0.0, reps=40)
    assert np.allclose(ratio_hac, 1.0, atol=0.1) and np.allclose(ratio_iid, 1.0, atol=0.1)


def test_hac_never_lags_one_run_into_the_next():
    rng = np.random.default_rng(3)
    J, r = rng.normal(size=(400, 2)), ar1(rng, 400, 0.7)
    hac = HacErrors(max_lags=5, fixed_b=False)  # the sum of the runs' meats, before any correction
    runs = [(0, 150), (150, 400)]
    whole = hac.meat(J, r, runs) * (400 - 2) / 400  # without the small-sample factor
    parts = sum(hac.meat(J[a:b], r[a:b], [(0, b - a)]) * (b - a - 2) / (b - a) for a, b in runs)
    assert np.allclose(whole, parts)
    # the run labels of stacked masked residuals: a new run at each trial and after each gap
    labels = segment_labels([np.array([1, 1, 0, 1, 1], bool), np.array([0, 1, 1], bool)])
    assert labels.tolist() == [0, 0, 1, 1, 2, 2]


def test_no_standard_error_for_a_value_on_a_bound_or_an_unidentifiable_fit():
    rng = np.random.default_rng(0)
    J, r = rng.normal(size=(200, 3)), rng.normal(size=200)
    se = HacErrors().standard_errors(J, r, active=np.array([False, True, False]))
    assert np.isnan(se[1]) and np.all(np.isfinite(se[[0, 2]]))
    J[:, 2] = J[:, 1]
    assert np.all(np.isnan(IidErrors().standard_errors(J, r)))
    with pytest.raises(ValueError, match="residual: expected 200"):
        IidErrors().standard_errors(J, r[:10])


def test_the_method_and_its_settings_come_from_config_and_bad_ones_are_refused():
    assert SE_METHODS.default() == "hac"
    assert from_config(None).name == "hac" and from_config({"method": "iid"}).name == "iid"
    boot = from_config({"method": "block_bootstrap", "block_bootstrap": {"n_boot": 50, "seed": 4}})
    assert (boot.name, boot.n_boot, boot.seed) == ("block_bootstrap", 50, 4)
    with pytest.raises(ValueError, match="max_lags must be an integer >= 0"):
        from_config({"method": "hac", "hac": {"max_lags": -1}})
    with pytest.raises(ValueError, match="unknown standard-error method 'sandwich'"):
        from_config({"method": "sandwich"})


def test_the_schema_offers_laws_se_from_the_registry():
    import copy
    from pathlib import Path

    import yaml

    from humanjoint.errors import ConfigError
    from humanjoint.workflow.config import validate_schema

    root = Path(__file__).resolve().parents[2]
    schema = root / "workflow" / "schemas" / "config.schema.yaml"
    cfg = yaml.safe_load((root / "config" / "config.yaml").read_text())
    cfg["laws"]["se"] = {"method": "block_bootstrap", "n_boot": 100}
    assert validate_schema(copy.deepcopy(cfg), schema)["laws"]["se"] == {"method": "block_bootstrap",
                                                                         "block_bootstrap": {"n_boot": 100}}
    cfg["laws"]["se"] = {"method": "hac", "hac": {"max_lags": "many"}}
    with pytest.raises(ConfigError, match=r"se\.hac\.max_lags"):
        validate_schema(cfg, schema)


def test_a_closed_loop_refit_reports_the_method_s_errors_beside_the_iid_ones_in_the_law_table(params):
    """On a trial whose residual is the loop's response to unrecorded motor noise, the refit's HAC errors
    exceed the independent-residual ones, and coefficients.csv keeps its columns in order, adding new ones."""
    from types import SimpleNamespace

    from known_laws import KNOWN_LAW, noisy_law_trials

    from humanjoint import status as st
    from humanjoint.laws.closed_loop import refit
    from humanjoint.laws.evaluate import coefficient_table
    from humanjoint.nmm import StiffnessLaw

    law = StiffnessLaw.from_dict(KNOWN_LAW)
    trials = noisy_law_trials(law, params, 1, 5)
    res = refit(law.terms, law.coefficients, [(params, trials[0])])
    assert res.status == st.OK and res.se_method == "hac"
    assert np.all(res.stderr > 1.5 * res.stderr_iid), (res.stderr, res.stderr_iid)
    screen = SimpleNamespace(terms_=list(law.terms), coef_=np.array(law.coefficients), stderr_=res.stderr,
                             stderr_iid_=res.stderr_iid)
    fit = SimpleNamespace(final=res, screen=screen, pruned=SimpleNamespace(costs={}), status=st.OK)
    table = coefficient_table(fit)
    assert list(table.columns[:8]) == ["term", "coefficient", "stderr", "unit", "drop_cost", "screen_coefficient",
                                       "screen_stderr", "status"]
    assert (table.se_method == "hac").all() and np.allclose(table.stderr_iid, res.stderr_iid)
