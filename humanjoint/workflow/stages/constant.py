"""Stage ``constant``: a subject's NMM constants on its step trials, then every trial's constant stiffness.

Thesis Sections 2.6.1, 3.2 and 5.4; the fits are :mod:`humanjoint.paradigms.nmm.constants`.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from ... import status as st
from ...io.trial import Trial
from ...nmm import NMMParams
from ...paradigms.base import PARADIGMS, paradigm_for
from ...paradigms.nmm.constants import ConstantFit, fit_subject_constants, trial_constants
from ...paradigms.nmm.free import auto_free
from ..atomic import write_csv, write_json


def write_subject_constants(trial_paths: Sequence, params: NMMParams, out_json, *,
                            free: Sequence[str] | str = ("K0", "B0", "G"), bounds: Mapping | None = None,
                            log: logging.Logger | None = None) -> ConstantFit | None:
    """Rule ``constant_subject``, first step: fit a subject's constants on its step trials and write ``{subject}_nmm.json``.

    Parameters
    ----------
    trial_paths : sequence of path
        The subject's analysis trials; the step trials among them are fitted.
    params : NMMParams
        Start values (:func:`humanjoint.workflow.config.subject_nmm`).
    out_json : path
        The fitted constants (:meth:`NMMParams.to_dict` as JSON).

    Returns
    -------
    ConstantFit, or None when the subject has no step trials (``params`` is
    then written unchanged and the log says so).

    Raises
    ------
    RuntimeError
        When the fit is not ``ok``; nothing is written.
    """
    log = log or logging.getLogger(__name__)
    steps = [trial for trial in map(Trial.load, trial_paths) if trial.task == "step"]  # position trials: none here
    if not steps:
        log.warning("no step trials: writing the starting constants (the model's defaults at the subject's size) "
                    "unfitted: %s", params.to_dict())
        write_json(params.to_dict(), out_json)
        return None
    if free == "auto":  # the constants the step trials identify (docs/methods/chapter2-3.md)
        free = auto_free(params, steps, bounds=bounds, log=log)
    fit = fit_subject_constants(params, steps, free=free, bounds=bounds)
    for name in fit.values:
        log.info("%s = %.6g +- %.2g (start %.6g)", name, fit.values[name], fit.stderr[name], getattr(params, name))
    log.info("status %s after %d evaluations on %d step trials (%d samples), SSE %.6g rad^2: %s",
             fit.status, fit.nfev, len(steps), fit.n_samples, fit.sse, fit.message)
    if not fit.ok:
        raise RuntimeError(f"the subject-constant fit on {len(steps)} step trials ended '{fit.status}': "
                           f"{fit.message}; change constant.subject_free or constant.bounds")
    write_json(fit.params.to_dict(), out_json)
    return fit


def write_trial_constants(trial_paths: Sequence, nmm_json, out_csv, *, free: Sequence[str] = ("K0",),
                          bounds: Mapping | None = None, log: logging.Logger | None = None,
                          position: Mapping | None = None) -> pd.DataFrame:
    """Rule ``constant_subject``, second step: per-trial constant fits of one subject with its fitted constants (``{subject}.csv``).

    Every trial gets a row; a fit that is not ``ok`` keeps its row with its
    status and no SSE. Each task is fitted by its paradigm
    (:func:`humanjoint.paradigms.base.paradigm_for`): the thesis's tasks by the
    NMM, position trials by the intrinsic impedance (``position``: config
    ``position.constant``, ``inertia`` and ``reflex``), whose rows add the
    columns I, T0, their standard errors and the torque VAF.
    """
    log = log or logging.getLogger(__name__)
    params = NMMParams.load(nmm_json)
    trials = [Trial.load(path) for path in trial_paths]
    nmm = set(PARADIGMS.get(PARADIGMS.default()).tasks)  # the default paradigm's: the thesis's NMM
    nmm_trials = [t for t in trials if t.task in nmm]
    others = [t for t in trials if t.task not in nmm]
    table = trial_constants(params, nmm_trials, free=free, bounds=bounds)
    if others:
        table = _with_position(table, others, position or {}, log)
    for row in table.itertuples():
        log.info("%s trial %02d: K %.4g B %.4g SSE %.4g rad^2, %s, %d evaluations", row.task, row.trial,
                 row.K, row.B, row.sse, row.status, row.nfev)
    bad = table[table.status != st.OK]
    if len(bad):
        log.warning("%d of %d fits not ok: %s", len(bad), len(table), bad[["task", "trial", "status"]].to_dict("records"))
    write_csv(table, out_csv)
    return table


def _with_position(table: pd.DataFrame, trials: Sequence[Trial], position: Mapping, log) -> pd.DataFrame:
    """The NMM rows with the position trials' impedance rows appended."""
    from ...paradigms.impedance.reflex import ReflexSpec
    from ...paradigms.impedance.reflex_decision import decide_reflex

    inertia = position.get("inertia", "subject")
    setting = position.get("reflex", False)
    decision = decide_reflex(trials) if setting == "auto" else None
    if decision is not None:
        for number, row in decision.trials.items():
            log.info("reflex pathway %s for %s trial %02d: held-out torque VAF gain %.2f +- %.2f points (no reflex's "
                     "delay or natural frequency, or not converged, in %.0f %% of its folds)", row["verdict"],
                     trials[0].subject, number, row["gain"], row["gain_se"], 100 * row["not_a_reflex"])
        log.info("reflex pathway over all of %s's folds: %s, gain %.2f +- %.2f points", trials[0].subject,
                 decision.verdict, decision.gain, decision.gain_se)
        specs = [ReflexSpec() if decision.on_trial(t.number) else None for t in trials]
    else:
        specs = [ReflexSpec() if setting else None] * len(trials)
    rows = paradigm_for("position").trial_constants(trials[0].subject, trials, inertia=inertia, reflex=specs)
    stated = {"reflex_decided": "on" if setting else "off", "reflex_vaf_gain": np.nan, "reflex_vaf_gain_se": np.nan,
              "reflex_at_edge": np.nan, "reflex_rule": "stated"}
    verdicts = pd.DataFrame([decision.summary_of(n) if decision is not None else stated for n in rows.trial],
                            index=rows.index)
    rows = pd.concat([rows, verdicts], axis=1)
    unconverged = rows[rows.reflex_at_bound.fillna("").str.contains("not_converged")]
    if len(unconverged):
        log.warning("%s: the reflex pathway's fit stopped unconverged on trials %s (column reflex_at_bound)",
                    trials[0].subject, unconverged.trial.tolist())
    for row in rows.itertuples():
        log.info("position trial %02d: K %.4g +- %.2g N m/rad, B %.4g N m s/rad, I %.4g kg m^2 (%s), T0 %.4g N m, "
                 "torque VAF %.1f %%%s, %s", row.trial, row.K, row.K_stderr, row.B, row.I, inertia, row.T0, row.vaf,
                 (f", reflex delay {row.reflex_delay_s * 1000:.0f} ms, {row.reflex_wn_hz:.2f} Hz, damping {row.reflex_zeta:.2f}"
                  + (f" (on its bound: {row.reflex_at_bound})" if row.reflex_at_bound else "")) if row.reflex else "",
                 row.status)
    if table.empty:
        return rows.reset_index(drop=True)
    return pd.concat([table, rows], ignore_index=True)


def write_constants(trial_paths: Sequence, start: NMMParams | Mapping, out_json, out_csv, *, subject_free, trial_free, bounds,
                    position: Mapping | None = None, log: logging.Logger | None = None):
    """Rule ``constant_subject``: a subject's NMM constants on its step trials, then every trial's constant fit.

    One job per subject: :func:`write_subject_constants` (``{subject}_nmm.json``,
    from ``start``, the model's defaults at the subject's size), then
    :func:`write_trial_constants` with those constants (``{subject}.csv``).
    """
    params = start if isinstance(start, NMMParams) else NMMParams(**start)
    write_subject_constants(trial_paths, params, out_json, free=subject_free, bounds=bounds, log=log)
    return write_trial_constants(trial_paths, out_json, out_csv, free=trial_free, bounds=bounds, log=log,
                                 position=position)
