"""Rule ``controller_<subject>``: a subject's controller constants identified with its k(t) profiles.

With ``profiles.controller: joint`` the profile and law stages read the
constants this rule writes instead of the step-fitted ones
(:func:`humanjoint.paradigms.nmm.controller.identify_controller`;
docs/methods/controller.md).
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence

import pandas as pd

from ...io.trial import Trial
from ...io.trials import read_trial
from ...nmm import NMMParams
from ...paradigms.base import paradigm_for
from ...paradigms.nmm.controller import JOINT_COLUMNS, JointSettings, identify_by_likelihood, identify_controller
from ...profiles import ProfileConstraints
from ...profiles.noise import FilterRecord
from ..atomic import write_csv, write_json
from .profiles import constant_start

#: keys of ``profiles.controller_joint`` this stage reads itself (the rest are :class:`JointSettings`)
STAGE_KEYS = ("method",)
#: The profile method a training trial whose profile failed is retried with: the free k(t) of ``full`` has no
#: interval steps to diverge on, ``interval`` fewer unknowns (docs/methods/controller.md, "A failed profile").
RETRY_METHOD = {"interval": "full", "full": "interval"}


def _load(path, analysis_steps: int | None) -> tuple[Trial, FilterRecord | None]:
    frame, meta = read_trial(path)
    trial = Trial.from_frame(frame, meta)
    if analysis_steps is not None and trial.n > analysis_steps:
        trial = trial.head(analysis_steps)  # the profile stage's cut (profiles.analysis_s)
    try:
        record = FilterRecord.from_metadata(meta)
    except ValueError:
        record = None  # reml then says why it cannot run
    return trial, record


def write_joint_controller(trial_paths: Sequence, nmm_json, constant_csv, profile: Mapping, joint: Mapping,
                           out_json, out_csv, bounds: Mapping | None = None,
                           log: logging.Logger | None = None) -> pd.DataFrame:
    """Identify the subject's controller with its profiles and write its constants and the rounds' table.

    Parameters
    ----------
    trial_paths : the subject's analysis trials (its disturbance and step trials are used).
    nmm_json : the step-fitted constants (round 0).
    constant_csv : the per-trial constant fits (each profile starts from its trial's K).
    profile : :meth:`~humanjoint.workflow.plan.Plan.profile_params` (constraints, solver, regularization).
    joint : ``profiles.controller_joint``: ``method`` (the profile method of the rounds) and
        :class:`~humanjoint.paradigms.nmm.controller.JointSettings`.
    out_json, out_csv : the constants (NMMParams as JSON) and ``controller_joint.csv`` (:data:`JOINT_COLUMNS`).
    """
    log = log or logging.getLogger(__name__)
    joint = dict(joint)
    method = joint.pop("method", "interval")
    settings = JointSettings.from_config({k: v for k, v in joint.items() if k not in STAGE_KEYS})
    loaded = [_load(p, profile["analysis_steps"]) for p in trial_paths]
    records = {t.number: r for t, r in loaded if t.task == "disturbance"}
    disturbance = [t for t, _ in loaded if t.task == "disturbance"]
    steps = [t for t, _ in loaded if t.task == "step"]
    params = NMMParams.load(nmm_json)
    constraints = ProfileConstraints(**profile["constraints"])
    paradigm = paradigm_for("disturbance")

    def fit_profile(p: NMMParams, trial: Trial, how: str = method):
        K, _, _ = constant_start(constant_csv, trial.number)
        result = paradigm.fit_profile(p, trial, how, constraints, profile["solver"], k_start=K,
                                      regularization=profile["regularization"],
                                      regularization_settings=profile["regularization_settings"],
                                      filter_record=records[trial.number])
        log.info("trial %02d %s profile: %s, SSE %.4g, %d iterations", trial.number, how, result.status, result.sse,
                 result.iterations)
        return result

    if settings.criterion == "likelihood":  # one problem: the likelihood's own profiles are full and reml
        if profile["regularization"] != "reml":
            raise ValueError("profiles.controller_joint.criterion: likelihood needs profiles.regularization.method: "
                             f"reml (its criterion), not {profile['regularization']!r}")
        result = identify_by_likelihood(params, disturbance, steps, lambda p, trial: fit_profile(p, trial, "full"),
                                        settings=settings, bounds=bounds, logger=log)
    else:
        retry = RETRY_METHOD.get(method, "full")
        result = identify_controller(params, disturbance, steps, fit_profile, settings=settings, bounds=bounds,
                                     logger=log, retry_profile=lambda p, trial: fit_profile(p, trial, retry))
    table = pd.DataFrame(result.rounds, columns=list(JOINT_COLUMNS))
    log.info("kept round %d of %d: %s", result.best_round, len(table) - 1, result.message)
    for name in ("G", "Kp", "Ki", "Kd", "tau_p", "tau_v", "w_p", "w_v"):
        log.info("%s: %.6g -> %.6g", name, getattr(params, name), getattr(result.params, name))
    write_json(result.params.to_dict(), out_json)
    write_csv(table, out_csv)
    return table
