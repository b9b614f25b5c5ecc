"""The Chapter 2 and 3 figure functions write PNG files."""

from __future__ import annotations

import numpy as np
import pytest
from known_trials import BODY, model_trial, step_target

from humanjoint.figures import ch2, ch3
from humanjoint.nmm import NMMParams
from humanjoint.sweeps import sweep

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture
def params():
    return NMMParams(**BODY, K0=1.5)


def is_png(path) -> bool:
    return path.exists() and path.read_bytes()[:8] == PNG


def test_fig2_5_step_response(tmp_path, params):
    trials = [model_trial(params, np.zeros(200), step_target(200, onset, amp), noise_sd=3e-4, seed=i, task="step",
                          number=i + 1) for i, (onset, amp) in enumerate([(0.9, 0.3), (1.3, -0.2)])]
    table = ch2.normalized_step_responses(trials, params)
    after = table[table.t > 2.0]
    assert np.abs(after.nmm - 1).max() < 0.1  # the model settles on the target
    ch2.fig2_5(trials, params, tmp_path / "fig2_5.png")
    assert is_png(tmp_path / "fig2_5.png")


@pytest.mark.parametrize("status", ["ok", "not_converged"])
def test_fig2_6_and_2_7_disturbance(tmp_path, params, multisine_20s, status):
    _, D, _, _ = multisine_20s
    trial = model_trial(params, D, noise_sd=3e-4)
    ch2.fig2_6(trial, params, {"K": 1.5, "B": params.B0, "status": status}, tmp_path / "fig2_6.png")
    ch2.fig2_7(trial, tmp_path / "fig2_7.png")
    assert is_png(tmp_path / "fig2_6.png") and is_png(tmp_path / "fig2_7.png")


def test_fig3_sweeps_with_an_unstable_value(tmp_path, params, multisine_20s):
    _, D, _, _ = multisine_20s
    trial = model_trial(params, D)
    table = sweep(params, trial, {"gain": [0.25, 1.0, 40.0], "damping": [0.05, 0.5, 2.0],
                                  "stiffness": [-20.0, 1.5, 20.0]})
    paths = {name: tmp_path / f"{name}.png" for name in ch3.FIGURES}
    ch3.sweep_figures(table, params, paths, synthetic=True, subject="X", trial=1)
    assert all(is_png(p) for p in paths.values())
