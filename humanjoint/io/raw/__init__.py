"""Reading and validating raw trial recordings (docs/data-formats.md).

A raw trial is one file, ``{raw_dir}/{task}/trial{NN}.<suffix>``, of a type a
reader of :data:`READERS` reads (CSV, MATLAB ``.mat`` v4 to v7.3), or one NLID
toolbox ``nldat`` object of a ``.mat`` file, with the columns of the contract
(:mod:`.contract`). The package is one module per part:

- :mod:`.contract` -- the columns, units, limits (:class:`ValidationLimits`)
  and :class:`RawTrial`;
- :mod:`.checks` -- the :class:`~.checks.Table` a reader returns and the
  content rules every reader's table passes (:func:`~.checks.validate`);
- :mod:`.csvfile`, :mod:`.matfile`, :mod:`.nldat` -- one reader each;
- :mod:`.readers` -- :data:`READERS`, in which each reader declares the file
  suffixes it reads; every other list of raw file types derives from it.

Every violation raises :class:`~humanjoint.io.errors.RawDataError` naming
the file, the line (CSV; the header is line 1) or the column/variable, and
the rule broken.
"""

from __future__ import annotations

import inspect
import os
from collections.abc import Mapping
from pathlib import Path

from ..errors import RawDataError
from .checks import Table, select_columns, validate
from .contract import (
    CONTRACT_COLUMNS,
    POSITION_MAX_ABS_TORQUE_NM,
    POSITION_MIN_RATE_HZ,
    TASKS,
    RawTrial,
    ValidationLimits,
    check_channels,
    renamed,
)
from .readers import READERS, ReaderRegistry

__all__ = ["CONTRACT_COLUMNS", "POSITION_MAX_ABS_TORQUE_NM", "POSITION_MIN_RATE_HZ", "READERS", "TASKS",
           "RawTrial", "ReaderRegistry", "Table", "ValidationLimits", "read_raw_trial", "renamed",
           "select_columns", "validate"]

_DEFAULT_LIMITS = ValidationLimits()


def read_raw_trial(
    path: str | os.PathLike[str],
    task: str,
    limits: ValidationLimits = _DEFAULT_LIMITS,
    *,
    channels: Mapping[str, str] | None = None,
    record: str | None = None,
    rate_hz: float | None = None,
) -> RawTrial:
    """Read one raw trial file and check it against the raw data contract.

    Parameters
    ----------
    path : str or os.PathLike
        A file of a type a reader of :data:`READERS` reads (its suffix decides
        which: ``.csv``, ``.mat``).
    task : str
        One of :data:`TASKS`; decides whether a target is required and which
        minimum duration, rate and torque limit apply.
    limits : ValidationLimits
        Rate, uniformity, range and duration limits.
    channels : mapping of str to str, optional
        Contract column name -> the file's name for it (``{"theta_rad": "pos1",
        "torque_nm": "tq1"}``): CSV columns, ``.mat`` variables or the channels
        of an ``nldat`` object are read under the contract's names.
    record : str, optional
        The name of the object in the file that holds this trial (an NLID
        ``nldat`` object of a ``.mat`` file: its channels in ``dataSet``, time
        from ``domainStart`` and ``domainIncr``), read by the reader of named
        objects for the suffix; None for a file of one trial.
    rate_hz : float, optional
        The sample rate [Hz] of a file without a time vector whose signals are
        samples x cycles matrices (movement cycles as often published; the
        ``.mat`` reader unfolds them, :mod:`.cyclematrix`). None: the file has
        ``time_s``.

    Returns
    -------
    RawTrial
        Angles converted to radians (from ``*_deg`` columns with
        ``np.deg2rad``); times as recorded.

    Raises
    ------
    ValueError
        If ``task`` is not a known task.
    RawDataError
        If the file is missing, empty, unparseable or breaks any rule. The
        error names the file, the line (CSV) or column/variable, and the rule.
    """
    if task not in TASKS:
        raise ValueError(f"task must be one of {TASKS}, got {task!r}")
    if not isinstance(limits, ValidationLimits):
        raise TypeError(f"limits must be a ValidationLimits, got {type(limits).__name__}")
    path = os.fspath(path)
    suffix = Path(path).suffix.lower()
    if READERS.for_suffix(suffix) is None and (record is None or READERS.for_suffix(suffix, records=True) is None):
        raise RawDataError(path, f"unsupported file type {suffix or '(none)'!r}; expected {READERS.listed()}")
    channels = check_channels(path, channels)
    if record is None:
        name = READERS.for_suffix(suffix)
        reader = READERS.get(name)
        if rate_hz is None:
            return validate(reader(path, task, channels), task, limits)
        if "rate_hz" not in inspect.signature(reader).parameters:
            raise RawDataError(path, f"rate_hz {rate_hz:g} is set for it, but the {name} reader reads only files with "
                               "their own time_s; files of samples x cycles matrices without time are .mat files")
        return validate(reader(path, task, channels, rate_hz=rate_hz), task, limits)
    if rate_hz is not None:
        raise RawDataError(path, f"rate_hz is set for object {record!r}; an nldat object carries its own time")
    reader = READERS.for_suffix(suffix, records=True)
    if reader is None:
        kinds = " or ".join(name for name in READERS if READERS.reads_records(name))
        raise RawDataError(path, f"an {kinds} object ({record!r}) can only be read from a "
                           f"{READERS.listed(records=True)} file")
    return validate(READERS.get(reader)(path, task, channels, record=record), task, limits)
