"""All analysis steps of the trial in one constrained solve (what the thesis could not afford)."""

from __future__ import annotations

from .base import ProfileOptimizer, _Problem


class FullTrialOptimizer(ProfileOptimizer):
    """Solve every k(i) and every interval's B of the trial together."""

    name = "full"

    def __init__(self, *args, atol: float = 1e-7, damping_floor: float = 0.1, **kwargs):
        # one window holds all 20 intervals' slack: stop on a 3x finer absolute
        # decrease than the interval method uses per window; and damp the k the
        # data cannot see harder, since in one window of 1020 variables their
        # long steps churn the constraints' active set without lowering the SSE
        super().__init__(*args, atol=atol, damping_floor=damping_floor, **kwargs)

    def _solve(self, problem: _Problem) -> tuple[int, bool, str]:
        return self._gauss_newton(problem, 0, problem.N, (0, problem.n_groups), (1, problem.N))
