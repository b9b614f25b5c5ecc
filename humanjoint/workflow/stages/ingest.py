"""Stage ``ingest``: one raw trial -> its validated analysis-grid Parquet (thesis Sections 2.3, 4.2)."""

from __future__ import annotations

import os
from collections.abc import Mapping

import pandas as pd

from ...io.raw import ValidationLimits, read_raw_trial
from ...io.trials import provenance, to_analysis_grid
from ...nmm.params import ANALYSIS_DT
from ...signals import FilterSpec
from ..atomic import write_trial

_DEFAULT_SPEC = FilterSpec()
_DEFAULT_LIMITS = ValidationLimits()


def ingest_trial(raw_path: str | os.PathLike[str], out_path: str | os.PathLike[str], task: str, *,
                 dt: float = ANALYSIS_DT, spec: FilterSpec = _DEFAULT_SPEC, limits: ValidationLimits = _DEFAULT_LIMITS,
                 metadata: Mapping[str, object] | None = None) -> pd.DataFrame:
    """Rule ``ingest_trial``: read, validate and grid one raw trial and write its Parquet file.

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
    raw = read_raw_trial(raw_path, task, limits)
    df = to_analysis_grid(raw, dt=dt, spec=spec)
    write_trial(df, out_path, {**provenance(raw, df), **(metadata or {})})
    return df
