"""Coverage of the standard errors on synthetic subjects with a known law (config ``laws.se``).

Each subject's trials are simulated with the true law on the pipeline's clock, the plant feeling
unrecorded band-limited motor noise and the angle read with white noise (known_laws.noisy_law_trials):
the closed-loop residual of the fit is autocorrelated as a measured trial's is. The law is refitted in
closed loop (and with two controller constants freed), and each method's +-2 SE interval is checked
against the truth. Print the figures with

    pytest tests/laws/test_se_coverage.py -m slow -s

The seeds (1000 on) are not the ones the methods were tried on while they were written. A larger
sample: ``SE_COVERAGE_SUBJECTS=100 SE_COVERAGE_SEED=2000 pytest tests/laws/test_se_coverage.py -m slow -s``.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from known_laws import KNOWN_LAW, noisy_law_trials
from known_trials import BODY

from humanjoint import status as st
from humanjoint.laws.closed_loop import refit, refit_with_controller
from humanjoint.laws.methods import SE_METHODS
from humanjoint.laws.uncertainty import make_standard_errors
from humanjoint.nmm import NMMParams, StiffnessLaw

#: synthetic subjects per experiment: each a new draw of disturbances and noise, two 20 s trials (+-2 SE coverage known to about +-3 %)
N_SUBJECTS = int(os.environ.get("SE_COVERAGE_SUBJECTS", 40))
SEED = int(os.environ.get("SE_COVERAGE_SEED", 1000))
FREE = ("G", "w_p")


def _coverage(fits):
    """Per method: the share of (subject, value) pairs whose truth lies within 2 SE of the estimate."""
    out = {}
    for name in SE_METHODS:
        method = make_standard_errors(name)
        hits = [np.abs(err) <= 2 * method.standard_errors(jac, r, seg) for err, jac, r, seg in fits]
        out[name] = float(np.mean(hits))
    return out


@pytest.mark.slow
def test_the_default_method_covers_the_truth_of_law_coefficients_and_freed_constants():
    params = NMMParams(**BODY)
    law = StiffnessLaw.from_dict(KNOWN_LAW)
    truth = np.array(law.coefficients)
    law_fits, joint_fits = [], []
    for subject in range(N_SUBJECTS):
        trials = noisy_law_trials(law, params, 2, SEED + subject)
        res = refit(law.terms, truth * 1.1, [(params, t) for t in trials], tol=1e-10)
        assert res.status == st.OK, res.message
        law_fits.append((np.array(res.law.coefficients) - truth, res.jac, res.residual, res.segments))
        start = params.replace(**{k: getattr(params, k) * 1.1 for k in FREE})
        joint = refit_with_controller(law.terms, truth * 1.1, start, trials, free=FREE)
        assert joint.status == st.OK, joint.message
        est = np.array([*joint.refit.law.coefficients, *(joint.values[k] for k in FREE)])
        true = np.array([*truth, *(getattr(params, k) for k in FREE)])
        joint_fits.append((est - true, joint.refit.jac, joint.refit.residual, joint.refit.segments))
    law_cov, joint_cov = _coverage(law_fits), _coverage(joint_fits)
    print(f"\n{N_SUBJECTS} synthetic subjects (seeds {SEED}-{SEED + N_SUBJECTS - 1}), share of values within 2 SE "
          "of the truth")
    print("method            law refit (3 coefficients)   law + G, w_p (5 values)")
    for name in SE_METHODS:
        print(f"{name:<17} {law_cov[name]:>10.3f}                   {joint_cov[name]:>10.3f}")
    default = SE_METHODS.default()
    # the default is the method whose coverage of the nominal ~95 % is best, and it lies near it
    both = {name: (law_cov[name] + joint_cov[name]) / 2 for name in SE_METHODS}
    assert default == min(both, key=lambda name: abs(both[name] - 0.95))
    assert 0.85 <= law_cov[default] <= 0.99 and 0.85 <= joint_cov[default] <= 0.99
    assert law_cov["iid"] < 0.7 and joint_cov["iid"] < 0.7  # independent residuals do not cover
