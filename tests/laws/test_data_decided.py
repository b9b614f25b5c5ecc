"""Choices made by the data: the size rules of the path screens, the profile's own filter, the joint refit of a
law with its subject's controller, and a degenerate law flagged (docs/methods/chapter5.md)."""

from __future__ import annotations

import numpy as np
import pytest
from known_laws import KNOWN_LAW, law_trial

from humanjoint import status as st
from humanjoint.io.trial import Trial
from humanjoint.laws.base import choose_support, effective_sample_size
from humanjoint.laws.closed_loop import refit_with_controller
from humanjoint.laws.model import ScreenSettings, TrainingTrial, fit_law, screen_samples
from humanjoint.laws.screen import forward_path
from humanjoint.nmm import StiffnessLaw, simulate


def ar1(n: int, rho: float, sd: float, rng) -> np.ndarray:
    e = np.empty(n)
    e[0] = rng.normal(0, sd)
    for i in range(1, n):
        e[i] = rho * e[i - 1] + rng.normal(0, sd * np.sqrt(1 - rho**2))
    return e


def test_size_rules_account_for_autocorrelation():
    """Three true columns among 40 smooth ones, the noise an AR(1) with rho 0.95 (as neighbouring k(i) of a profile):
    plain BIC counts every sample as evidence and admits extras; the effective-sample-size BIC and the
    blocked cross-validation keep the three."""
    rng = np.random.default_rng(1)
    n, m = 1500, 40
    X = np.column_stack([np.ones(n), *(np.convolve(rng.normal(size=n + 5), np.ones(5) / 5, "valid")[:n]
                                       for _ in range(m - 1))])
    X[:, 1:] = (X[:, 1:] - X[:, 1:].mean(0)) / X[:, 1:].std(0)
    y = 2.0 + 1.0 * X[:, 3] - 0.7 * X[:, 11] + 0.5 * X[:, 25] + ar1(n, 0.95, 0.6, rng)
    assert effective_sample_size(ar1(20000, 0.9, 1.0, rng)) == pytest.approx(20000 * 0.1 / 1.9, rel=0.1)
    supports = [[0]] + [[0, *s] for s in forward_path(X, y, [0], 20)]
    picked = {rule: set(supports[choose_support(supports, X, y, rule)[0]]) - {0} for rule in ("bic", "bic_ess", "cv")}
    assert picked["bic_ess"] == picked["cv"] == {3, 11, 25}
    assert len(picked["bic"]) > 3 and {3, 11, 25} <= picked["bic"]
    _, rows = choose_support(supports, X, y, "cv")
    assert sum(r["chosen"] for r in rows) == 1 and all(np.isfinite(r["score_se"]) for r in rows)


def test_a_profile_that_marks_its_identifiable_samples_or_bands_is_screened_by_them(known_trial, params):
    trial, k = known_trial
    marked = np.zeros(trial.n, dtype=bool)
    marked[300:700] = True
    band = np.column_stack([k - 1.0, k + np.where(np.arange(trial.n) < 500, 1.0, 3.0)])
    item = TrainingTrial(params, trial, k, 1.6, marked, band)
    plain = screen_samples([item], ScreenSettings(samples="abs_theta", skip_s=0, min_abs_theta_rad=0))[0]
    only = screen_samples([item], ScreenSettings(samples="identifiable", skip_s=0, min_abs_theta_rad=0))[0]
    assert plain.size == trial.n - 1 and only.size == 400
    y, _, w, seg = screen_samples([item], ScreenSettings(samples="band", skip_s=0, min_abs_theta_rad=0),
                                  with_segments=True)
    assert set(np.round(w, 6)) == {round(1 / 4, 6), round(1 / 16, 6)}  # 1 / (band width)^2
    # the |theta| and time filter; the runs it leaves are labelled
    y, z, w, seg = screen_samples([TrainingTrial(params, trial, k, 1.6)], ScreenSettings(min_abs_theta_rad=0.05),
                                  with_segments=True)
    assert np.all(np.abs(z[:, 0]) >= 0.05) and np.all(w == 1) and seg.max() > 0 and np.all(np.diff(seg) >= 0)


