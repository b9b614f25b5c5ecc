"""The 50 Hz analysis trial: gridding raw trials and storing them as Parquet.

The table written to ``results/trials/{subject}/{task}/trial{NN}.parquet``
(docs/results.md) has one row per analysis sample and the float64
columns of :data:`TRIAL_COLUMNS`, all SI:

- ``t`` [s]: time since the first raw sample, ``i * dt``;
- ``theta`` [rad], ``omega`` [rad/s], ``alpha`` [rad/s^2]: filtered elbow
  angle and its first two derivatives;
- ``D`` [N m], ``dD`` [N m/s], ``ddD`` [N m/s^2]: filtered external torque
  and its first two derivatives;
- ``target`` [rad]: target angle, zero-order hold of the raw target;
- ``err`` [rad]: ``target - theta``.

Provenance (source file, rates, filter actually used) is stored as JSON in
the Parquet schema metadata under the key :data:`METADATA_KEY`.
"""

from __future__ import annotations

import json
import math
import os

import numpy as np
import pandas as pd
import pyarrow.parquet as pq

from .. import __version__
from ..nmm.params import ANALYSIS_DT
from ..signals import FilterSpec, derivatives, resample_hold, resample_linear
from .errors import RawDataError
from .raw import RawTrial

__all__ = [
    "COLUMN_UNITS",
    "METADATA_KEY",
    "NYQUIST_MARGIN",
    "TRIAL_COLUMNS",
    "provenance",
    "read_table",
    "read_trial",
    "to_analysis_grid",
]

#: Columns of the analysis trial, in order.
TRIAL_COLUMNS = ("t", "theta", "omega", "alpha", "D", "dD", "ddD", "target", "err")
#: SI unit of every column of :data:`TRIAL_COLUMNS`.
COLUMN_UNITS = {
    "t": "s",
    "theta": "rad",
    "omega": "rad/s",
    "alpha": "rad/s^2",
    "D": "N m",
    "dD": "N m/s",
    "ddD": "N m/s^2",
    "target": "rad",
    "err": "rad",
}
#: Parquet schema metadata key holding the trial's JSON metadata.
METADATA_KEY = b"humanjoint"
#: The raw rate must be at least this multiple of the filter cut-off; below
#: it the cut-off is lowered to ``rate / NYQUIST_MARGIN`` (0.4 x rate).
NYQUIST_MARGIN = 2.5

# Shared immutable default (a frozen dataclass) of the functions below.
_DEFAULT_SPEC = FilterSpec()


def _effective_spec(rate_hz: float, spec: FilterSpec) -> tuple[FilterSpec, bool]:
    """The filter actually applicable at ``rate_hz`` and whether it was lowered."""
    if rate_hz < NYQUIST_MARGIN * spec.cutoff_hz:
        return FilterSpec(cutoff_hz=rate_hz / NYQUIST_MARGIN, order=spec.order), True
    return spec, False


