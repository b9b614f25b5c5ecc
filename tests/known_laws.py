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


def noisy_law_trials(law: StiffnessLaw, params: NMMParams, n_trials: int, seed: int, *,
                     motor_sd_nm: float = 0.01, theta_sd_rad: float = 3e-4, duration_s: float = 20.0):
    """Disturbance trials of a subject whose k(t) is ``law`` on the pipeline's clock, read with noise.

    The plant feels the disturbance plus band-limited motor noise (0.3-5 Hz, SD ``motor_sd_nm``, as the
    synthetic rig's, config ``synthetic.noise``) that the trial does not record, and the angle carries
    white noise of SD ``theta_sd_rad``: the closed-loop residual of the true law is then the loop's
    response to the motor noise, autocorrelated over tenths of a second, plus the white angle noise.
    """
    from humanjoint.signals import resample_linear
    from humanjoint.synth import signals as sig

    rng = np.random.default_rng(seed)
    n = int(round(duration_s / 0.02))
    t, t_sub = np.arange(n) * 0.02, np.arange(n * 20) * 0.001
    trials = []
    for number in range(1, n_trials + 1):
        D, dD, ddD = sig.multisine(t, (0.1, 2.0), 20, 1.2, rng)
        motor = sig.band_limited_noise(t_sub.size, 1000.0, (0.3, 5.0), motor_sd_nm, rng)
        res = simulate(params, D, law=law, law_signals=np.column_stack([D, dD, ddD]),
                       plant_torque=resample_linear(t, D, t_sub) + motor)
        assert res.ok and res.n_pinned == 0
        trials.append(Trial(t=res.t, theta=res.theta + rng.normal(0.0, theta_sd_rad, n), omega=res.omega,
                            alpha=res.alpha, D=D, dD=dD, ddD=ddD, target=np.zeros(n), subject="X",
                            task="disturbance", number=number, synthetic=True))
    return trials
