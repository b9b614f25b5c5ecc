"""Stage ``ingest``: one raw trial -> its validated analysis-grid Parquet (thesis Sections 2.3, 4.2); a subject's trials in one job."""

from __future__ import annotations

import dataclasses
import logging
import os
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from ...io.position import PositionSettings, check_perturbation, to_position_grid
from ...io.raw import ValidationLimits, read_raw_trial
from ...io.trials import provenance, to_analysis_grid
from ...nmm.params import ANALYSIS_DT
from ...signals import FilterSpec
from ..atomic import write_trial

_DEFAULT_SPEC = FilterSpec()
_DEFAULT_LIMITS = ValidationLimits()
_DEFAULT_POSITION = PositionSettings()


def ingest_trial(raw_path: str | os.PathLike[str], out_path: str | os.PathLike[str], task: str, *,
                 dt: float = ANALYSIS_DT, spec: FilterSpec = _DEFAULT_SPEC, limits: ValidationLimits = _DEFAULT_LIMITS,
                 metadata: Mapping[str, object] | None = None, position: PositionSettings = _DEFAULT_POSITION,
                 channels: Mapping[str, str] | None = None, record: str | None = None, torque_sign: float = 1.0,
                 rate_hz: float | None = None, log: logging.Logger | None = None) -> pd.DataFrame:
    """One trial of rule ``ingest_<subject>``: read, validate and grid one raw trial and write its Parquet file.

    Parameters
    ----------
    raw_path : path
        Raw ``.csv`` or ``.mat`` trial (docs/data-formats.md).
    out_path : path
        Parquet file to write (``results/trials/{subject}/{task}/trial{NN}.parquet``).
    task : str
        ``"step"`` or ``"disturbance"``.
    dt : float
        Analysis step [s].
    spec : FilterSpec
        Requested low-pass (:func:`humanjoint.io.trials.to_analysis_grid`).
    limits : ValidationLimits
        Validation limits.
    metadata : mapping, optional
        Extra JSON-serialisable entries (subject, trial number, ...); they
        override the provenance entries of the same name.
    position : PositionSettings
        Grid and rules of a ``position`` trial (its own analysis rate; ``dt``
        and ``spec`` serve the thesis's tasks).
    channels, record : optional
        The subject's mapping of the file's names to the raw format's, and the
        NLID ``nldat`` object holding this trial (:func:`read_raw_trial`).
    torque_sign : float
        +1, or -1 for a rig that records the joint's reaction torque: the
        torque is multiplied by it, so that positive torque pushes θ positive.
    rate_hz : float, optional
        The sample rate [Hz] of a ``.mat`` file of samples x cycles matrices
        without a time vector (the subject's ``rate_hz``/``trial_rate_hz``).

    Returns
    -------
    pandas.DataFrame
        The analysis trial that was written.

    Raises
    ------
    RawDataError
        If the raw file breaks the format. Nothing is written at ``out_path``
        on any error (an older file there is left as it was).
    """
    raw = read_raw_trial(raw_path, task, limits, channels=channels, record=record, rate_hz=rate_hz)
    if torque_sign not in (1, -1):
        raise ValueError(f"torque_sign must be 1 or -1, got {torque_sign!r}")
    if torque_sign == -1:
        raw = dataclasses.replace(raw, torque_nm=-np.asarray(raw.torque_nm))
    extra = {}
    if task == "position":
        angle = "theta_deg" if (channels or {}).get("theta_deg") else "theta_rad"
        target = "target_deg" if (channels or {}).get("target_deg") else "target_rad"
        checks = check_perturbation(raw, position, angle_column=(channels or {}).get(angle, angle),
                                    target_column=(channels or {}).get(target, target))
        df = to_position_grid(raw, position)
        extra = {"perturbation_snr": checks["snr"], "perturbation_rms_rad": checks["perturbation_rms_rad"],
                 "target_share": checks["target_share"], "torque_sign": int(torque_sign),
                 **({"record": record} if record else {})}
        if raw.cycle_bounds_s is not None:
            # the cycles the file marks, in the analysis trial's t (seconds since the first raw sample)
            extra.update(cycle_bounds_s=list(raw.cycle_bounds_s), cycle_source=raw.cycle_source)
        if log is not None:
            log.info("position trial: %d samples at %.0f Hz (raw %.0f Hz, %.6g s, analysed whole), low-pass "
                     "%.3g Hz, operating angle from the %s, perturbation RMS %.3g rad (%.3g x the noise floor)",
                     len(df), 1 / position.dt, raw.rate_hz, raw.duration_s, df.attrs["filter_cutoff_hz"],
                     df.attrs["theta_op_source"], checks["perturbation_rms_rad"], checks["snr"])
    else:
        df = to_analysis_grid(raw, dt=dt, spec=spec)
    write_trial(df, out_path, {**provenance(raw, df), **extra, **(metadata or {})})
    return df


def ingest_subject(jobs: Sequence[Mapping], analysis: Mapping, position: Mapping,
                   log: logging.Logger | None = None) -> int:
    """Rule ``ingest_<subject>``: every raw trial of one subject -> its analysis-grid Parquet (:func:`.ingest.ingest_trial`).

    ``jobs``: per trial ``task``, ``raw`` (file), ``options`` (channels,
    record, torque_sign), ``meta`` and ``out`` (the Parquet file);
    ``analysis``, ``position``: config ``analysis`` and ``position``.

    Every trial is tried, so that one run names every broken file; then, if
    any failed, the first failure is raised again (its message names the file,
    row or column and rule, and Snakemake removes the subject's files: nothing
    downstream of a broken trial is built, docs/failures.md). Returns the
    number of trials written.
    """
    log = log or logging.getLogger(__name__)
    lim = position["limits"]
    limits = ValidationLimits(**{**analysis["limits"], "min_duration_s": {**analysis["limits"]["min_duration_s"],
                                                                          "position": lim["min_duration_s"]}},
                              position_min_rate_hz=lim["min_rate_hz"], position_max_abs_torque_nm=lim["max_abs_torque_nm"])
    spec, grid = FilterSpec(**analysis["filter"]), PositionSettings(**position["analysis"])
    failures = []
    for job in jobs:
        try:
            frame = ingest_trial(job["raw"], job["out"], job["task"], dt=analysis["dt"], spec=spec, limits=limits,
                                 metadata={**job["meta"], "source": job["raw"]}, position=grid, **job["options"],
                                 log=log)
        except Exception as exc:  # reported below, each broken trial by name
            log.error("%s", exc)
            failures.append(exc)
            continue
        log.info("%s: %d samples at %.0f Hz", job["out"], len(frame), 1 / frame.attrs["dt_s"])
    if failures:
        if len(failures) > 1:
            log.error("%d of %d trials could not be ingested; the first is raised", len(failures), len(jobs))
        raise failures[0]
    return len(jobs)
