"""All analysis steps of the trial in one constrained solve (what the thesis could not afford)."""

from __future__ import annotations

from .base import ProfileOptimizer, _Problem


class FullTrialOptimizer(ProfileOptimizer):
    """Solve every k(i) and every interval's B of the trial together."""

    name = "full"

    def __init__(self, *args, atol: float = 3e-8, damping_floor: float = 0.03, max_iter: int = 60,
                 exact_qp: bool = True, **kwargs):
        # one window holds all 20 intervals' slack: stop on a 10x finer absolute
        # decrease than the interval method uses per window, and allow the
        # iterations that takes. Every QP is solved exactly: seeing the whole
        # trial, the full method can take a long step (in the greedy interval
        # method such a step can leave a state later intervals cannot recover from)
        super().__init__(*args, atol=atol, damping_floor=damping_floor, max_iter=max_iter, exact_qp=exact_qp,
                         **kwargs)

    def _solve(self, problem: _Problem) -> tuple[int, bool, str]:
        return self._gauss_newton(problem, 0, problem.N, (0, problem.n_groups), (1, problem.N))
