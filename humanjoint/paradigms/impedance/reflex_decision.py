"""Whether each position trial needs the reflex pathway, decided by held-out torque (docs/methods/position.md).

The reflex pathway (:mod:`.reflex`) adds two gains, a delay δ, a natural
frequency ωn and a damping ζ per trial. Whether it is worth them is not told
by the fitted torque VAF, which any added regressor raises; it is told by
the torque of samples the fit did not see. Each trial is cut into
``n_folds * blocks_per_fold`` contiguous blocks, block j held out in fold
``j mod n_folds`` with ``gap_s`` left out of the fit on each side (the
reflex regressors are low-passed velocity, so a neighbouring sample says
much of a held-out one). In each fold the intrinsic model (K, B, I, T0) and
the intrinsic model with the pathway (δ, ωn, ζ fitted by variable
projection on the kept samples, the gains fitted with the rest) score the
held-out samples by the torque VAF [%]. Blocks of one trial are
interpolation: the perturbation visits the same range in every block.

**Rule**, per trial: the pathway is ``on`` for the trial when the mean
held-out VAF gain over its folds exceeds one standard error of those gains
(the fold-by-fold paired differences) *and* the fit is a reflex in more
than half of them: converged, δ off both its bounds and ωn off its lower
one (:meth:`.reflex.ReflexSpec.not_a_reflex`). A pathway that predicts but
is no reflex in most folds is ``edge`` and stays off. Otherwise ``off``.
Per trial, because a subject's conditions differ: the measured ankle
carries a reflex under plantarflexor contraction and none in one of its
dorsiflexor trials. The subject's verdict (``verdict``) is the same rule on
all its folds, reported beside.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ...io.trial import Trial
from .reflex import NONLINEAR, ReflexSpec, fit_pathway, reflex_columns

#: the rule's name as the decision table gives it
RULE = "per_trial_reflex_on_if_held_out_vaf_gain_exceeds_one_se_and_its_delay_is_identified"
#: the verdicts the rule gives
VERDICTS = ("on", "off", "edge")
#: the table's columns, one row per trial and fold
COLUMNS = ("trial", "fold", "vaf_off", "vaf_on", "gain", *NONLINEAR, "gain_pos", "gain_neg", "at_bound",
           "at_edge", "converged")


@dataclass(frozen=True)
class ReflexDecision:
    """The verdicts (``on``, ``off`` or ``edge``) per trial (``trials``) and of the subject, and the evidence:
    one row per trial and fold (``table``)."""

    verdict: str
    gain: float
    gain_se: float
    table: pd.DataFrame

    @property
    def on(self) -> bool:
        """Whether the subject's folds together say on (the per-trial verdicts are :attr:`trials`)."""
        return self.verdict == "on"

    @functools.cached_property  # read per trial by on_trial and summary_of: the groupby once, not per call
    def trials(self) -> dict:
        """Trial number -> ``{"verdict", "gain", "gain_se", "not_a_reflex"}``: the rule on that trial's folds."""
        out = {}
        for number, folds in self.table.groupby("trial", sort=True):
            decided, mean, se = verdict(folds.gain.to_numpy(dtype=float), _identified(folds))
            out[int(number)] = {"verdict": decided, "gain": mean, "gain_se": se,
                                "not_a_reflex": float(1.0 - _identified(folds).mean())}
        return out

    def on_trial(self, number: int) -> bool:
        return self.trials.get(int(number), {}).get("verdict") == "on"

    def summary_of(self, number: int) -> dict:
        """The constant table's verdict columns for trial ``number``."""
        row = self.trials.get(int(number), {"verdict": "off", "gain": np.nan, "gain_se": np.nan,
                                            "not_a_reflex": np.nan})
        return {"reflex_decided": row["verdict"], "reflex_vaf_gain": row["gain"], "reflex_vaf_gain_se": row["gain_se"],
                "reflex_at_edge": row["not_a_reflex"], "reflex_rule": RULE}

    @property
    def summary(self) -> dict:
        """The subject's verdict in the constant table's columns (all its folds together)."""
        t = self.table
        return {"reflex_decided": self.verdict, "reflex_vaf_gain": self.gain, "reflex_vaf_gain_se": self.gain_se,
                "reflex_at_edge": float(1.0 - _identified(t).mean()) if len(t) else np.nan,
                "reflex_rule": RULE}


