"""Whether a subject's position trials need the reflex pathway, decided by held-out torque (docs/methods/position.md).

The reflex pathway (:mod:`.reflex`) adds two gains, a delay δ and a
low-pass time constant τ per trial. Whether it is worth them is not told by
the fitted torque VAF, which any added regressor raises; it is told by the
torque of samples the fit did not see. Each trial is cut into
``n_folds * blocks_per_fold`` contiguous blocks, block j held out in fold
``j mod n_folds`` with ``gap_s`` left out of the fit on each side (the
reflex regressors are low-pass filtered velocity, so a neighbouring sample
says much of a held-out one). In each fold the intrinsic model (K, B, I, T0)
and the intrinsic model with the pathway (δ and τ chosen on the grid by the
fitted SSE, the gains fitted with the rest) are fitted on the kept samples
and score the held-out ones by the torque VAF [%]. Blocks of one trial are
interpolation: the perturbation visits the same range in every block.

**Rule**: the pathway is on for the subject when the mean held-out VAF
gain over all its trials' folds exceeds one standard error of those gains
(the fold-by-fold paired differences); off otherwise. The grid edge is
reported: a δ or τ chosen on the edge of its grid in most folds says the
pathway there fits something other than a reflex, whatever the VAF.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ...io.trial import Trial
from .reflex import ReflexSpec, reflex_columns

#: the rule's name as the decision table gives it
RULE = "reflex_on_if_held_out_vaf_gain_exceeds_one_se"


@dataclass(frozen=True)
class ReflexDecision:
    """The subject's verdict and the evidence: one row per trial and fold (``table``)."""

    on: bool
    gain: float
    gain_se: float
    table: pd.DataFrame

    @property
    def summary(self) -> dict:
        t = self.table
        return {"reflex_decided": "on" if self.on else "off", "reflex_vaf_gain": self.gain,
                "reflex_vaf_gain_se": self.gain_se, "reflex_at_edge": float(t.at_edge.mean()) if len(t) else np.nan,
                "reflex_rule": RULE}


def _fold_moments(W, X0, y, R=None, fixed=None):
    """Per fold (rows of the 0/1 weights ``W``) the Gram matrix, ``X'y`` and ``y'y`` of ``[X0, R]``.

    ``fixed``: this function's result for ``X0`` alone (its blocks are reused).
    """
    if R is None:
        n, p = X0.shape
        G = (W @ (X0[:, :, None] * X0[:, None, :]).reshape(n, p * p)).reshape(-1, p, p)
        return G, W @ (X0 * y[:, None]), W @ (y * y)
    G0, b0, yy = fixed
    n, p = X0.shape
    q = R.shape[1]
    cross = (W @ (X0[:, :, None] * R[:, None, :]).reshape(n, p * q)).reshape(-1, p, q)
    RR = (W @ (R[:, :, None] * R[:, None, :]).reshape(n, q * q)).reshape(-1, q, q)
    G = np.concatenate([np.concatenate([G0, cross], axis=2),
                        np.concatenate([cross.transpose(0, 2, 1), RR], axis=2)], axis=1)
    return G, np.concatenate([b0, W @ (R * y[:, None])], axis=1), yy


def _solve(G: np.ndarray, b: np.ndarray, yy: float) -> tuple[np.ndarray, float]:
    """Least squares from the normal equations ``G c = b``: coefficients and SSE (``yy = y'y``)."""
    c = np.linalg.lstsq(G, b, rcond=None)[0]
    return c, float(yy - 2.0 * c @ b + c @ G @ c)


def trial_folds(n: int, dt: float, n_folds: int = 5, blocks_per_fold: int = 4, gap_s: float = 0.1):
    """``(fit_mask, test_mask)`` per fold of an ``n``-sample trial at step ``dt`` [s] (module docstring)."""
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
    """The pathway on or off for these trials of one subject (module docstring)."""
    from .constants import design, torque, vaf

    spec = spec or ReflexSpec()
    rows = []
    for trial in trials:
        X0, y = design(trial), torque(trial)
        folds = trial_folds(trial.n, trial.dt, **fold_options)
        W = np.array([fit for fit, _ in folds], dtype=float)  # (folds, N): 1 on each fold's fitted samples
        fixed = _fold_moments(W, X0, y)
        off = [_solve(G, b, yy) for G, b, yy in zip(*fixed)]
        best = [None] * len(folds)
        for key in ((d, tau) for d in spec.delays_s for tau in spec.taus_s):
            # the grid is 300 points: the folds' normal equations are bordered by the two reflex columns
            for f, (G, b, yy) in enumerate(zip(*_fold_moments(W, X0, y, reflex_columns(trial, *key), fixed))):
                c, sse = _solve(G, b, yy)
                if best[f] is None or sse < best[f][0]:
                    best[f] = (sse, key, c)
        for f, (_, test) in enumerate(folds):
            vaf_off = vaf(y[test], X0[test] @ off[f][0])
            _, (delay, tau), c = best[f]
            X = np.column_stack([X0, reflex_columns(trial, delay, tau)])
            vaf_on = vaf(y[test], X[test] @ c)
            edge = delay in (min(spec.delays_s), max(spec.delays_s)) or tau in (min(spec.taus_s), max(spec.taus_s))
            rows.append({"trial": trial.number, "fold": f + 1, "vaf_off": vaf_off, "vaf_on": vaf_on,
                         "gain": vaf_on - vaf_off, "delay_s": delay, "tau_s": tau, "at_edge": bool(edge)})
    table = pd.DataFrame(rows, columns=["trial", "fold", "vaf_off", "vaf_on", "gain", "delay_s", "tau_s", "at_edge"])
    gains = table.gain.to_numpy(dtype=float)
    if gains.size < 2 or not np.all(np.isfinite(gains)):
        return ReflexDecision(False, float(np.nanmean(gains)) if gains.size else np.nan, np.nan, table)
    mean, se = float(np.mean(gains)), float(np.std(gains, ddof=1) / np.sqrt(gains.size))
    return ReflexDecision(mean > se, mean, se, table)
