"""Stage ``validation``: laws on trials and subjects they were not fitted on, and the mixed model (5.4, 7.1, 7.3).

* :func:`run_validation` (rule ``validate_subject``): a disturbance model on one subject's trials;
* :func:`run_position_validation` (rule ``validate_position``): a position model on every position trial;
* :func:`write_cross_subject`, :func:`run_mixed`: the cross-subject table and the mixed model.

Both paradigms run the strategies of one registry
(:data:`humanjoint.validation.strategies.STRATEGIES`), each those it has.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Mapping, Sequence
from pathlib import Path

import pandas as pd

from ...io.trial import Trial
from ...io.trials import read_table
from ...laws.evaluate import constant_row, model_params
from ...nmm import NMMParams, StiffnessLaw
from ...validation.cross import ROW_COLUMNS, law_refitter, validate_model
from ...validation.mixed import (
    RELEVANCE,
    compare_with_truth,
    mixed_effects,
    projected_truth,
    relevance_sensitivity,
    stack_samples,
)
from ...validation.position import validate_position_model
from ..atomic import write_csv
from ..truth import truth_subject
from .laws import profile_band


def run_validation(model: str, law_path, train: Sequence[Mapping], subject: str, trial_paths: Sequence, nmm_json,
                   constant_csv, out_csv, *, strategies: Sequence[str] | None = None, max_train: int = 3,
                   constants_free: Sequence[str] = ("G", "B0"), log=None, step_paths: Sequence = (),
                   fit_json=None) -> pd.DataFrame:
    """Rule ``validate_subject``: one model on one subject's disturbance trials, every strategy.

    ``step_paths``: the subject's step trials (the ``refit_subject`` strategy fits them with each fold).
    ``fit_json``: the model's ``fit.json``; on its training subject the law runs with the controller
    constants it was refitted with (:func:`humanjoint.laws.evaluate.model_params`).
    """
    law = StiffnessLaw.load(law_path)
    params = NMMParams.load(nmm_json)
    controller_free = "auto"
    if fit_json is not None:
        fit = json.loads(Path(fit_json).read_text())
        params = model_params(fit, subject, params, train)
        choice = (fit.get("controller") or {}).get("choice")
        if choice:  # refit_subject frees what the model's own joint refit found identifiable
            controller_free = tuple(row["constant"] for row in choice if row["chosen"])
    trials = {t.number: t for t in (Trial.load(p) for p in trial_paths)}
    steps = [Trial.load(p) for p in step_paths]
    constants = pd.read_csv(constant_csv)
    sse_const = {n: constant_row(constants, "disturbance", n)["sse"] for n in trials}
    train_set = {(r["subject"], int(r["trial"])) for r in train}
    table = validate_model(model, law, train_set, subject, params, trials, sse_const, refit_law_fn=law_refitter(),
                           max_train=max_train, constants_free=constants_free, strategies=strategies, steps=steps,
                           controller_free=controller_free)
    if log is not None and len(table):
        log.info("%s on %s: median improvement %s", model, subject,
                 table.groupby("strategy").improvement.median().round(3).to_dict())
    write_csv(table, out_csv)
    return table


def write_cross_subject(row_files, out_csv) -> pd.DataFrame:
    """Rule ``cross_subject``: every (model, subject, trial, strategy) row in one table."""
    frames = [pd.read_csv(p) for p in row_files]
    frames = [f for f in frames if len(f)]
    columns = list(ROW_COLUMNS)
    table = pd.concat(frames, ignore_index=True)[columns] if frames else pd.DataFrame(columns=columns)
    table = table.sort_values(["model", "subject", "trial", "strategy"])
    write_csv(table, out_csv)
    return table


def run_mixed(trial_paths, profile_paths, coefficients_csv, out_csv, *, min_abs_theta: float, skip_s: float,
              stride: int, alpha: float, truth_dirs: dict | None = None, log=None,
              samples: str = "abs_theta", relevance: float = RELEVANCE, margins_csv=None,
              margins: Sequence[float] = ()) -> pd.DataFrame:
    """Rule ``mixed_effects``: the model's kept terms on every subject's optimized k(t).

    With ``truth_dirs`` (synthetic subjects) the hidden laws' coefficients, their
    projection onto the model's terms on the same samples (:func:`~humanjoint.validation.mixed.projected_truth`)
    and the ground-truth verdict from that projection (at the same ``relevance`` margin) are added beside
    the model's verdict. ``margins_csv``: the verdicts (and the truth's) at each of ``margins``
    (:func:`~humanjoint.validation.mixed.relevance_sensitivity`).
    """
    terms = list(pd.read_csv(coefficients_csv).term)
    pairs = [(Trial.load(t), read_table(p)[0]) for t, p in zip(trial_paths, profile_paths)]
    selection = {"min_abs_theta": min_abs_theta, "t_min": skip_s, "stride": stride, "samples": samples}
    data = stack_samples(pairs, terms, **selection)
    table = mixed_effects(data, terms, alpha=alpha, relevance=relevance)
    if truth_dirs:
        hidden = {s: truth_subject(d)["law"] for s, d in truth_dirs.items()}
        table = compare_with_truth(table, hidden, rel_tol=relevance,
                                   projected=projected_truth(pairs, hidden, terms, **selection))
    sensitivity = relevance_sensitivity(table, sorted({*map(float, margins), float(relevance)}), alpha=alpha)
    if log is not None:
        log.info("\n%s", table.to_string(index=False))
        if "agrees" in sensitivity:
            log.info("verdicts agreeing with the truth by relevance margin: %s",
                     sensitivity.groupby("margin").agrees.sum().astype(int).to_dict())
    write_csv(table, out_csv)
    if margins_csv is not None:
        write_csv(sensitivity, margins_csv)
    return table


def run_position_validation(model: str, train: Sequence[Mapping], law_path, fit_path, trial_paths: Sequence,
                            constant_paths: Mapping, profile_paths: Sequence, position_cfg: Mapping,
                            laws_cfg: Mapping, out_csv, log=None, *,
                            strategies: Sequence[str] | None = None) -> pd.DataFrame:
    """Rule ``validate_position``: a position model on every position trial under each strategy it has.

    ``profile_paths``: the model's training trials' profiles (``position.laws.profile_method``), on which
    the held-out folds of ``rescreen`` re-run the law method; ``strategies``: config ``validation.strategies``.
    """
    from ...laws.position import settings_from_config
    from .laws import position_items, position_model

    law, fit = position_model(law_path, fit_path)
    items = {key: item for key, item in position_items(trial_paths, constant_paths).items() if not isinstance(item, str)}
    profiles = {}
    for path in profile_paths:
        frame, meta = read_table(path, required=("k",))
        key = (meta["subject"], int(meta["trial"]))
        if key in items:
            profiles[key] = dataclasses.replace(items[key], k=frame.k.to_numpy(dtype=float),
                                                k_band=profile_band(frame)[1])
    train_keys = [(r["subject"], int(r["trial"])) for r in train]
    table = validate_position_model(model, law, fit["B"], fit["I"], items, train_keys, profiles,
                                    settings_from_config(position_cfg, laws_cfg), strategies)
    write_csv(table, out_csv)
    for strategy, group in table.groupby("strategy", sort=False):
        if log is not None:
            log.info("%s, %s (%s profiles): median torque VAF %.1f %% (constant %.1f %%), median improvement %.3f "
                     "over %d trials", model, strategy, position_cfg["laws"]["profile_method"], group.vaf_law.median(),
                     group.vaf_const.median(), group.improvement.median(), len(group))
    return table
