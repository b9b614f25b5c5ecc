"""The law of an imposed-position model from its training trials (docs/methods/position.md, "Laws").

The three steps of thesis Section 5.2, with the torque in place of the
closed-loop angle, over the signals of :data:`humanjoint.paradigms.impedance.law.POSITION_SIGNAL_SET`
(the law and its two hooks, :func:`~humanjoint.paradigms.impedance.law.refit_law`
and :func:`~humanjoint.paradigms.impedance.law.score_law`, are the paradigm's):

1. **screen** (Eq. 5.1): the optimized k(t) of the training trials (the
   ``full`` profile by default) against the library, by a screen of
   :data:`humanjoint.laws.methods.SCREENS`, on the samples of a rule of
   :mod:`humanjoint.laws.samples` (by default every sample after the first
   second, one per 20 ms: :data:`humanjoint.laws.samples.POSITION_SAMPLES`);
2. **refit** on the torque, exact least squares (the paradigm's refit);
3. **3 % rule** (Eq. 5.2) by a selector of :data:`humanjoint.laws.methods.SELECTORS`
   on the torque SSE, each reduced law refitted exactly.

Also the model's ``fit.json`` and its law against a synthetic subject's hidden k(θ_op).
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..paradigms.impedance.law import (
    K_BOUNDS,
    POSITION_SIGNAL_SET,
    PositionLaw,
    PositionRefit,
    PositionTraining,
    law_signals,
    refit_law,
)
from .base import run_screen
from .decisions import held_out_by_training
from .library import Library
from .methods import SCREENS, SELECTORS, screen_options, selector_options
from .samples import POSITION_SAMPLES, SampleRule, Source, check_enough, select
from .selectors import THRESHOLD


@dataclass
class PositionLawFit:
    """A position model's law and what happened on the way (cf. :class:`humanjoint.laws.model.LawFit`)."""

    screen: object
    start: PositionRefit
    final: PositionRefit
    pruned: object
    aliases: dict
    n_samples: int
    seconds: float
    status: str
    candidates: int = 0
    history: list = field(default_factory=list)
    #: decisions.csv rows of the choices weighed before the screen (:mod:`humanjoint.laws.position_decision`)
    decisions: list = field(default_factory=list)


def screen_sources(training: Sequence[PositionTraining]) -> list[Source]:
    """Eq. 5.1's rows of every training trial: k(t) against the signals of the same sample (no delay)."""
    sources = []
    for item in training:
        trial = item.trial
        n = min(trial.n, np.asarray(item.k).size)
        sources.append(Source(f"{trial.subject} position trial {trial.number}", trial.t[:n],
                              np.asarray(item.k, dtype=float)[:n], law_signals(trial, item.T0)[:n],
                              band=None if item.k_band is None else np.asarray(item.k_band)[:n]))
    return sources


def fit_position_law(training: Sequence[PositionTraining], *, library: Library | Sequence[str] | None = None,
                     screen_method: str | None = None, screen_options: Mapping | None = None,
                     samples: SampleRule = POSITION_SAMPLES, selector: str | None = None, threshold: float = THRESHOLD,
                     selector_options: Mapping | None = None, keep_constant: bool = True, k_bounds: tuple[float, float] = K_BOUNDS,
                     decide_signals: Sequence[Sequence[str]] | None = None) -> PositionLawFit:
    """Screen the profiles, refit on the torque, prune by the 3 % rule (module docstring).

    Parameters
    ----------
    training : sequence of PositionTraining
        The training trials with their optimized k(t) (and band, for ``samples`` rule ``band``).
    library : Library or sequence of str, optional
        The candidate terms over :data:`~humanjoint.paradigms.impedance.law.POSITION_SIGNAL_SET`
        (default: the library of docs/model.md's limits).
    screen_method, screen_options : str, mapping
        The screen and its settings (default: the registry's default screen, its constructor's settings).
    samples : SampleRule
        The screened samples.
    selector : str, optional
        The selector (default: the registry's, the 3 % rule), with ``threshold`` and its own settings
        ``selector_options``.
    keep_constant : bool
        The constant term is kept by the screen and never dropped.
    k_bounds : (float, float)
        The law's output bounds [N m/rad].
    decide_signals : sequence of sequences of str, optional
        Other signal sets of the library, weighed against ``library`` by held-out prediction
        (:func:`humanjoint.laws.position_decision.decide_library`; config ``position.laws.decide.signals``).
    """
    started = time.perf_counter()
    library = Library(over=POSITION_SIGNAL_SET) if library is None else library
    decided = []
    if decide_signals and isinstance(library, Library):
        from .position_decision import decide_library, library_alternatives

        libs, names = library_alternatives(library, decide_signals)
        if len(libs) > 1:
            others = dict(screen_method=screen_method, screen_options=screen_options, samples=samples,
                          selector=selector, threshold=threshold, selector_options=selector_options,
                          keep_constant=keep_constant, k_bounds=k_bounds)
            pick, decided = decide_library(training, libs, names, others)
            library = libs[pick]
    terms = tuple(library.terms if isinstance(library, Library) else library)
    rows = select(screen_sources(training), samples, fallback="all")
    check_enough(rows, samples, key="position.laws")
    screen, _, aliases = run_screen(rows, terms, screen_method or SCREENS.default(), screen_options, keep_constant,
                                    POSITION_SIGNAL_SET,
                                    prepare=lambda screen: held_out_by_training(screen, len(training)))
    start = refit_law(screen.terms_, training, k_bounds=k_bounds)

    def refit_without(current: PositionRefit, term: str) -> PositionRefit:
        return refit_law([t for t in current.law.terms if t != term], training, k_bounds=k_bounds)

    protected = ("1",) if keep_constant else ()
    pruned = SELECTORS.create(selector or SELECTORS.default(), threshold=threshold,
                              protected=protected, **dict(selector_options or {})).select(start, refit_without)
    final = pruned.final
    return PositionLawFit(screen, start, final, pruned, aliases, rows.n, time.perf_counter() - started,
                          final.status, len(terms), pruned.history, decided)


