"""Reading raw trial recordings and making the analysis-grid trials.

- :func:`read_raw_trial` reads and validates a raw ``.csv``/``.mat`` trial
  (docs/data-formats.md) into a :class:`RawTrial`;
- :func:`to_analysis_grid` filters, differentiates and resamples it onto the
  analysis grid; :func:`provenance` records what it was made from;
- :func:`read_trial`/:func:`read_table` read the Parquet files the workflow
  writes (:mod:`humanjoint.workflow.stages.ingest`);
- :class:`Trial` is an analysis trial as the fitting stages use it.
"""

from .errors import ConfigError, RawDataError
from .raw import TASKS, RawTrial, ValidationLimits, read_raw_trial
from .trial import Trial
from .trials import (
    COLUMN_UNITS,
    METADATA_KEY,
    NYQUIST_MARGIN,
    TRIAL_COLUMNS,
    provenance,
    read_table,
    read_trial,
    to_analysis_grid,
)

__all__ = [
    "COLUMN_UNITS",
    "METADATA_KEY",
    "NYQUIST_MARGIN",
    "TASKS",
    "TRIAL_COLUMNS",
    "ConfigError",
    "RawDataError",
    "RawTrial",
    "Trial",
    "ValidationLimits",
    "provenance",
    "read_raw_trial",
    "read_table",
    "read_trial",
    "to_analysis_grid",
]
