"""The swappable steps of the law stage, declared once: term screens and selectors (thesis Section 5.2).

* :data:`SCREENS` (``laws.screen.method``): how the optimized k(t) is fitted
  on the candidate library and which terms leave the screen (Eq. 5.1);
* :data:`SELECTORS` (``laws.selectors.method``): how the closed-loop law is cut
  to the terms that pay for themselves (the thesis's 3 % rule, Eq. 5.2).

Entries load lazily, so that reading the names does not import the methods.
"""

from __future__ import annotations

from ..registry import Registry

#: name -> Screen class (``fit(terms, X, y, weights)`` returns self; :mod:`.base`).
SCREENS = Registry("screen method")
SCREENS.register("stepwise", "humanjoint.laws.screen:StepwiseScreen", default=True,
                 description="bidirectional stepwise least squares by an information criterion")
SCREENS.register("lasso", "humanjoint.laws.screen:LassoScreen",
                 description="an L1 path, OLS on each penalty's survivors, the best by the criterion")

#: name -> selector class (``select(start, refit_without)`` returns a PruneResult; :mod:`.selectors`).
SELECTORS = Registry("selector")
SELECTORS.register("three_percent", "humanjoint.laws.selectors:ThresholdSelector", default=True,
                   description="Eq. 5.2: drop the cheapest term while its mean relative SSE cost is under the threshold")


def make_screen(method: str = "stepwise", **settings):
    """A screen by name with its settings (``criterion``, ``max_terms``, ...)."""
    return SCREENS.create(method, **settings)
