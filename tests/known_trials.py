"""Trials whose constants are known: the NMM itself, plus white angle noise (for fit, sweep, figure tests)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from humanjoint.io import TRIAL_COLUMNS
from humanjoint.io.trial import Trial
from humanjoint.nmm import NMMParams, simulate
from humanjoint.workflow.atomic import write_trial

#: Body of the synthetic S2 (config/config.yaml); the fits start from docs/model.md defaults at this size.
BODY = {"height_m": 1.76, "mass_kg": 72.0}


def model_trial(params: NMMParams, D, target=None, *, noise_sd: float = 0.0, seed: int = 0,
                task: str = "disturbance", number: int = 1) -> Trial:
    """A 50 Hz trial simulated with ``params`` (constant K and B), angle noise added."""
    D = np.asarray(D, dtype=float)
    target = np.zeros_like(D) if target is None else np.asarray(target, dtype=float)
    res = simulate(params, D, target)
    assert res.ok
    theta = res.theta + np.random.default_rng(seed).normal(0.0, noise_sd, res.theta.size)
    zeros = np.zeros_like(D)
    return Trial(t=res.t, theta=theta, omega=res.omega, alpha=res.alpha, D=D, dD=np.gradient(D, 0.02),
                 ddD=zeros, target=target, subject="X", task=task, number=number, synthetic=True)


def step_target(n: int, onset_s: float, amplitude_rad: float) -> np.ndarray:
    return np.where(np.arange(n) * 0.02 >= onset_s, amplitude_rad, 0.0)


def save_trial(trial: Trial, path) -> None:
    """Write a Trial as the ingest stage would (50 Hz Parquet with metadata)."""
    frame = pd.DataFrame({c: getattr(trial, c) for c in TRIAL_COLUMNS if c != "err"})
    frame["err"] = trial.target - trial.theta
    write_trial(frame[list(TRIAL_COLUMNS)], path, {"subject": trial.subject, "task": trial.task,
                                                   "trial": trial.number, "synthetic": trial.synthetic})
