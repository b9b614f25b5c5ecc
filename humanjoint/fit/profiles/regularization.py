"""How closely a profile is fitted to its trial, declared once in :data:`REGULARIZATION`.

``fixed``: the profile method runs to its own stopping rule (the relative and
absolute SSE decreases of ``profiles.solver``, the same for every trial) --
the thesis's choice, fixed by hand.
"""

from __future__ import annotations

from ...registry import Registry


class FixedTolerance:
    """Fit once, to the method's configured stopping rule."""

    def fit(self, method, params, trial, k_start: float | None = None):
        """The fitted ``method`` (a ProfileOptimizer) on ``trial``; its ``result_`` is the profile."""
        return method.fit(params, trial, k_start=k_start)


#: name -> regularization choice (``fit(method, params, trial, k_start)`` returns the fitted method).
REGULARIZATION = Registry("profile regularization")
REGULARIZATION.register("fixed", FixedTolerance, default=True,
                        description="the method's own stopping rule, the same for every trial")
