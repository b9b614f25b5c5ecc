"""The 3 % rule (thesis Eq. 5.2): drop the terms that do not pay for themselves in closed loop.

A term stays in a law only if dropping it (and refitting the rest in closed
loop) changes the SSE, averaged over the training trials, by at least
``threshold`` (3 %) of the SSE without it (Eq. 5.2, docs/model.md "Scores")::

    cost_j = mean_t [ SSE_t(law without j) - SSE_t(law) ] / SSE_t(law without j)

(Eq. 5.2 as printed has the numerator's sign flipped; the magnitude is meant.)

One pass: compute ``cost_j`` for every droppable term, each reduced law
refitted from the current coefficients; if the cheapest is below the
threshold, drop it and keep the refitted reduced law; repeat until every
remaining term costs at least the threshold (or one term is left). A reduced
law that diverges on a training trial costs ``inf``; one that is not ``ok``
(pinned to a stiffness bound, not converged) is never preferred to dropping
nothing silently: its status travels with it into the history and the model.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .. import status as st
from .closed_loop import RefitResult

#: Eq. 5.2's threshold (thesis Section 5.2).
THRESHOLD = 0.03


def drop_cost(full: RefitResult, reduced: RefitResult) -> float:
    """Eq. 5.2: mean over the training trials of (SSE_without - SSE_with) / SSE_without.

    ``full`` is the law with the term (SSE_with), ``reduced`` the law refitted
    without it (SSE_without). A reduced law that diverges costs ``inf``.
    """
    a, b = full.score.sse, reduced.score.sse
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))) or reduced.status == st.DIVERGED:
        return float("inf")
    return float(np.mean((b - a) / np.maximum(b, 1e-300)))


@dataclass
class PruneResult:
    """The pruned law and what happened on the way.

    Attributes
    ----------
    final : RefitResult
        The law left by the rule.
    costs : dict
        Term of the final law -> its drop cost (Eq. 5.2: the mean over the
        training trials of the SSE change on dropping it, relative to the SSE
        without it) [-]; the kept terms all cost at least the threshold.
    history : list of dict
        One row per evaluated drop: ``round term cost status dropped sse``.
    """

    final: RefitResult
    costs: dict
    history: list


def prune(start: RefitResult, refit_without: Callable[[RefitResult, str], RefitResult], *,
          threshold: float = THRESHOLD, protected: Sequence[str] = ("1",)) -> PruneResult:
    """Apply the 3 % rule (Eq. 5.2) from a refitted law.

    Parameters
    ----------
    start : RefitResult
        The closed-loop refit of the screened terms.
    refit_without : callable
        ``refit_without(current, term)`` returns the closed-loop refit of
        ``current``'s law without ``term`` (starting from its coefficients).
    threshold : float
        Smallest mean relative SSE increase that keeps a term (0.03).
    protected : sequence of str
        Terms never dropped (by default the constant).

    Returns
    -------
    PruneResult
    """
    if not 0 <= threshold < 1:
        raise ValueError(f"threshold must lie in [0, 1), got {threshold!r}")
    current = start
    history: list[dict] = []
    round_ = 0
    while True:
        round_ += 1
        candidates = [t for t in current.law.terms if t not in protected]
        if len(current.law.terms) <= 1 or not candidates:
            costs = {}
            break
        trials = {t: refit_without(current, t) for t in candidates}
        costs = {t: drop_cost(current, r) for t, r in trials.items()}
        cheapest = min(costs, key=costs.get)
        drop = costs[cheapest] < threshold
        for t in candidates:
            history.append({"round": round_, "term": t, "cost": costs[t], "status": trials[t].status,
                            "sse": trials[t].sse, "sse_before": current.sse,
                            "dropped": bool(drop and t == cheapest)})
        if not drop:
            break
        current = trials[cheapest]
    # the kept terms' costs at the final law (protected ones have none)
    return PruneResult(final=current, costs={t: costs.get(t, np.nan) for t in current.law.terms}, history=history)


class ThresholdSelector:
    """The 3 % rule (Eq. 5.2) as a selector (:data:`humanjoint.laws.methods.SELECTORS` ``three_percent``).

    Parameters
    ----------
    threshold : float
        Smallest mean relative SSE increase that keeps a term (0.03).
    protected : sequence of str
        Terms never dropped (by default the constant).
    """

    def __init__(self, threshold: float = THRESHOLD, protected: Sequence[str] = ("1",)) -> None:
        if not 0 <= threshold < 1:
            raise ValueError(f"threshold must lie in [0, 1), got {threshold!r}")
        self.threshold = float(threshold)
        self.protected = tuple(protected)

    def select(self, start: RefitResult, refit_without: Callable[[RefitResult, str], RefitResult]) -> PruneResult:
        """Cut ``start`` to the terms that pay for themselves (:func:`prune`)."""
        return prune(start, refit_without, threshold=self.threshold, protected=self.protected)
