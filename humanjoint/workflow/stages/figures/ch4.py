"""Figures 4.1 and 4.2 from the workflow's files."""

from __future__ import annotations

from collections.abc import Mapping

from ....figures import ch4
from ....io.trials import read_table
from ...atomic import write_figure
from ...truth import truth_trial


def _profiles(paths: Mapping) -> dict:
    return {method: read_table(path) for method, path in paths.items()}


def fig4_1(profile_paths: Mapping, out_png, truth_dir=None, min_abs_theta: float = 0.05) -> None:
    """Fig. 4.1 from one trial's profiles (method -> path) and, for a synthetic trial, its ground truth."""
    profiles = _profiles(profile_paths)
    first = next(iter(profiles.values()))[1]
    truth = truth_trial(truth_dir, "disturbance", first["trial"]) if truth_dir is not None else None
    write_figure(ch4.fig4_1(profiles, truth, min_abs_theta), out_png)


def fig4_2(profile_paths: Mapping, out_png) -> None:
    """Fig. 4.2 from one trial's profiles (method -> path)."""
    write_figure(ch4.fig4_2(_profiles(profile_paths)), out_png)
