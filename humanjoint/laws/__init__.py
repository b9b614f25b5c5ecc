"""Predictive stiffness laws (thesis Chapter 5): candidate library, screening, closed-loop refit, 3 % rule.

The steps, one module each: :mod:`.library` (candidate terms and their values),
:mod:`.screen` (selection methods sharing the :class:`.base.Screen` contract),
:mod:`.closed_loop` (coefficients in closed loop), :mod:`.selectors` (Eq. 5.2),
:mod:`.model` (the three steps on a model's training trials), :mod:`.evaluate`
(a law on trials, a model's tables), :mod:`.recovery` (against a synthetic
ground truth), :mod:`.tables` (Tables 5.1-5.5) and :mod:`.thesis` (the
published models). :mod:`.methods` declares the screens and selectors by name.
Names load lazily.
"""

from ..lazy import lazy_getattr

_LAZY = {
    "Screen": ".base",
    "Library": ".library", "design": ".library", "drop_aliases": ".library", "lagged": ".library",
    "trial_signals": ".library",
    "LawFit": ".model", "ScreenSettings": ".model", "TrainingTrial": ".model", "fit_law": ".model",
    "screen_samples": ".model",
    "THRESHOLD": ".selectors", "PruneResult": ".selectors", "ThresholdSelector": ".selectors", "drop_cost": ".selectors",
    "prune": ".selectors",
    "LawScore": ".closed_loop", "RefitResult": ".closed_loop", "refit": ".closed_loop", "score_law": ".closed_loop",
    "LassoScreen": ".screen", "StepwiseScreen": ".screen",
    "SCREENS": ".methods", "SELECTORS": ".methods", "make_screen": ".methods",
}

__all__ = list(_LAZY)


__getattr__ = lazy_getattr(__name__, _LAZY)
