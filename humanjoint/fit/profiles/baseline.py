"""The plain baseline a user would write: SciPy SLSQP with finite-difference gradients.

Same problem and the same 1 s intervals as :class:`IntervalOptimizer`, but
each interval's 50 stiffness values and its damping go to
``scipy.optimize.minimize(method="SLSQP")`` with the difference constraints
as linear inequality rows and gradients by forward differences of the
simulator (SLSQP's default). It exists to be timed against the exact-gradient
methods (``humanjoint benchmark profiles``); the workflow does not run it
unless ``profiles.methods`` names ``interval_slsqp``.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize

from .base import _Problem, _Window
from .interval import IntervalOptimizer


class SLSQPIntervalOptimizer(IntervalOptimizer):
    """1 s intervals in sequence, each solved by SLSQP with finite differences."""

    name = "interval_slsqp"

    def _solve_interval(self, problem: _Problem, c0: int, c1: int, groups: tuple[int, int],
                        rows: tuple[int, int]) -> tuple[int, bool, str]:
        window = _Window(problem, c0, c1, groups, rows)
        window.start_feasibly(problem.k_start)
        x0 = window.x_from_profile()
        A, b = window.constraint_rows(x0)  # rows on the step d = x - x0
        A = A.toarray()

        def objective(x):
            f = window.evaluate(x, jacobian=False)[0]
            return f if np.isfinite(f) else 1e6

        cons = [{"type": "ineq", "fun": lambda x: b - A @ (x - x0), "jac": lambda x: -A}]
        res = minimize(objective, x0, method="SLSQP", constraints=cons,
                       options={"maxiter": self.max_iter * 5, "ftol": 1e-12})
        window.store(res.x)
        return int(res.nit), bool(res.success), str(res.message)
