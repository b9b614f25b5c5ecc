"""Fixtures of imposed-position trials whose answers are known: short synthetic trials from a written truth."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from humanjoint.io.position import PositionSettings, to_position_grid
from humanjoint.io.raw import RawTrial
from humanjoint.io.trial import Trial
from humanjoint.synth.position import PositionTruth, generate_position_trial

REPO = Path(__file__).resolve().parents[2]
#: the five stationary real ankle trials (HUMANJOINT_REALDATA names another copy of the same directory)
REALDATA = Path(os.environ.get("HUMANJOINT_REALDATA", REPO.parent / "shared" / "realdata" / "reklab_ankle_stationary"))


def raw_of(frame: pd.DataFrame, path: str = "synthetic.csv", with_target: bool = True) -> RawTrial:
    target = frame.target_rad.to_numpy() if with_target else np.zeros(len(frame))
    return RawTrial(path, "position", frame.time_s.to_numpy(), frame.theta_rad.to_numpy(),
                    frame.torque_nm.to_numpy(), target, 1000.0, has_target=with_target)


def position_trial(truth: PositionTruth, number: int = 1, seed: int = 11, subject: str = "A9") -> tuple[Trial, pd.DataFrame, dict]:
    """One synthetic position trial on the 200 Hz grid, its raw-rate ground truth and its own constants."""
    raw, ground, own = generate_position_trial(subject, truth, number, seed)
    grid = to_position_grid(raw_of(raw), PositionSettings())
    return Trial.from_frame(grid, {"subject": subject, "task": "position", "trial": number}), ground, own


#: A short exact-model truth: no reflex, no noise, three holds of 2 s.
EXACT = PositionTruth(reflex_gain=0.0, theta_sd_rad=0.0, torque_sd_nm=0.0, angles_rad=(-0.15, 0.0, 0.15),
                      hold_s=2.0, ramp_s=0.5)


@pytest.fixture(scope="session")
def exact_trials():
    """Three exact-model trials of one subject (shared inertia), with their truths."""
    return [position_trial(EXACT, n) for n in (1, 2, 3)]
