"""Reading raw trial recordings and writing the 50 Hz analysis trials.

- :func:`read_raw_trial` reads and validates a raw ``.csv``/``.mat`` trial
  (CONTRACT.md section 2) into a :class:`RawTrial`;
- :func:`to_analysis_grid` filters, differentiates and resamples it onto the
  analysis grid (CONTRACT.md section 4, ``trials/...parquet``);
- :func:`write_trial`/:func:`read_trial` store it as Parquet with JSON
  metadata; :func:`ingest_trial` does all of it for one file.
"""

from .errors import ConfigError, RawDataError
from .raw import TASKS, RawTrial, ValidationLimits, read_raw_trial
from .trials import (
    COLUMN_UNITS,
    METADATA_KEY,
    NYQUIST_MARGIN,
    TRIAL_COLUMNS,
    ingest_trial,
    read_trial,
    to_analysis_grid,
    write_trial,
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
    "ValidationLimits",
    "ingest_trial",
    "read_raw_trial",
    "read_trial",
    "to_analysis_grid",
    "write_trial",
]
