"""Position laws on trials they were not fitted on (docs/methods/position.md, "Validation").

The impedance forms of the strategies of :data:`humanjoint.validation.strategies.STRATEGIES`,
each scored by the torque of the held-out trial (the paradigm's
:func:`humanjoint.paradigms.impedance.law.score_law`: VAF and ``1 - SSE_law / SSE_const``):

* ``as_is`` -- the model's law, B and I as fitted, on every position trial of
  every subject (training trials flagged ``train``);
* ``leave_one_out`` -- for each training trial of a model with at least two:
  the law's terms refitted on the other training trials (coefficients, B, I,
  an offset per trial: :func:`humanjoint.paradigms.impedance.law.refit_law`),
  scored on the one left out;
* ``rescreen`` -- the same folds, the whole law method re-run on the other
  training trials: their profiles screened, the torque refit, the 3 % rule
  (:func:`humanjoint.laws.position.fit_position_law`), so that the held-out
  trial judges the method and not only the coefficients.
* ``halves`` -- each training trial that moves its operating angle (a
  ramp-and-hold trial), cut at the middle of its time: the whole law method
  run on the first half (its profile's samples there; the model's settings,
  so with one training trial the decisions take interpolation folds of that
  half) and scored on the second half's samples whose operating angle lies
  inside the range the first half visited (interpolation, never
  extrapolation, as the decisions' folds; a trial keeping less than a quarter
  of its second half is not scored);
* ``halves_quadratic`` -- the baseline a user would fit instead, on the same
  halves: k a quadratic of the operating angle (:data:`QUADRATIC`), its
  coefficients, B, I and T0 by least squares of the first half's torque, scored
  on the second half the same way. The law method earns its place on such a
  trial where ``halves`` beats it.

The halves are scored as every strategy is, by the scored samples' torque
against their own constant fit. The second half is new data only in time: the
profile the first half's screen reads was smoothed over the whole trial, so
near the cut it has seen a fraction of a second of the second half (the
smoother's span). A sweep that visits every angle in each half (the synthetic
A6) keeps all of its second half; a trial whose angles come in a random order
keeps the part of its second half inside the first half's angles.

A strategy is a function ``(PositionFold) -> row or None`` (None: it does not
score that trial); :func:`validate_position_model` runs those configured on
every position trial.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .. import status as st
from ..paradigms.impedance.law import PositionLaw, PositionTraining, refit_law, score_law
from .strategies import for_paradigm

#: Columns of ``results/validation/position/{model}.csv``.
POSITION_VALIDATION_COLUMNS = ("model", "subject", "trial", "strategy", "train", "improvement", "vaf_law", "vaf_const",
                               "sse_law", "sse_const", "status", "terms")


@dataclass(frozen=True)
class PositionFold:
    """What a strategy needs to score one position trial.

    Attributes
    ----------
    law, B, inertia : PositionLaw, float, float
        The model as fitted (its damping [N m s/rad] and inertia [kg m^2]).
    item : PositionTraining
        The scored trial with its constant T0 (and held reflex torque).
    is_train : bool
        Whether the model was trained on it.
    others : tuple of PositionTraining
        The model's other training trials, with their profiles (k and band).
    profiled : PositionTraining or None
        The scored trial with its own profile (k and band) when it is a training trial (``halves``).
    settings : mapping
        :func:`humanjoint.laws.position.fit_position_law`'s keyword arguments (the model's method).
    """

    law: PositionLaw
    B: float
    inertia: float
    item: PositionTraining
    is_train: bool
    others: tuple = ()
    settings: Mapping = field(default_factory=dict)
    profiled: PositionTraining | None = None


def _scored(score: Mapping, law: PositionLaw, train: bool, status: str = st.OK) -> dict:
    """A row's values: the score, and the refit's status when that is not ``ok`` (then no improvement)."""
    row = {**score, "train": train, "terms": " ".join(law.terms)}
    if status != st.OK:
        row.update(status=status, improvement=np.nan)
    return row


def as_is(fold: PositionFold) -> dict:
    """The model's law, B and I as fitted."""
    return _scored(score_law(fold.law, fold.item, B=fold.B, inertia=fold.inertia), fold.law, fold.is_train)


def leave_one_out(fold: PositionFold) -> dict | None:
    """A training trial left out: the law's terms, B, I and the offsets refitted on the others."""
    if not fold.is_train or not fold.others:
        return None
    refit = refit_law(fold.law.terms, fold.others, k_bounds=(fold.law.k_min, fold.law.k_max))
    return _scored(score_law(refit.law, fold.item, B=refit.B, inertia=refit.inertia), refit.law, False, refit.status)


