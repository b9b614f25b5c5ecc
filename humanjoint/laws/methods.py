"""The swappable steps of the law stage, declared once: term screens and selectors (thesis Section 5.2).

* :data:`SCREENS` (``laws.screen.method``): how the optimized k(t) is fitted
  on the candidate library and which terms leave the screen (Eq. 5.1);
* :data:`SELECTORS` (``laws.prune.method``): how the closed-loop law is cut
  to the terms that pay for themselves (the thesis's 3 % rule, Eq. 5.2);
* :data:`SE_METHODS` (``laws.se.method``): how the standard errors of the
  coefficients and freed constants allow for autocorrelated residuals.

Entries load lazily, so that reading the names does not import the methods.
The entry registered ``default=True`` is what code given no name uses
(:meth:`humanjoint.registry.Registry.default`) and the schema's default: no
call site has a default of its own.
"""

from __future__ import annotations

from collections.abc import Mapping

from ..registry import Registry

#: name -> Screen class (``fit(terms, X, y, weights)`` returns self; :mod:`.base`).
SCREENS = Registry("screen method")
SCREENS.register("stepwise", "humanjoint.laws.screen:StepwiseScreen",
                 description="bidirectional stepwise least squares by an information criterion")
SCREENS.register("lasso", "humanjoint.laws.screen:LassoScreen",
                 description="an L1 path, OLS on each penalty's survivors, the best by the criterion")
# path screens: each proposes supports of growing size, the shared size rule (laws.screen.rule) picks one
SCREENS.register("forward", "humanjoint.laws.screen:ForwardPathScreen", default=True,
                 description="forward stepwise least squares along the whole path, the size by the size rule")
SCREENS.register("lasso_path", "humanjoint.laws.screen:LassoPathScreen",
                 description="the lasso's survivor sets, the size by the size rule")
SCREENS.register("stlsq", "humanjoint.laws.sparse:STLSQScreen",
                 description="PySINDy's STLSQ over a threshold grid, the size by the size rule")
SCREENS.register("sr3", "humanjoint.laws.sparse:SR3Screen",
                 description="PySINDy's SR3 (L0) over a threshold grid, the size by the size rule")
SCREENS.register("ssr", "humanjoint.laws.sparse:SSRScreen",
                 description="PySINDy's SSR (backward elimination), the size by the size rule")
SCREENS.register("frols", "humanjoint.laws.sparse:FROLSScreen",
                 description="SysIdentPy's FROLS (terms by error reduction ratio), the size by the size rule")

#: name -> selector class (``select(start, refit_without)`` returns a PruneResult; :mod:`.selectors`).
SELECTORS = Registry("selector")
SELECTORS.register("three_percent", "humanjoint.laws.selectors:ThresholdSelector", default=True,
                   description="Eq. 5.2: drop the cheapest term while its mean relative SSE cost is under the threshold")

#: name -> standard-error method (``standard_errors(jac, residual, segments)``; :mod:`.uncertainty`), config
#: ``laws.se``. The default is the one whose +-2 SE intervals covered the truth on held-out synthetic
#: subjects (docs/methods/standard-errors.md, tests/laws/test_se_coverage.py).
SE_METHODS = Registry("standard-error method")
SE_METHODS.register("iid", "humanjoint.laws.uncertainty:IidErrors",
                    description="independent residuals of one variance (Gauss-Newton / OLS)")
SE_METHODS.register("hac", "humanjoint.laws.uncertainty:HacErrors", default=True,
                    description="Newey-West sandwich within each run of samples, Andrews' AR(1) bandwidth")
SE_METHODS.register("block_bootstrap", "humanjoint.laws.uncertainty:BlockBootstrapErrors",
                    description="moving-block bootstrap of the scores over time, Politis-White block length")


def make_screen(method: str | None = None, **settings):
    """A screen by name (None: the registry's default) with its settings (``rule``, ``criterion``, ``max_terms``, ...)."""
    return SCREENS.create(method or SCREENS.default(), **settings)


def screen_options(method: str, settings: dict) -> dict:
    """The entries of ``settings`` (config ``laws.screen``) that screen ``method`` takes.

    The configuration holds the settings of every screen (``criterion`` for the
    stepwise and lasso screens, ``rule`` for the path screens, ...); each
    method gets the ones its constructor names.
    """
    import inspect

    accepted = set(inspect.signature(SCREENS.get(method).__init__).parameters) - {"self"}
    return {k: v for k, v in settings.items() if k in accepted}


def selector_options(method: str, settings: Mapping) -> dict:
    """The entries of ``settings`` (config ``prune``) that selector ``method`` takes besides the threshold and
    the protected terms every selector is given (the schema offers every selector's settings, one block)."""
    import inspect

    accepted = set(inspect.signature(SELECTORS.get(method).__init__).parameters) - {"self", "threshold", "protected"}
    return {k: v for k, v in settings.items() if k in accepted}