def test_law_and_controller_fitted_together_recover_both(multisine_20s, params):
    """Data from the pipeline's own NMM with a subject whose damping, gain, channel weight and both delays are
    not the defaults: from the defaults, the joint refit finds the law's coefficients and the constants."""
    _, D, dD, ddD = multisine_20s
    truth = params.replace(B0=0.33, G=1.25, w_p=0.68, tau_p=0.121, tau_v=0.412)
    law = StiffnessLaw.from_dict(KNOWN_LAW)
    dist = [law_trial(law, D * a, dD * a, ddD * a, truth, number=i + 1)[0] for i, a in enumerate((1.0, -0.8))]
    steps = []
    for i, amp in enumerate((0.3, -0.25)):
        target = np.where(np.arange(200) * 0.02 >= 0.9, amp, 0.0)
        res = simulate(truth, np.zeros(200), target, law=law, law_signals=np.zeros((200, 3)))
        steps.append(Trial(t=res.t, theta=res.theta, omega=res.omega, alpha=res.alpha, D=np.zeros(200),
                           dD=np.zeros(200), ddD=np.zeros(200), target=target, subject="X", task="step",
                           number=i + 1, synthetic=True))
    start = [c * f for c, f in zip(law.coefficients, (0.8, 1.3, 0.6))]
    joint = refit_with_controller(law.terms, start, params, dist, steps, free=("B0", "G", "w_p", "tau_p", "tau_v"))
    assert joint.status == st.OK, joint.message
    np.testing.assert_allclose(joint.refit.law.coefficients, law.coefficients, rtol=1e-3)
    for name in ("B0", "G", "w_p"):
        assert joint.values[name] == pytest.approx(getattr(truth, name), rel=1e-3)
    assert joint.values["tau_p"] == pytest.approx(0.121, abs=1e-6) and joint.values["tau_v"] == pytest.approx(0.412,
                                                                                                            abs=1e-6)
    assert joint.correlation.shape == (8, 8) and all(np.isfinite(v) for v in joint.stderr.values())
    # the law's constant and K0 are the same thing: freeing K0 with a law in the loop is not identifiable
    both = refit_with_controller(law.terms, law.coefficients, truth, dist[:1], free=("K0",))
    assert both.status == st.NOT_IDENTIFIABLE


def test_a_law_resting_on_constant_fits_on_a_bound_is_degenerate(known_trial, params):
    trial, k = known_trial
    good = fit_law([TrainingTrial(params, trial, k, 1.6)], screen=ScreenSettings(method="stepwise", skip_s=0))
    assert good.status == st.OK and set(good.final.law.terms) == set(KNOWN_LAW)
    bad = fit_law([TrainingTrial(params, trial, k, 100.0, const_status=st.AT_BOUND)],
                  screen=ScreenSettings(method="stepwise", skip_s=0))
    assert bad.status == st.DEGENERATE and "at_bound" in bad.verdict_reason


def test_the_refit_recovers_a_law_updated_every_millisecond(params):
    """Known answer: the hidden law of S2 updated every 1 ms from signals 20 ms old, as the synthetic rig runs
    it; noise-free data from the NMM at 1 kHz with the true constants (that path is checked against the literal
    reference in tests/nmm/test_clock.py), read on the 50 Hz grid. With the law on the substep clock
    (docs/model.md, "The law's clock") the refit's best coefficients are within 1 % of the truth -- what is
    left is D, D', D'' read linearly between the 50 Hz samples -- and a term the hidden law lacks does not pay
    for itself under Eq. 5.2. On the thesis's 20 ms hold both are measured and printed with -s, not asserted."""
    from humanjoint.laws.closed_loop import ClosedLoop, refit
    from humanjoint.synth import signals as sig

    law = StiffnessLaw.from_dict({"1": 1.8, "theta": 2.0, "omega": 0.25, "D": 0.7, "D*dD*theta": 1.0,
                                  "D*dD*omega": 0.15})
    h, rng = 0.001, np.random.default_rng(1)
    t = np.arange(20000) * h
    trials = []
    for number in (1, 2):
        D, dD, ddD = sig.multisine(t, (0.1, 2.0), 20, 1.2, rng)
        fine = simulate(params, D, dt=h, h=h, input_dt=h, stiffness=0.0, law=law,
                        law_signals=np.column_stack([D, dD, ddD]), law_delay=0.02)
        g = slice(0, None, 20)
        trials.append(Trial(t=t[g], theta=fine.theta[g], omega=fine.omega[g], alpha=fine.alpha[g], D=D[g],
                            dD=dD[g], ddD=ddD[g], target=np.zeros(1000), subject="X", task="disturbance",
                            number=number, synthetic=True))
    worst, cost = {}, {}
    for clock in ("substep", "hold"):
        cases = [ClosedLoop(params, trial, law_clock=clock) for trial in trials]
        fitted = refit(law.terms, law.coefficients, cases)
        assert fitted.status == st.OK, fitted.message
        errors = {term: c / c0 - 1 for term, c, c0 in zip(law.terms, fitted.law.coefficients, law.coefficients)}
        worst[clock] = max(abs(v) for v in errors.values())
        extra = refit([*law.terms, "ddD^2*theta"], [*fitted.law.coefficients, 0.0], cases)
        cost[clock] = float(np.mean((fitted.score.sse - extra.score.sse) / fitted.score.sse))
        print(f"\nlaw clock {clock}: best coefficients relative to the truth",
              {k: round(v, 4) for k, v in errors.items()}, f"worst {worst[clock]:.2%};",
              f"Eq. 5.2 cost of ddD^2*theta {cost[clock]:.4f}")
    assert worst["substep"] < 0.01
    assert cost["substep"] < 0.03