def rescreen(fold: PositionFold) -> dict | None:
    """A training trial left out: the whole law method (screen, refit, 3 % rule) re-run on the others."""
    from ..laws.position import fit_position_law

    if not fold.is_train or not fold.others:
        return None
    fit = fit_position_law(list(fold.others), **fold.settings)
    final = fit.final
    return _scored(score_law(final.law, fold.item, B=final.B, inertia=final.inertia), final.law, False, fit.status)


#: The ``halves_quadratic`` baseline's terms: k = c0 + c1 θ_op + c2 θ_op².
QUADRATIC = ("1", "theta_op", "theta_op^2")
#: The least share of a second half whose operating angle lies inside the first half's range for the halves to
#: score it: below it the second half is mostly extrapolation.
MIN_INSIDE = 0.25


def halves_of(fold: PositionFold) -> tuple[PositionTraining, PositionTraining] | None:
    """(first half with its profile, the second half's samples whose θ_op lies inside the first half's range) of
    a training ramp-and-hold trial, cut at the middle of its time; None when the trial is not a training trial,
    has no profile, holds one operating angle (θ_op moving less than the perturbation, in standard deviations:
    the criterion of the noise estimate's model), or keeps less than :data:`MIN_INSIDE` of its second half
    inside that range."""
    from ..laws.position_decision import subset_rows
    from ..paradigms.impedance.constants import perturbation

    if not fold.is_train or fold.profiled is None:
        return None
    trial = fold.item.trial
    if not np.std(trial.target) > np.std(perturbation(trial)):
        return None
    t, op = np.asarray(trial.t, dtype=float), np.asarray(trial.target, dtype=float)
    first = t < t[0] + 0.5 * (t[-1] - t[0])
    inside = ~first & (op >= op[first].min()) & (op <= op[first].max())  # interpolation, never extrapolation
    if inside.sum() < MIN_INSIDE * (~first).sum():
        return None
    return subset_rows(fold.profiled, first), subset_rows(fold.item, inside)


def halves(fold: PositionFold) -> dict | None:
    """A training ramp-and-hold trial's first half trains the whole law method; its second half scores it."""
    from ..laws.position import fit_position_law

    parts = halves_of(fold)
    if parts is None:
        return None
    first, second = parts
    fit = fit_position_law([first], **fold.settings)
    final = fit.final
    return _scored(score_law(final.law, second, B=final.B, inertia=final.inertia), final.law, False, fit.status)


def halves_quadratic(fold: PositionFold) -> dict | None:
    """The same halves, k a quadratic of θ_op fitted by least squares of the first half's torque."""
    parts = halves_of(fold)
    if parts is None:
        return None
    first, second = parts
    refit = refit_law(QUADRATIC, [first], k_bounds=(fold.law.k_min, fold.law.k_max))
    return _scored(score_law(refit.law, second, B=refit.B, inertia=refit.inertia), refit.law, False, refit.status)


def validate_position_model(model: str, law: PositionLaw, B: float, inertia: float,
                            items: Mapping[tuple, PositionTraining], train: Sequence[tuple],
                            profiles: Mapping[tuple, PositionTraining] | None = None,
                            settings: Mapping | None = None, strategies: Sequence[str] | None = None) -> pd.DataFrame:
    """Rows of :data:`POSITION_VALIDATION_COLUMNS` for one model, strategy by strategy, trial by trial.

    Parameters
    ----------
    items : mapping
        (subject, trial) -> every scored trial with its T0 (and held reflex torque).
    train : sequence of tuple
        The model's training keys.
    profiles : mapping, optional
        (subject, trial) -> the training trials with their profiles (``k``, ``k_band``); the refits
        of the held-out folds train on these (default: ``items``, enough for ``leave_one_out``).
    settings : mapping, optional
        The model's law method (:func:`humanjoint.laws.position.fit_position_law` keywords; ``rescreen``).
    strategies : sequence of str, optional
        Names of :data:`humanjoint.validation.strategies.STRATEGIES` (default: its defaults); those
        the impedance paradigm has run.
    """
    run = for_paradigm("impedance", strategies)
    profiles = items if profiles is None else profiles
    present = [key for key in train if key in items and key in profiles]
    rows = []
    for name, strategy in run.items():
        for key, item in sorted(items.items()):
            others = tuple(profiles[k] for k in present if k != key)
            fold = PositionFold(law, B, inertia, item, key in train, others, dict(settings or {}),
                                profiles.get(key) if key in present else None)
            row = strategy(fold)
            if row is not None:
                rows.append({"model": model, "subject": key[0], "trial": key[1], "strategy": name,
                             **{k: row[k] for k in POSITION_VALIDATION_COLUMNS[4:]}})
    return pd.DataFrame(rows, columns=list(POSITION_VALIDATION_COLUMNS))
