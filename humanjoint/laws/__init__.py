"""Predictive stiffness laws (thesis Chapter 5): candidate library, screening, closed-loop refit, 3 % rule.

The steps, one module each: :mod:`.library` (candidate terms and their values),
:mod:`.screen` (selection methods sharing the :class:`.base.Screen` contract),
:mod:`.refit` (coefficients in closed loop), :mod:`.prune` (Eq. 5.2),
:mod:`.model` (the three steps on a model's training trials), :mod:`.stage`
(the workflow's files), :mod:`.recovery` (against a synthetic ground truth),
:mod:`.tables` (Tables 5.1-5.5) and :mod:`.thesis` (the published models).
"""

from .base import Screen
from .library import Library, design, drop_aliases, lagged, trial_signals
from .model import LawFit, ScreenSettings, TrainingTrial, fit_law, screen_samples
from .prune import THRESHOLD, PruneResult, drop_cost, prune
from .refit import LawScore, RefitResult, refit, score_law
from .screen import SCREENS, LassoScreen, StepwiseScreen, make_screen

__all__ = ["SCREENS", "THRESHOLD", "LassoScreen", "LawFit", "LawScore", "Library", "PruneResult", "RefitResult",
           "Screen", "ScreenSettings", "StepwiseScreen", "TrainingTrial", "design", "drop_aliases", "drop_cost",
           "fit_law", "lagged", "make_screen", "prune", "refit", "score_law", "screen_samples", "trial_signals"]
