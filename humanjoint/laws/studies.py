"""How much a law rests on the choices of its method: the robustness table and the comparison of screens.

* :func:`robustness_rows` -- one model's law found again with other caps on
  the screen (``max_terms``) and other sample filters (``samples``,
  ``min_abs_theta_rad``, ``skip_s``): the law, whether it equals the one of the configured settings,
  its improvement on the training trials and on the training subject's other
  trials (``results/laws/robustness.csv``).
* :func:`comparison_rows` -- one model's law found with each selection method
  (``laws.screen.method`` and its size rule), against the hidden law of its
  synthetic training subject: terms found, missed and extra after the screen
  and after the closed loop, coefficient errors, held-out improvement,
  seconds (``results/laws/comparison.csv``).

Both refit everything from the same inputs as the law stage; only the
comparison reads the ground truth, and only to score.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from .. import status as st
from ..io.trial import Trial
from ..nmm import NMMParams, StiffnessLaw
from .evaluate import constant_row, evaluate_law
from .methods import screen_options
from .model import LawFit, TooManyTerms, TrainingTrial, fit_law

#: A screen keeping more terms than this is not carried through the closed loop in the comparison: the
#: 3 % rule refits every term's reduced law in every round, so its cost grows with the square of the terms.
MAX_REFIT_TERMS = 30

ROBUSTNESS_COLUMNS = ("model", "varied", "max_terms", "samples", "min_abs_theta_rad", "skip_s", "n_screened", "n_terms", "terms",
                       "same_law", "improvement_train", "improvement_other", "status", "seconds")
COMPARISON_COLUMNS = ("model", "subject", "method", "rule", "n_screened", "screen_found", "screen_missed",
                      "screen_extra", "n_terms", "found", "missed", "extra", "terms", "missed_terms", "extra_terms",
                      "coefficient_error", "coefficient_error_max", "within_tolerance", "improvement_other",
                      "hidden_improvement_other", "status", "screen_seconds", "seconds")


def held_out(law: StiffnessLaw, params: NMMParams, trials: Sequence[Trial], constants: pd.DataFrame) -> float:
    """Median improvement of ``law`` (with ``params``) over the given trials; NaN unless every row is ``ok``."""
    values = []
    for trial in trials:
        row = evaluate_law(law, params, trial, constant_row(constants, "disturbance", trial.number))
        if row["status"] != st.OK:
            return float("nan")
        values.append(row["improvement"])
    return float(np.median(values)) if values else float("nan")


def _law_params(fit: LawFit, params: NMMParams) -> NMMParams:
    """The constants the law was fitted with: its joint refit's when that is ``ok``."""
    return fit.params if fit.params is not None else params


def _train_improvement(fit: LawFit, training: Sequence[TrainingTrial], constants: pd.DataFrame) -> float:
    params = _law_params(fit, training[0].params)
    return held_out(fit.final.law, params, [item.trial for item in training], constants)


def robustness_rows(model: str, training: Sequence[TrainingTrial], steps: Sequence[Trial],
                     other: Sequence[Trial], constants: pd.DataFrame, settings: Mapping,
                     max_terms: Sequence[int | None], filters: Sequence[Sequence]) -> list[dict]:
    """The law of one model under other caps and filters (rows of :data:`ROBUSTNESS_COLUMNS`).

    ``settings`` are :func:`fit_law`'s keyword arguments of the configuration
    (the reference row, ``varied`` = ``none``); each cap is tried with the
    configured filter, each filter with the configured cap. A filter is
    ``[rule, skip_s]``: ``rule`` a number is ``samples: abs_theta`` with that
    threshold [rad], a name (``identifiable``, ``band``) that sample rule.
    ``other``: the training subject's disturbance trials the model was not trained on.
    """
    base = settings["screen"]
    runs = [("none", base)]
    for cap in max_terms:
        options = {**base.options, "max_terms": cap} if "max_terms" in screen_options(base.method, {"max_terms": 1}) \
            else base.options
        runs.append(("max_terms", dataclasses.replace(base, options=options)))
    for rule, skip in filters:
        if isinstance(rule, str):
            runs.append(("filter", dataclasses.replace(base, samples=rule, skip_s=float(skip))))
        else:
            runs.append(("filter", dataclasses.replace(base, samples="abs_theta", min_abs_theta_rad=float(rule),
                                                       skip_s=float(skip))))
    rows, reference = [], None
    for varied, screen in runs:
        t0 = time.perf_counter()
        try:
            fit = fit_law(training, **{**settings, "screen": screen, "decide_samples": None}, steps=steps)
        except ValueError as exc:  # e.g. a filter that leaves too few samples
            rows.append({"model": model, "varied": varied, "max_terms": screen.options.get("max_terms"),
                         "samples": screen.samples, "min_abs_theta_rad": screen.min_abs_theta_rad, "skip_s": screen.skip_s,
                         "status": st.FAILED, "terms": str(exc)[:200], "seconds": time.perf_counter() - t0})
            continue
        terms = " ".join(sorted(fit.final.law.terms))
        reference = terms if reference is None else reference
        ok = fit.status == st.OK
        rows.append({
            "model": model, "varied": varied, "max_terms": screen.options.get("max_terms"),
            "samples": screen.samples, "min_abs_theta_rad": screen.min_abs_theta_rad, "skip_s": screen.skip_s,
            "n_screened": len(fit.screen.terms_), "n_terms": len(fit.final.law.terms), "terms": terms,
            "same_law": terms == reference,
            "improvement_train": _train_improvement(fit, training, constants) if ok else np.nan,
            "improvement_other": held_out(fit.final.law, _law_params(fit, training[0].params), other, constants)
            if ok else np.nan,
            "status": fit.status, "seconds": time.perf_counter() - t0})
    return rows


