"""The profile methods by name."""

from __future__ import annotations

from .base import ProfileConstraints
from .baseline import SLSQPIntervalOptimizer
from .full import FullTrialOptimizer
from .interval import IntervalOptimizer

METHODS = {"interval": IntervalOptimizer, "full": FullTrialOptimizer, "interval_slsqp": SLSQPIntervalOptimizer}


def make_optimizer(method: str, constraints: ProfileConstraints, solver: dict | None = None):
    """An optimizer by name (``interval``, ``full``, ``interval_slsqp``) with solver settings."""
    if method not in METHODS:
        raise ValueError(f"unknown profile method {method!r}; choose from {sorted(METHODS)}")
    solver = dict(solver or {})
    per_method = solver.pop(method, {}) or {}
    for name in METHODS:
        solver.pop(name, None)
    return METHODS[method](constraints, **{**solver, **per_method})


