"""The delay search of the constant fits: a delay is rounded to whole simulation steps, so the SSE is piecewise
constant in it and it is fitted by a 1-D profile search over the step grid (:mod:`.constants`, module docstring).
"""

from __future__ import annotations

from collections.abc import Sequence

from ...io.trial import Trial
from ...nmm import NMMParams
from ...nmm.params import SIMULATION_DT
from .simulate import simulate_trial

#: Coarsest grid of the delay search [s] (then a quarter of it, then the simulation step).
DELAY_COARSE_S = 0.020


def _delay_steps(value: float, h: float) -> int:
    return int(round(value / h))


def _sse(params: NMMParams, trials: Sequence[Trial], law=None, held=None) -> float:
    total = 0.0
    for i, trial in enumerate(trials):
        result = simulate_trial(params, trial, law=law, **(dict(held[i] or {}) if held is not None else {}))
        if not result.ok:
            return float("inf")
        total += result.sse(trial.theta)
    return total


def step_search(cost, lo: int, hi: int, here: int, coarse: int, *, full: bool = True) -> tuple[int, int]:
    """Minimize ``cost(k)`` over the integers ``lo..hi``, coarse to fine.

    With ``full``, every ``coarse`` steps across the range first; otherwise only
    within one coarse step of ``here``. Then every quarter of ``coarse`` within
    one coarse step of the best, then every step within one of those. Ties go to
    the value nearest ``here``. Returns the best step and the evaluations made.
    """
    here = min(max(here, lo), hi)
    values: dict[int, float] = {}

    def scan(ks):
        for k in ks:
            if lo <= k <= hi and k not in values:
                values[k] = cost(k)
        return min(values, key=lambda k: (values[k], abs(k - here)))

    coarse = max(1, coarse)
    best = scan([*range(lo, hi + 1, coarse), hi, here] if full else range(here - coarse, here + coarse + 1, coarse))
    mid = max(1, coarse // 4)
    best = scan(range(best - coarse, best + coarse + 1, mid))
    best = scan(range(best - mid, best + mid + 1))
    return best, len(values)


def _delay_search(params: NMMParams, trials: Sequence[Trial], name: str, bounds, law=None,
                  h: float = SIMULATION_DT, full: bool = True, held=None) -> tuple[float, int]:
    """Best delay on the simulation-step grid by :func:`step_search` (every :data:`DELAY_COARSE_S` across
    ``bounds``, then every quarter of that, then every step); ``held``: per trial a held profile
    (:func:`.constants.fit_trials`). Returns the delay [s] and the evaluations."""
    best, used = step_search(lambda k: _sse(params.replace(**{name: k * h}), trials, law, held),
                             _delay_steps(float(bounds[0]), h), _delay_steps(float(bounds[1]), h),
                             _delay_steps(getattr(params, name), h), _delay_steps(DELAY_COARSE_S, h), full=full)
    return best * h, used