def settings_from_config(position_cfg: Mapping, laws_cfg: Mapping) -> dict:
    """Keyword arguments of :func:`fit_position_law` from config ``position`` (its library, sample rule and
    k bounds) and ``laws`` (the screen and the 3 % rule; registry defaults for what is missing)."""
    lib = dict(position_cfg.get("laws") or {})
    screen = dict((laws_cfg or {}).get("screen") or {})
    prune = dict((laws_cfg or {}).get("prune") or {})
    bounds = tuple((position_cfg.get("profiles") or {}).get("k_bounds", K_BOUNDS))
    method = screen.get("method") or SCREENS.default()
    samples = SampleRule(str(lib.get("samples", POSITION_SAMPLES.rule)), skip_s=float(lib.get("skip_s", POSITION_SAMPLES.skip_s)),
                         stride_s=float(lib.get("stride_s", POSITION_SAMPLES.stride_s)))
    return {"library": Library.from_config(lib, over=POSITION_SIGNAL_SET), "screen_method": method,
            "screen_options": screen_options(method, screen),  # the entries the method's constructor names
            "samples": samples, "selector": str(prune.get("method") or SELECTORS.default()),
            "selector_options": selector_options(str(prune.get("method") or SELECTORS.default()), prune),
            "threshold": float(prune.get("threshold", THRESHOLD)), "keep_constant": bool(prune.get("keep_constant", True)),
            "k_bounds": (float(bounds[0]), float(bounds[1])),
            "decide_signals": [list(v) for v in (dict(lib.get("decide") or {}).get("signals") or [])]}


def model_summary(name: str, train: Sequence[Mapping], fit: PositionLawFit, settings: Mapping,
                  training: Sequence[PositionTraining], scores: Sequence[Mapping]) -> dict:
    """A position model's ``fit.json``: status, terms, B and I, per-training-trial scores, the screen, timings.

    The screen's ``samples`` is recorded when it is not the default rule (``all``).
    """
    law, rule = fit.final.law, settings["samples"]
    screen = {"method": settings["screen_method"], **settings["screen_options"]}
    if rule.rule != POSITION_SAMPLES.rule:
        screen["samples"] = rule.rule
    screen.update({"skip_s": rule.skip_s, "stride_s": rule.stride_s, "n_samples": fit.n_samples,
                   "n_candidates": fit.candidates, "n_aliases": len(fit.aliases), "terms": list(fit.screen.terms_)})
    return {"model": name, "task": "position", "train": [dict(t) for t in train], "status": fit.status,
            "message": fit.final.message, "terms": list(law.terms), "B": fit.final.B, "I": fit.final.inertia,
            "k_bounds": list(settings["k_bounds"]),
            **{key: [s[key] for s in scores] for key in ("sse_law", "sse_const", "improvement", "vaf_law", "vaf_const")},
            "T0": [item.T0 for item in training], "screen": screen,
            "refit_start": {"status": fit.start.status, "sse": fit.start.sse, "terms": list(fit.start.law.terms)},
            "threshold": settings["threshold"], "seconds": fit.seconds}


def law_recovery(model: str, subject: str, law: PositionLaw, truth, fit: Mapping, T0s: Sequence[float],
                 n_points: int = 41) -> list[dict]:
    """A position law against a synthetic subject's hidden k(θ_op) (``truth``: a :class:`humanjoint.synth.position.PositionTruth`).

    One ``curve`` row: over the operating angles of the truth's holds, the
    law's k at rest (``theta = theta_op``, no motion, the subject's mean T0)
    against the hidden k -- RMS error [N m/rad], relative to the hidden k's
    mean, correlation -- and the model's B and I against the true ones. One
    ``term`` row per term of the law: ``angle`` when it reads only the angles
    (what the hidden law depends on), ``other`` when it reads motion or T0
    (which the hidden k does not).
    """
    angles = np.asarray(truth.angles_rad, dtype=float)
    grid = np.linspace(angles.min(), angles.max(), n_points)
    T0 = float(np.mean(T0s)) if len(T0s) else 0.0
    signals = np.column_stack([grid, grid, np.zeros_like(grid), np.zeros_like(grid), np.full_like(grid, T0)])
    k_law = law(signals)
    k_true = truth.k(grid)
    err = k_law - k_true
    rmse = float(np.sqrt(np.mean(err ** 2)))
    rows = [{"model": model, "subject": subject, "kind": "curve", "term": "", "role": "",
             "rmse": rmse, "rmse_rel": rmse / float(np.mean(k_true)), "bias": float(err.mean()),
             "corr": float(np.corrcoef(k_law, k_true)[0, 1]) if np.std(k_law) > 0 else np.nan,
             "k_true_min": float(k_true.min()), "k_true_max": float(k_true.max()),
             "k_law_min": float(k_law.min()), "k_law_max": float(k_law.max()),
             "B": float(fit["B"]), "B_true": float(truth.damping), "I": float(fit["I"]), "I_true": float(truth.inertia)}]
    angular = {"theta", "theta_op"}
    for term, coef in zip(law.terms, law.coefficients):
        reads = law.reads(term)
        rows.append({"model": model, "subject": subject, "kind": "term", "term": term, "role":
                     "constant" if not reads else ("angle" if reads <= angular else "other"), "coefficient": coef})
    return rows
