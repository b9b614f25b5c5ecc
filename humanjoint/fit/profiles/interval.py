"""The thesis's method: 1 s intervals solved one after another (Section 4.2.1)."""

from __future__ import annotations

from .base import ProfileOptimizer, _Problem


class IntervalOptimizer(ProfileOptimizer):
    """Solve k(i) (and B) interval by interval, state and history carried over.

    Interval ``m`` owns the steps ``[50 m, 50 m + 50)`` and is fitted to the
    samples its stiffness can affect, ``theta(50 m + 1 .. 50 m + 50)``; the
    stiffness of earlier intervals is held, so the smoothness constraints run
    on across the interval boundaries (and the result is feasible for the
    whole-trial problem).
    """

    name = "interval"

    def _solve(self, problem: _Problem) -> tuple[int, bool, str]:
        L = self.constraints.interval_steps
        N = problem.N
        total, all_ok, messages = 0, True, []
        for m in range(problem.n_groups):
            c0, c1 = m * L, min((m + 1) * L, N)
            its, ok, msg = self._solve_interval(problem, c0, c1, (m, m + 1), (c0 + 1, min(c1 + 1, N)))
            total += its
            if not ok:
                all_ok = False
                messages.append(f"interval {m + 1}: {msg}")
        return total, all_ok, "; ".join(messages) if messages else f"{problem.n_groups} intervals converged"

    def _solve_interval(self, problem: _Problem, c0: int, c1: int, groups: tuple[int, int],
                        rows: tuple[int, int]) -> tuple[int, bool, str]:
        """One interval: steps ``[c0, c1)``, dampings ``groups``, fitted to samples ``rows``."""
        return self._gauss_newton(problem, c0, c1, groups, rows)
