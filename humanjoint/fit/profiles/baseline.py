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

from .base import ProfileOptimizer, _Problem, _Window


class SLSQPIntervalOptimizer(ProfileOptimizer):
    """1 s intervals in sequence, each solved by SLSQP with finite differences."""

    name = "interval_slsqp"

    def _solve(self, problem: _Problem) -> tuple[int, bool, str]:
        L = self.constraints.interval_steps
        N = problem.N
        total, all_ok, messages = 0, True, []
        for m in range(problem.n_groups):
            c0, c1 = m * L, min((m + 1) * L, N)
            window = _Window(problem, c0, c1, (m, m + 1), (c0 + 1, min(c1 + 1, N)))
            window.start_feasibly(problem.k_start)
            x0 = window.x_from_profile()
            A, b = window.constraint_rows(x0)  # rows on the step d = x - x0
            A = A.toarray()

            def objective(x, window=window):
                f = window.evaluate(x, jacobian=False)[0]
                return f if np.isfinite(f) else 1e6

            cons = [{"type": "ineq", "fun": lambda x, A=A, b=b, x0=x0: b - A @ (x - x0),
                     "jac": lambda x, A=A: -A}]
            res = minimize(objective, x0, method="SLSQP", constraints=cons,
                           options={"maxiter": self.max_iter * 5, "ftol": 1e-12})
            total += int(res.nit)
            window.store(res.x)
            if not res.success:
                all_ok = False
                messages.append(f"interval {m + 1}: {res.message}")
        return total, all_ok, "; ".join(messages) if messages else f"{problem.n_groups} intervals converged"
