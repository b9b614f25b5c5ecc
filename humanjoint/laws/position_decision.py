"""An imposed-position model's library -- which signals its law may read -- decided by held-out prediction.

The candidate library of an imposed-position law (docs/methods/position.md,
"Laws") is built from the signals θ, θ_op, ω, α and the trial's background
torque T0, with their products. A law over all of them may follow the
training trials through a signal that only happens to move with the
stiffness there (T0 and θ_op move together when a subject pushes harder at
the ends of the range); a library of θ_op alone cannot follow a stiffness
that rises with the contraction. So the library is a choice, weighed like
the others (:mod:`humanjoint.laws.decisions`): each alternative library
runs the whole law method (screen, torque refit, 3 % rule) on part of the
training data and is scored on the rest by the improvement of CONTRACT
section 6 on the torque, ``1 - SSE_law / SSE_const`` (T0 refitted on the
held-out part; higher is better).

The held-out parts: with two or more training trials, each trial left out
in turn; with one, the interpolation folds of
:func:`humanjoint.laws.base.interpolation_folds` (short blocks dealt to five
folds, each scored only where θ_op and T0 lie inside the range of the rest:
a ramp-and-hold trial's contiguous halves would ask every angle term to
extrapolate). **Rule**: the one-SE rule of
:func:`humanjoint.laws.decisions.one_se_choice`, simpler meaning fewer
candidate terms.
"""

from __future__ import annotations

import dataclasses
import logging
from collections.abc import Sequence

import numpy as np

from .decisions import ONE_SE, _row, one_se_choice
from .library import Library

log = logging.getLogger(__name__)

#: decisions.csv's name of the choice
CHOICE = "position.library"


def subset_rows(item, mask: np.ndarray):
    """A :class:`~humanjoint.paradigms.impedance.law.PositionTraining` restricted to the rows of ``mask``.

    Every quantity the screen, the torque refit and the score read is
    pointwise (the law's signals, the perturbation, ω, α, the profile and its
    band, the held reflex torque), so rows can be dropped without recomputing any.
    """
    mask = np.asarray(mask, dtype=bool)
    trial = item.trial
    fields = {f.name: getattr(trial, f.name) for f in dataclasses.fields(trial)}
    sub = dataclasses.replace(trial, **{k: np.asarray(v)[mask] for k, v in fields.items()
                                        if isinstance(v, np.ndarray) and v.shape[:1] == (trial.n,)})
    changes = {"trial": sub}
    for f in dataclasses.fields(item):
        value = getattr(item, f.name)
        if f.name != "trial" and isinstance(value, np.ndarray) and value.shape[:1] == (trial.n,):
            changes[f.name] = value[mask]
    return dataclasses.replace(item, **changes)


def library_folds(training: Sequence) -> list[tuple[list, object, str]]:
    """``(fitted items, held-out item, name)`` per fold (module docstring)."""
    from .base import interpolation_folds

    training = list(training)
    if len(training) >= 2:
        return [([t for j, t in enumerate(training) if j != i], training[i], f"trial {item.trial.number}")
                for i, item in enumerate(training)]
    item = training[0]
    k = np.asarray(item.k, dtype=float)
    n = min(item.trial.n, k.size)
    inputs = np.column_stack([item.trial.target[:n], np.full(n, float(item.T0))])
    folds = interpolation_folds(n, None, k[:n] - np.mean(k[:n]), inputs[:, :1])
    head = subset_rows(item, np.arange(item.trial.n) < n)
    return [([subset_rows(head, train)], subset_rows(head, test), f"fold {i + 1} of trial {item.trial.number}")
            for i, (train, test) in enumerate(folds)]


def decide_library(training: Sequence, alternatives: Sequence[Library], names: Sequence[str], settings: dict):
    """The library of ``alternatives`` the one-SE rule keeps; returns ``(index, decisions.csv rows)``.

    ``settings``: the other keyword arguments of :func:`humanjoint.laws.position.fit_position_law`.
    """
    from ..paradigms.impedance.law import score_law
    from .position import fit_position_law

    folds = library_folds(training)
    scores = []
    for library, name in zip(alternatives, names):
        fold_scores = []
        for fitted, held, _ in folds:
            try:
                fit = fit_position_law(fitted, **{**settings, "library": library})
            except ValueError as exc:  # too few samples, a rank-deficient design
                log.info("library %s: a fold failed (%s)", name, exc)
                fold_scores.append(np.nan)
                continue
            score = score_law(fit.final.law, held, B=fit.final.B, inertia=fit.final.inertia)
            fold_scores.append(float(score["improvement"]))
        scores.append(fold_scores)
        log.info("library %s: held-out scores %s", name, ", ".join(f"{s:.4f}" for s in fold_scores))
    pick, means, ses = one_se_choice(scores, [len(lib.terms) for lib in alternatives])
    how = "leave-one-trial-out" if len(list(training)) > 1 else f"{len(folds)} interpolation folds"
    rule = f"{ONE_SE}: {how} on the torque, whole law method per fold, fewest candidates within one SE of the best"
    return pick, [_row(CHOICE, name, means[i], ses[i], i == pick, rule) for i, name in enumerate(names)]


def library_alternatives(stated: Library, signal_sets: Sequence[Sequence[str]]) -> tuple[list, list]:
    """The stated library and one per signal set of config ``position.laws.decide.signals`` (same limits)."""
    libs, names = [stated], [" ".join(stated.signals)]
    for signals in signal_sets:
        signals = tuple(signals)
        if signals == tuple(stated.signals):
            continue
        libs.append(dataclasses.replace(stated, signals=signals))
        names.append(" ".join(signals))
    return libs, names
