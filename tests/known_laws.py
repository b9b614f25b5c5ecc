"""Trials whose stiffness follows a known law exactly (for the law tests)."""

from __future__ import annotations

import numpy as np

from humanjoint.io.trial import Trial
from humanjoint.nmm import NMMParams, StiffnessLaw, simulate

#: A stable law of three docs/model.md terms (SI units), in the range of the synthetic S2's.
KNOWN_LAW = {"1": 1.6, "theta": 2.0, "D*dD*omega": 0.3}


def law_trial(law: StiffnessLaw, D, dD, ddD, params: NMMParams, number: int = 1) -> tuple[Trial, np.ndarray]:
    """A noise-free 50 Hz trial whose k(i) is ``law`` read one step old in closed loop, and that k."""
    signals = np.column_stack([D, dD, ddD])
    result = simulate(params, D, law=law, law_signals=signals)
    assert result.ok and result.n_pinned == 0
    trial = Trial(t=result.t, theta=result.theta, omega=result.omega, alpha=result.alpha, D=D, dD=dD, ddD=ddD,
                  target=np.zeros_like(D), subject="X", task="disturbance", number=number, synthetic=True)
    return trial, result.k