def _roles(fitted: Sequence[str], hidden: Sequence[str]) -> tuple[set, set, set]:
    f, h = set(fitted), set(hidden)
    return f & h, h - f, f - h


def comparison_rows(model: str, subject: str, training: Sequence[TrainingTrial], steps: Sequence[Trial],
                    other: Sequence[Trial], constants: pd.DataFrame, settings: Mapping, methods: Sequence[str],
                    hidden: StiffnessLaw, tolerance: float = 0.05) -> list[dict]:
    """One model's law with each ``method`` (``"name"`` or ``"name:rule"``) against ``hidden``.

    ``coefficient_error`` is the median, ``coefficient_error_max`` the largest
    |relative error| of the found terms' coefficients; ``within_tolerance``
    says whether every found coefficient is within ``tolerance`` of the truth
    or within two of its standard errors, whichever is wider.
    ``hidden_improvement_other`` is the hidden law's own median improvement on
    ``other`` with the law's constants (the most the terms can give here).
    """
    truth = hidden.to_dict()
    rows = []
    base = settings["screen"]
    for spec in methods:
        name, _, rule = spec.partition(":")
        options = screen_options(name, {**base.options, "rule": rule or base.options.get("rule", "cv"),
                                        "criterion": base.options.get("criterion", "bic"),
                                        "max_terms": base.options.get("max_terms")})
        if name in ("stepwise", "lasso") and options.get("max_terms") is None:
            options["max_terms"] = 12  # the cap those two were run with before the size rules
        screen = dataclasses.replace(base, method=name, options=options)
        t0 = time.perf_counter()
        try:
            fit = fit_law(training, **{**settings, "screen": screen, "decide_samples": None}, steps=steps,
                          max_refit_terms=MAX_REFIT_TERMS)
        except TooManyTerms as exc:
            s_found, s_missed, s_extra = _roles(exc.screen.terms_, truth)
            rows.append({"model": model, "subject": subject, "method": name, "rule": rule or options.get("criterion", ""),
                         "n_screened": len(exc.screen.terms_), "screen_found": len(s_found),
                         "screen_missed": len(s_missed), "screen_extra": len(s_extra), "status": st.FAILED,
                         "terms": str(exc), "within_tolerance": False,
                         "hidden_improvement_other": np.nan, "screen_seconds": exc.screen.seconds_,
                         "seconds": time.perf_counter() - t0})
            continue
        seconds = time.perf_counter() - t0
        law = fit.final.law.to_dict()
        found, missed, extra = _roles(law, truth)
        s_found, s_missed, s_extra = _roles(fit.screen.terms_, truth)
        stderr = dict(zip(fit.final.law.terms, fit.final.stderr))
        errors = {t: abs(law[t] / truth[t] - 1) for t in found}
        within = all(abs(law[t] - truth[t]) <= max(tolerance * abs(truth[t]), 2 * np.nan_to_num(stderr[t]))
                     for t in found)
        params = _law_params(fit, training[0].params)
        ok = fit.status == st.OK
        rows.append({
            "model": model, "subject": subject, "method": name, "rule": rule if name not in ("stepwise", "lasso")
            else options.get("criterion", ""), "n_screened": len(fit.screen.terms_), "screen_found": len(s_found),
            "screen_missed": len(s_missed), "screen_extra": len(s_extra), "n_terms": len(law), "found": len(found),
            "missed": len(missed), "extra": len(extra), "terms": " ".join(sorted(law)),
            "missed_terms": " ".join(sorted(missed)), "extra_terms": " ".join(sorted(extra)),
            "coefficient_error": float(np.median(list(errors.values()))) if errors and ok else np.nan,
            "coefficient_error_max": float(max(errors.values())) if errors and ok else np.nan,
            "within_tolerance": bool(within and not missed and not extra),
            "improvement_other": held_out(fit.final.law, params, other, constants) if ok else np.nan,
            "hidden_improvement_other": held_out(hidden, params, other, constants),
            "status": fit.status, "screen_seconds": fit.seconds.get("screen", np.nan), "seconds": seconds})
    return rows


def describe_comparison_row(row: Mapping) -> str:
    """One line of the comparison's log; a screen too large for the closed loop gives its counts and the reason."""
    head = f"{row['model']}, {row['method']}:{row['rule']}: "
    screen = f"screen {row['screen_found']}/{row['screen_missed']}/{row['screen_extra']}"
    if "found" not in row:
        return f"{head}{row['terms']} ({screen} found/missed/extra), {row['status']}, {row['seconds']:.1f} s"
    return (f"{head}found {row['found']} missed {row['missed']} extra {row['extra']} ({screen}), coefficient error "
            f"{row['coefficient_error']:.3f}, held-out {row['improvement_other']:.3f} (hidden law "
            f"{row['hidden_improvement_other']:.3f}), {row['status']}, {row['seconds']:.1f} s")