def to_analysis_grid(raw: RawTrial, dt: float = ANALYSIS_DT, spec: FilterSpec = _DEFAULT_SPEC) -> pd.DataFrame:
    """Filter, differentiate and resample a raw trial onto the analysis grid.

    Parameters
    ----------
    raw : RawTrial
        Validated raw trial (uniform samples at ``raw.rate_hz``).
    dt : float
        Analysis step [s]; the grid is ``t_i = i * dt``, ``i = 0 .. N-1``,
        ``N = floor(raw.duration_s / dt + 1e-9)``, times relative to the first
        raw sample.
    spec : FilterSpec
        Zero-phase low-pass applied at the raw rate before differentiation
        and resampling (it is also the anti-aliasing filter). If the raw rate
        is below ``2.5 * spec.cutoff_hz`` the cut-off is lowered to
        ``0.4 * rate`` so the filter stays well below the raw Nyquist
        frequency. It should also lie below ``0.5 / dt``, the grid's Nyquist
        frequency (true for the defaults: 10 Hz < 25 Hz).

    Returns
    -------
    pandas.DataFrame
        float64 columns :data:`TRIAL_COLUMNS` (SI units, see
        :data:`COLUMN_UNITS`). ``df.attrs`` records ``raw_rate_hz``,
        ``dt_s``, ``filter_cutoff_hz``, ``filter_order`` and
        ``filter_cutoff_lowered``.

    Raises
    ------
    ValueError
        If ``dt`` is not a finite number > 0.
    RawDataError
        If the trial is too short to be gridded: shorter than two analysis
        steps, or fewer than 3 raw samples (the second-order differences need
        them). Validation limits that allow such a trial are lax; the error
        then names the file like every other rule of the raw data.
    """
    if not isinstance(dt, (int, float, np.integer, np.floating)) or not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a finite number > 0, got {dt!r}")
    dt = float(dt)
    n_grid = math.floor(raw.duration_s / dt + 1e-9)
    if n_grid < 2:
        raise RawDataError(raw.path, f"the trial lasts {raw.duration_s:.6g} s ({raw.n_samples} samples), shorter "
                           f"than the two analysis steps of {dt:g} s the 50 Hz grid needs", column="time_s")
    if raw.n_samples < 3:
        raise RawDataError(raw.path, f"only {raw.n_samples} samples; the derivatives need at least 3", column="time_s")

    used_spec, lowered = _effective_spec(raw.rate_hz, spec)
    # Relative times of the actual samples, so a small clock jitter is honoured.
    t_raw = raw.time_s - raw.time_s[0]
    grid = np.arange(n_grid) * dt
    theta, omega, alpha = (resample_linear(t_raw, x, grid) for x in derivatives(raw.theta_rad, raw.rate_hz, used_spec))
    torque, d_torque, dd_torque = (
        resample_linear(t_raw, x, grid) for x in derivatives(raw.torque_nm, raw.rate_hz, used_spec)
    )
    # Hold, not interpolate: a target step must stay a step.
    target = resample_hold(t_raw, raw.target_rad, grid)

    columns = {
        "t": grid,
        "theta": theta,
        "omega": omega,
        "alpha": alpha,
        "D": torque,
        "dD": d_torque,
        "ddD": dd_torque,
        "target": target,
        "err": target - theta,
    }
    df = pd.DataFrame({name: np.asarray(columns[name], dtype=np.float64) for name in TRIAL_COLUMNS})
    df.attrs.update(
        raw_rate_hz=float(raw.rate_hz),
        dt_s=dt,
        filter_cutoff_hz=float(used_spec.cutoff_hz),
        filter_order=int(used_spec.order),
        filter_cutoff_lowered=lowered,
    )
    return df


def read_trial(path: str | os.PathLike[str]) -> tuple[pd.DataFrame, dict]:
    """Read an analysis trial written by :func:`write_trial` (see :func:`read_table`).

    Raises
    ------
    ValueError
        If a column of :data:`TRIAL_COLUMNS` is missing.
    """
    return read_table(path, required=TRIAL_COLUMNS, kind="an analysis trial")


def read_table(path: str | os.PathLike[str], required=(), kind: str = "a humanjoint table") -> tuple[pd.DataFrame, dict]:
    """Read a Parquet table written by :func:`write_table`.

    Returns
    -------
    df : pandas.DataFrame
        The stored columns.
    metadata : dict
        The JSON metadata (empty if the file has none).
    """
    table = pq.read_table(path)
    raw = (table.schema.metadata or {}).get(METADATA_KEY)
    metadata = json.loads(raw) if raw else {}
    df = table.to_pandas()
    missing = [name for name in required if name not in df.columns]
    if missing:
        raise ValueError(f"{os.fspath(path)}: not {kind}, columns {missing} are missing")
    return df, metadata


def provenance(raw: RawTrial, df: pd.DataFrame) -> dict:
    """What an analysis trial was made from: the raw file, its rate and length, the filter used.

    Stored with the trial (Parquet metadata) by the ingest stage, beside the
    subject, task and trial number it adds.
    """
    return {
        "source": raw.path,
        "task": raw.task,
        "raw_n_samples": raw.n_samples,
        "raw_duration_s": raw.duration_s,
        "raw_t0_s": float(raw.time_s[0]),
        **df.attrs,
        "n_samples": len(df),
        "units": COLUMN_UNITS,
        "humanjoint_version": __version__,
    }
