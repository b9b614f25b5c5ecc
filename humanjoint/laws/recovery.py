"""Ground-truth recovery of a model's law on the synthetic cohort (``results/models/{model}/recovery.csv``).

For every synthetic subject among a model's training trials: the hidden law
(``truth/subject.json``) against the fitted one, term by term, and the
improvement the hidden law itself gives when run in the pipeline's NMM (the
subject's *fitted* constants, as every law is scored) on the subject's
disturbance trials -- the most a perfect recovery of the terms could give
here. The hidden k(t) also holds an early transient that no law explains,
so even the hidden law does not reach an improvement of 1.

Only this report reads the ground truth; no fitting stage does.

Rows (one per term of the hidden or the fitted law):

``model subject term role coefficient_true coefficient_fitted error relative_error``
    ``role`` is ``found`` (in both), ``missed`` (hidden only) or ``extra``
    (fitted only); ``error = fitted - true`` [SI units of the term]; for a
    missed term the fitted coefficient is 0, for an extra one the true is 0.
``law_improvement_train law_improvement_other hidden_improvement_train hidden_improvement_other``
    Median improvement over the subject's training / other disturbance
    trials of the fitted law and of the hidden law (same value on every row
    of a subject); ``hidden_status`` is the hidden law's worst status there.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from ..io.trial import Trial
from ..nmm import NMMParams, StiffnessLaw
from ..workflow.atomic import write_csv
from .stage import constant_row, evaluate_law

COLUMNS = ("model", "subject", "term", "role", "coefficient_true", "coefficient_fitted", "error", "relative_error",
           "law_improvement_train", "law_improvement_other", "hidden_improvement_train", "hidden_improvement_other",
           "hidden_status")


def compare_terms(hidden: StiffnessLaw, fitted: StiffnessLaw) -> list[dict]:
    """Term-by-term comparison of two laws (SI coefficients)."""
    true, found = hidden.to_dict(), fitted.to_dict()
    rows = []
    for term in list(true) + [t for t in found if t not in true]:
        a, b = true.get(term, 0.0), found.get(term, 0.0)
        role = "found" if term in true and term in found else ("missed" if term in true else "extra")
        rows.append({"term": term, "role": role, "coefficient_true": a, "coefficient_fitted": b, "error": b - a,
                     "relative_error": (b - a) / abs(a) if a != 0 else np.nan})
    return rows


def hidden_law(truth_dir) -> StiffnessLaw:
    meta = json.loads((Path(truth_dir) / "truth" / "subject.json").read_text())
    return StiffnessLaw.from_dict(meta["law"], source=f"{truth_dir}/truth/subject.json")


def subject_recovery(model: str, subject: str, fitted: StiffnessLaw, hidden: StiffnessLaw, train_trials: set[int],
                     trial_paths: Sequence, nmm_path, constant_path, performance: pd.DataFrame) -> list[dict]:
    """Rows of one synthetic training subject."""
    params = NMMParams.load(nmm_path)
    scores = []
    for path in trial_paths:
        trial = Trial.load(path)
        if trial.task != "disturbance":
            continue
        const = constant_row(constant_path, "disturbance", trial.number)
        scores.append({"trial": trial.number, **evaluate_law(hidden, params, trial, const)})
    scores = pd.DataFrame(scores)
    is_train = scores.trial.isin(train_trials)
    mine = performance[performance.subject == subject]
    statuses = set(scores.status)
    worst = next((s for s in ("diverged", "pinned") if s in statuses), "ok")
    subject_level = {
        "law_improvement_train": float(mine[mine.train].improvement.median()),
        "law_improvement_other": float(mine[~mine.train].improvement.median()),
        "hidden_improvement_train": float(scores[is_train].improvement.median()),
        "hidden_improvement_other": float(scores[~is_train].improvement.median()),
        "hidden_status": worst,
    }
    return [{"model": model, "subject": subject, **row, **subject_level} for row in compare_terms(hidden, fitted)]


def write_recovery(model: str, train: Sequence[Mapping], law_path, performance_csv, truth_dirs: Mapping,
                   trial_paths: Mapping, nmm_paths: Mapping, constant_paths: Mapping, out_csv,
                   log: logging.Logger | None = None) -> pd.DataFrame:
    """Rule ``law_recovery``: one model against the hidden law of each synthetic training subject.

    ``truth_dirs``, ``trial_paths`` (lists), ``nmm_paths`` and ``constant_paths``
    are keyed by subject; subjects without a truth folder are skipped.
    """
    log = log or logging.getLogger(__name__)
    fitted = StiffnessLaw.load(law_path)
    performance = pd.read_csv(performance_csv)
    rows = []
    for subject in dict.fromkeys(ref["subject"] for ref in train):
        if subject not in truth_dirs:
            continue
        hidden = hidden_law(truth_dirs[subject])
        trials = {int(ref["trial"]) for ref in train if ref["subject"] == subject}
        rows += subject_recovery(model, subject, fitted, hidden, trials, trial_paths[subject], nmm_paths[subject],
                                 constant_paths[subject], performance)
    table = pd.DataFrame(rows, columns=list(COLUMNS))
    write_csv(table, out_csv)
    for subject, group in table.groupby("subject"):
        roles = group.groupby("role").term.apply(list).to_dict()
        log.info("%s vs the hidden law of %s: found %s, missed %s, extra %s; hidden law improves %.3f (train) "
                 "%.3f (other), the fitted one %.3f / %.3f", model, subject, roles.get("found", []),
                 roles.get("missed", []), roles.get("extra", []), group.hidden_improvement_train.iloc[0],
                 group.hidden_improvement_other.iloc[0], group.law_improvement_train.iloc[0],
                 group.law_improvement_other.iloc[0])
    return table


def run_recovery(models: Mapping[str, Sequence[Mapping]], law_paths: Mapping, performance_paths: Mapping,
                 truth_dirs: Mapping, trial_paths: Sequence, nmm_paths: Mapping, constant_paths: Mapping,
                 outputs: Mapping, log: logging.Logger | None = None) -> dict[str, pd.DataFrame]:
    """Rule ``law_recovery``: :func:`write_recovery` for every model in ``outputs`` (one job for all).

    ``trial_paths`` holds the synthetic subjects' disturbance trials
    (``results/trials/{subject}/disturbance/...``); the mappings are keyed by
    model (``law_paths``, ``performance_paths``, ``outputs``) or by subject.
    """
    by_subject = {s: [p for p in trial_paths if Path(p).parts[-3] == s] for s in truth_dirs}
    return {model: write_recovery(model, models[model], law_paths[model], performance_paths[model], truth_dirs,
                                  by_subject, nmm_paths, constant_paths, out, log)
            for model, out in outputs.items()}