def _identified(folds: pd.DataFrame) -> np.ndarray:
    """Per fold, whether the pathway is a reflex: converged, delay off its bounds, ωn off its lower bound."""
    return (~folds.at_edge.astype(bool) & folds.converged.astype(bool)).to_numpy(dtype=bool)


def verdict(gains: np.ndarray, identified: np.ndarray) -> tuple[str, float, float]:
    """The rule on the folds' paired VAF gains and whether each fold's pathway was identified (off its bounds)."""
    gains = np.asarray(gains, dtype=float)
    if gains.size < 2 or not np.all(np.isfinite(gains)):
        return "off", float(np.nanmean(gains)) if gains.size else np.nan, np.nan
    mean, se = float(np.mean(gains)), float(np.std(gains, ddof=1) / np.sqrt(gains.size))
    if not mean > se:
        return "off", mean, se
    return ("on" if np.mean(identified) > 0.5 else "edge"), mean, se


def trial_folds(n: int, dt: float, n_folds: int = 5, blocks_per_fold: int = 4, gap_s: float = 0.1):
    """``(fit_mask, test_mask)`` per fold of an ``n``-sample trial at step ``dt`` [s] (module docstring).

    Not :func:`humanjoint.laws.base.interpolation_folds` (the same interleaved blocks): the gap here is a fixed
    ``gap_s`` for the reflex filter's memory, there the residual's decorrelation length, which also trims test rows.
    """
    edges = np.linspace(0, n, n_folds * blocks_per_fold + 1).round().astype(int)
    gap = int(round(gap_s / dt))
    folds = []
    for f in range(n_folds):
        test = np.zeros(n, dtype=bool)
        fit = np.ones(n, dtype=bool)
        for j in range(f, n_folds * blocks_per_fold, n_folds):
            a, b = edges[j], edges[j + 1]
            test[a:b] = True
            fit[max(0, a - gap):min(n, b + gap)] = False
        if test.any() and fit.sum() > 20:
            folds.append((fit, test))
    return folds


def decide_reflex(trials: Sequence[Trial], spec: ReflexSpec | None = None, **fold_options) -> ReflexDecision:
    """The pathway on, off or edge for each of these trials of one subject, and for the subject (module docstring)."""
    from .constants import design, torque, vaf

    spec = spec or ReflexSpec()
    rows = []
    for trial in trials:
        X0, y = design(trial), torque(trial)
        grid = {}  # the start grid's regressors over the whole trial: the same in every fold
        for f, (fit, test) in enumerate(trial_folds(trial.n, trial.dt, **fold_options)):
            off = np.linalg.lstsq(X0[fit], y[fit], rcond=None)[0]
            path = fit_pathway(trial, X0, y, spec, rows=fit, grid_columns=grid)
            X = np.column_stack([X0, reflex_columns(trial, *(path[name] for name in NONLINEAR))])
            c = np.linalg.lstsq(X[fit], y[fit], rcond=None)[0]
            vaf_off, vaf_on = vaf(y[test], X0[test] @ off), vaf(y[test], X[test] @ c)
            rows.append({"trial": trial.number, "fold": f + 1, "vaf_off": vaf_off, "vaf_on": vaf_on,
                         "gain": vaf_on - vaf_off, **{name: path[name] for name in NONLINEAR},
                         "gain_pos": float(c[-2]), "gain_neg": float(c[-1]), "at_bound": " ".join(path["at_bound"]),
                         "at_edge": bool(path["not_a_reflex"]), "converged": path["converged"]})
    table = pd.DataFrame(rows, columns=list(COLUMNS))
    decided, mean, se = verdict(table.gain.to_numpy(dtype=float), _identified(table))
    return ReflexDecision(decided, mean, se, table)
