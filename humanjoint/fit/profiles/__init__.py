"""Optimized k(t) and B profiles (thesis Chapter 4): one interface, several methods.

``interval`` (the thesis's 1 s intervals in sequence) and ``full`` (all steps in
one solve) use exact Jacobians and Gauss-Newton; ``interval_slsqp`` is the
finite-difference SLSQP baseline they are timed against.
"""

from .base import ProfileConstraints, ProfileOptimizer, ProfileResult
from .baseline import SLSQPIntervalOptimizer
from .full import FullTrialOptimizer
from .interval import IntervalOptimizer
from .methods import METHODS, make_optimizer

__all__ = ["METHODS", "FullTrialOptimizer", "IntervalOptimizer", "ProfileConstraints", "ProfileOptimizer",
           "ProfileResult", "SLSQPIntervalOptimizer", "make_optimizer"]
