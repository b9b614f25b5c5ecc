"""Stage ``bench``: the Chapter 6 step and rotation tests on the simulated motor bench."""

from __future__ import annotations

import logging
from collections.abc import Mapping

from ...bench import MotorBench, run_bench
from ...nmm import StiffnessLaw
from ..atomic import write_csv


def run_bench_tests(law_path, cfg: Mapping, outputs: Mapping, log: logging.Logger | None = None):
    """Rule ``bench_tests``: ``step.csv``, ``rotation.csv`` and ``summary.csv`` of the bench under a model's law."""
    log = log or logging.getLogger(__name__)
    step, rotation, summary = run_bench(MotorBench(**cfg["motor"]), StiffnessLaw.load(law_path), cfg["constant_k"],
                                        cfg["step_deg"], cfg["step_t_end"], cfg["speed"], cfg["amplitude"],
                                        cfg["rotation_t_end"])
    write_csv(step, outputs["step"])
    write_csv(rotation, outputs["rotation"])
    write_csv(summary, outputs["summary"])
    log.info("\n%s", summary.to_string(index=False))
    return step, rotation, summary
