"""Reading and validating raw trial recordings (docs/data-formats.md).

A raw trial is one ``.csv`` file (or a MATLAB ``.mat`` file holding vectors of
the same names, v4 to v7.3, or one NLID toolbox ``nldat`` object of such a
file) with the columns

- ``time_s``: sample time [s], strictly increasing and uniform, >= 50 Hz;
- ``theta_rad`` or ``theta_deg`` (exactly one): measured elbow angle;
- ``torque_nm``: external torque applied by the robot [N m];
- ``target_rad`` or ``target_deg`` (at most one): target angle, required for
  step trials, 0 for disturbance trials when absent.

Extra columns are allowed and ignored. A subject's ``channels`` mapping
(contract name -> the file's name, e.g. ``{torque_nm: Torque}``) renames a
lab's columns, variables or ``nldat`` channels to these; ``position`` trials
(imposed angle, measured torque) need at least :data:`POSITION_MIN_RATE_HZ`.
Every violation raises
:class:`~humanjoint.io.errors.RawDataError` naming the file, the line
(CSV; the header is line 1) or the column/variable, and the rule broken.
"""

from __future__ import annotations

import csv
import io
import math
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np

from ..registry import Registry
from ..tasks import TASKS
from . import _matv5
from .errors import RawDataError

__all__ = ["READERS", "TASKS", "RawTrial", "ValidationLimits", "read_raw_trial"]


_DEFAULT_MIN_DURATION_S = {"disturbance": 20.0, "step": 1.0, "position": 5.0}
#: Lowest raw rate of an imposed-position trial [Hz] (docs/data-formats.md): its perturbation reaches ~20 Hz.
POSITION_MIN_RATE_HZ = 200.0
#: Largest plausible |torque| of an imposed-position trial [N m]: a contracting human ankle
#: reaches 100-200 N m (the elbow limit of 50 N m would reject it).
POSITION_MAX_ABS_TORQUE_NM = 300.0
#: The contract's column names a ``channels`` mapping may rename.
CONTRACT_COLUMNS = ("time_s", "torque_nm", "theta_rad", "theta_deg", "target_rad", "target_deg")
_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
# Relative slack of the rate and duration limits: time stamps written as
# decimals ("0.02", "1200.00") differ from the exact binary step by round-off
# (a 50 Hz file gives 1/median(dt) = 49.99999999999996 Hz).
_ROUND_OFF = 1e-9


def _is_real(value: object) -> bool:
    """True for an int or float that is not a bool."""
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


@dataclass(frozen=True)
class ValidationLimits:
    """Limits a raw trial must respect to be accepted.

    Parameters
    ----------
    min_rate_hz : float
        Lowest accepted sample rate, ``1 / median(diff(time_s))`` [Hz].
    uniform_tolerance : float
        Largest accepted ``|dt - median(dt)| / median(dt)`` of any time step
        [-]; 0.01 lets a 1 kHz clock jitter by 10 us.
    max_abs_theta_rad : float
        Largest plausible ``|theta|`` and ``|target|`` after conversion to
        radians [rad]. 1.75 rad is about 100 deg: an elbow angle measured from
        the task's centre cannot be larger, while a file in degrees labelled
        ``theta_rad`` almost always is.
    max_abs_torque_nm : float
        Largest plausible ``|torque_nm|`` the robot applies [N m].
    min_duration_s : mapping of str to float
        Shortest accepted trial per task, ``n_samples * median(dt)`` [s].
        Tasks left out keep their defaults (disturbance 20 s, step 1 s).
    min_samples : int
        Fewest accepted samples (rows) [-].
    position_min_rate_hz : float
        Lowest accepted rate of a ``position`` trial [Hz] (at least ``min_rate_hz`` applies too).
    position_max_abs_torque_nm : float
        Largest plausible ``|torque_nm|`` of a ``position`` trial [N m], in place of ``max_abs_torque_nm``.

    Raises
    ------
    ValueError
        If a value is out of range; the message names the field.
    """

    min_rate_hz: float = 50.0
    uniform_tolerance: float = 0.01
    max_abs_theta_rad: float = 1.75
    max_abs_torque_nm: float = 50.0
    min_duration_s: Mapping[str, float] = field(default_factory=lambda: dict(_DEFAULT_MIN_DURATION_S))
    min_samples: int = 10
    position_min_rate_hz: float = POSITION_MIN_RATE_HZ
    position_max_abs_torque_nm: float = POSITION_MAX_ABS_TORQUE_NM

    def __post_init__(self) -> None:
        for name in ("min_rate_hz", "max_abs_theta_rad", "max_abs_torque_nm", "position_min_rate_hz",
                     "position_max_abs_torque_nm"):
            value = getattr(self, name)
            if not _is_real(value) or not (math.isfinite(value) and value > 0):
                raise ValueError(f"ValidationLimits.{name} must be a finite number > 0, got {value!r}")
        tol = self.uniform_tolerance
        if not _is_real(tol) or not 0 < tol < 1:
            raise ValueError(f"ValidationLimits.uniform_tolerance must lie in (0, 1), got {tol!r}")
        n = self.min_samples
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
            # Two samples are the least that define a time step.
            raise ValueError(f"ValidationLimits.min_samples must be an integer >= 2, got {n!r}")
        if not isinstance(self.min_duration_s, Mapping):
            raise ValueError(
                f"ValidationLimits.min_duration_s must be a mapping task -> seconds, got {self.min_duration_s!r}"
            )
        durations = dict(_DEFAULT_MIN_DURATION_S)
        for task, value in self.min_duration_s.items():
            if task not in TASKS:
                raise ValueError(f"ValidationLimits.min_duration_s has unknown task {task!r}; tasks are {TASKS}")
            if not _is_real(value) or not (math.isfinite(value) and value >= 0):
                raise ValueError(
                    f"ValidationLimits.min_duration_s[{task!r}] must be a finite number >= 0, got {value!r}"
                )
            durations[task] = float(value)
        # Read-only, so the frozen dataclass really is immutable.
        object.__setattr__(self, "min_duration_s", MappingProxyType(durations))
        object.__setattr__(self, "min_samples", int(n))

    def __hash__(self) -> int:
        return hash(
            (
                self.min_rate_hz,
                self.uniform_tolerance,
                self.max_abs_theta_rad,
                self.max_abs_torque_nm,
                tuple(sorted(self.min_duration_s.items())),
                self.min_samples,
                self.position_min_rate_hz,
                self.position_max_abs_torque_nm,
            )
        )


@dataclass(frozen=True, eq=False)
class RawTrial:
    """One validated raw trial, in SI units, at its recorded rate.

    Parameters
    ----------
    path : str
        File it was read from.
    task : str
        One of :data:`~humanjoint.tasks.TASKS`.
    time_s : ndarray, shape (n,)
        Sample times as recorded (not shifted to start at 0) [s].
    theta_rad : ndarray, shape (n,)
        Measured elbow angle [rad].
    torque_nm : ndarray, shape (n,)
        External torque applied by the robot [N m].
    target_rad : ndarray, shape (n,)
        Target angle [rad] (zeros for a disturbance trial without target).
    rate_hz : float
        Sample rate, ``1 / median(diff(time_s))`` [Hz].
    has_target : bool
        Whether the file had a target column (a ``position`` trial without one
        takes its operating angle from the low-passed angle).

    Notes
    -----
    The arrays are float64 copies marked read-only.
    """

    path: str
    task: str
    time_s: np.ndarray
    theta_rad: np.ndarray
    torque_nm: np.ndarray
    target_rad: np.ndarray
    rate_hz: float
    has_target: bool = True

    def __post_init__(self) -> None:
        if self.task not in TASKS:
            raise ValueError(f"task must be one of {TASKS}, got {self.task!r}")
        if not (_is_real(self.rate_hz) and math.isfinite(self.rate_hz) and self.rate_hz > 0):
            raise ValueError(f"rate_hz must be a finite number > 0, got {self.rate_hz!r}")
        n = None
        for name in ("time_s", "theta_rad", "torque_nm", "target_rad"):
            arr = np.array(getattr(self, name), dtype=np.float64)
            if arr.ndim != 1:
                raise ValueError(f"{name} must be one-dimensional, got shape {arr.shape}")
            if n is None:
                n = arr.size
            elif arr.size != n:
                raise ValueError(f"{name} has {arr.size} samples but time_s has {n}")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "path", os.fspath(self.path))
        object.__setattr__(self, "rate_hz", float(self.rate_hz))

    @property
    def n_samples(self) -> int:
        """Number of samples [-]."""
        return int(self.time_s.size)

    @property
    def duration_s(self) -> float:
        """Duration ``n_samples / rate_hz`` [s] (each sample covers one period)."""
        return self.n_samples / self.rate_hz


def read_raw_trial(
    path: str | os.PathLike[str],
    task: str,
    limits: ValidationLimits = ValidationLimits(),
    *,
    channels: Mapping[str, str] | None = None,
    record: str | None = None,
) -> RawTrial:
    """Read one raw trial file and check it against the raw data contract.

    Parameters
    ----------
    path : str or os.PathLike
        A ``.csv`` file or a MATLAB v5-v7.2 ``.mat`` file (suffix decides).
    task : str
        ``"step"`` or ``"disturbance"``; decides whether a target is required
        and which minimum duration applies.
    limits : ValidationLimits
        Rate, uniformity, range and duration limits.
    channels : mapping of str to str, optional
        Contract column name -> the file's name for it (``{"theta_rad": "pos1",
        "torque_nm": "tq1"}``): CSV columns, ``.mat`` variables or the channels
        of an ``nldat`` object are read under the contract's names.
    record : str, optional
        The name of the NLID ``nldat`` object in a ``.mat`` file that holds
        this trial (its channels in ``dataSet``, time from ``domainStart`` and
        ``domainIncr``); None for a file of one vector per column.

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
    if suffix.lstrip(".") not in READERS:
        expected = " or ".join(f".{name}" for name in READERS)
        raise RawDataError(path, f"unsupported file type {suffix or '(none)'!r}; expected {expected}")
    channels = _check_channels(path, channels)
    options = {}
    if channels:
        options["channels"] = channels
    if record is not None:
        if suffix != ".mat":
            raise RawDataError(path, f"an nldat object ({record!r}) can only be read from a .mat file")
        options["record"] = record
    return _validate(READERS.get(suffix.lstrip("."))(path, task, **options), task, limits)


def _check_channels(path: str, channels: Mapping[str, str] | None) -> dict[str, str]:
    """The ``channels`` mapping checked: contract names to distinct file names."""
    out = dict(channels or {})
    for name, source in out.items():
        if name not in CONTRACT_COLUMNS:
            raise RawDataError(path, f"channels maps {name!r}, which is not a column of the raw format; "
                               f"map any of {', '.join(CONTRACT_COLUMNS)}")
        if not isinstance(source, str) or not source:
            raise RawDataError(path, f"channels.{name} must name a column of the file, got {source!r}")
    sources = list(out.values())
    if len(set(sources)) != len(sources):
        raise RawDataError(path, f"channels maps two columns to one name of the file: {out}")
    return out


def _renamed(names: Sequence[str], channels: Mapping[str, str], path: str, line: int | None = None,
             what: str = "column") -> list[str]:
    """The file's names read under the contract's (``channels``: contract -> file name)."""
    found = ", ".join(names[:12]) + (", ..." if len(names) > 12 else "")
    back = {source: name for name, source in channels.items()}
    for name, source in channels.items():
        if source not in names:
            raise RawDataError(path, f"channels maps {name} to {what} {source!r}, which the file does not have "
                               f"(found: {found or 'none'})", line)
        if name in names and name != source:
            raise RawDataError(path, f"the file has a {what} {name} and channels maps {name} to {source!r}; "
                               f"keep one", line, name)
    return [back.get(n, n) for n in names]


# ---------------------------------------------------------------------------
# Internals shared by the two formats
# ---------------------------------------------------------------------------


class _Table:
    """Numeric columns of one file and the means to point at a sample in it."""

    def __init__(self, path: str, theta: str, target: str | None) -> None:
        self.path = path
        self.theta = theta
        self.target = target
        self.columns: dict[str, np.ndarray] = {}
        #: contract name -> the file's own name, where a ``channels`` mapping renamed it (for messages)
        self.sources: dict[str, str] = {}

    @property
    def used(self) -> list[str]:
        return ["time_s", self.theta, "torque_nm"] + ([self.target] if self.target else [])

    def line(self, row: int) -> int | None:
        """1-based file line of data row ``row`` (0-based), if known."""
        return None

    def where(self, row: int) -> str:
        """Human-readable position of data row ``row``."""
        return f"sample {row + 1}"

    def cell(self, row: int, name: str) -> str:
        """The value at ``row`` of column ``name`` as written in the file."""
        return repr(float(self.columns[name][row]))

    def error(self, rule: str, row: int | None = None, column: str | None = None) -> RawDataError:
        line = None if row is None else self.line(row)
        if row is not None and line is None:
            rule = f"{rule} (at {self.where(row)})"
        if column in self.sources:
            column = f"{self.sources[column]} (read as {column})"
        return RawDataError(self.path, rule, line=line, column=column)


def _select_columns(names: Sequence[str], task: str, path: str, line: int | None = None) -> tuple[str, str | None]:
    """Pick the angle and target columns; check the required ones exist."""
    found = ", ".join(names[:12]) + (", ..." if len(names) > 12 else "")
    found = found or "none"
    for required in ("time_s", "torque_nm"):
        if required not in names:
            raise RawDataError(path, f"required column {required} is missing (found: {found})", line, required)
    thetas = [name for name in ("theta_rad", "theta_deg") if name in names]
    if not thetas:
        raise RawDataError(
            path, f"no angle column: exactly one of theta_rad or theta_deg is required (found: {found})", line
        )
    if len(thetas) == 2:
        raise RawDataError(
            path, "both theta_rad and theta_deg are present; keep exactly one so the angle's unit is unambiguous", line
        )
    targets = [name for name in ("target_rad", "target_deg") if name in names]
    if len(targets) == 2:
        raise RawDataError(
            path,
            "both target_rad and target_deg are present; keep at most one so the target's unit is unambiguous",
            line,
        )
    if not targets and task == "step":
        raise RawDataError(path, f"a step trial needs a target column, target_rad or target_deg (found: {found})", line)
    return thetas[0], (targets[0] if targets else None)


def _first(mask: np.ndarray) -> int | None:
    """Index of the first True in ``mask``, or None."""
    hits = np.flatnonzero(mask)
    return int(hits[0]) if hits.size else None


def _validate(table: _Table, task: str, limits: ValidationLimits) -> RawTrial:
    """Apply the content rules common to CSV and .mat files."""
    cols = table.columns
    for name in table.used:
        row = _first(~np.isfinite(cols[name]))
        if row is not None:
            text = table.cell(row, name)
            if not text.strip():
                rule = "empty cell; every value must be a finite number"
            else:
                rule = f"value {text!r} is not a finite number"
            raise table.error(rule, row, name)

    t = cols["time_s"]
    n = t.size
    if n < limits.min_samples:
        raise table.error(f"only {n} samples; at least {limits.min_samples} are required", column="time_s")

    dt = np.diff(t)
    row = _first(dt <= 0)
    if row is not None:
        raise table.error(
            f"time_s is not strictly increasing: {table.cell(row + 1, 'time_s')} s "
            f"after {table.cell(row, 'time_s')} s at {table.where(row)}",
            row + 1,
            "time_s",
        )
    step = float(np.median(dt))
    deviation = np.abs(dt - step) / step
    row = _first(deviation > limits.uniform_tolerance)
    if row is not None:
        raise table.error(
            f"time_s is not uniformly sampled: the step of {dt[row]:.6g} s after {table.where(row)} "
            f"deviates {100 * deviation[row]:.3g} % from the median step {step:.6g} s "
            f"(tolerance {100 * limits.uniform_tolerance:g} %)",
            row + 1,
            "time_s",
        )
    rate = 1.0 / step
    min_rate = max(limits.min_rate_hz, limits.position_min_rate_hz) if task == "position" else limits.min_rate_hz
    if rate < min_rate * (1 - _ROUND_OFF):
        why = " for a position trial (its perturbation reaches ~20 Hz)" if task == "position" else ""
        raise table.error(
            f"sample rate {rate:.6g} Hz (median time step {step:.6g} s) is below the minimum of {min_rate:g} Hz{why}",
            column="time_s",
        )
    duration = n * step
    min_duration = limits.min_duration_s[task]
    if duration < min_duration * (1 - _ROUND_OFF):
        raise table.error(
            f"the {task} trial lasts {duration:.6g} s ({n} samples at {rate:.6g} Hz), "
            f"shorter than the {min_duration:g} s required",
            column="time_s",
        )

    angles = {}
    for name in filter(None, (table.theta, table.target)):
        values = cols[name]
        radians = np.deg2rad(values) if name.endswith("_deg") else values
        row = _first(np.abs(radians) > limits.max_abs_theta_rad)
        if row is not None:
            limit_deg = math.degrees(limits.max_abs_theta_rad)
            if name.endswith("_deg"):
                rule = (
                    f"|{name}| = {abs(values[row]):.6g} deg exceeds the plausible elbow range of "
                    f"{limit_deg:.0f} deg ({limits.max_abs_theta_rad:g} rad)"
                )
            else:
                rule = (
                    f"|{name}| = {abs(values[row]):.6g} rad exceeds the plausible elbow range of "
                    f"{limits.max_abs_theta_rad:g} rad ({limit_deg:.0f} deg); "
                    f"is this file in degrees but labelled {name}?"
                )
            raise table.error(rule, row, name)
        angles[name] = radians
    torque = cols["torque_nm"]
    max_torque = limits.position_max_abs_torque_nm if task == "position" else limits.max_abs_torque_nm
    row = _first(np.abs(torque) > max_torque)
    if row is not None:
        raise table.error(
            f"|torque_nm| = {abs(torque[row]):.6g} N m exceeds the plausible limit of "
            f"{max_torque:g} N m (wrong unit?)",
            row,
            "torque_nm",
        )

    target = angles[table.target] if table.target else np.zeros(n)
    return RawTrial(
        path=table.path,
        task=task,
        time_s=t,
        theta_rad=angles[table.theta],
        torque_nm=torque,
        target_rad=target,
        rate_hz=rate,
        has_target=table.target is not None,
    )


# ---------------------------------------------------------------------------
# CSV
# ---------------------------------------------------------------------------


class _CsvTable(_Table):
    """CSV columns plus the byte offsets needed to quote the file on errors."""

    def __init__(
        self,
        path: str,
        theta: str,
        target: str | None,
        data: bytes,
        starts: np.ndarray,
        ends: np.ndarray,
        names: list[str],
        line_index: np.ndarray | None,
    ) -> None:
        super().__init__(path, theta, target)
        self.data = data
        self.starts = starts
        self.ends = ends
        self.names = names
        # 0-based physical line index of every data row, or None if pandas and
        # the line scan disagree (then rows are reported by number).
        self.line_index = line_index

    def line(self, row: int) -> int | None:
        return None if self.line_index is None else int(self.line_index[row]) + 1

    def where(self, row: int) -> str:
        line = self.line(row)
        return f"data row {row + 1}" if line is None else f"line {line}"

    def cell(self, row: int, name: str) -> str:
        if self.line_index is None:
            return super().cell(row, name)
        index = self.line_index[row]
        fields = _split_line(self.data[self.starts[index] : self.ends[index]])
        position = self.names.index(name)
        text = fields[position] if position < len(fields) else ""
        return text if len(text) <= 40 else text[:37] + "..."


def _split_line(raw: bytes) -> list[str]:
    """Fields of one CSV line, as the csv module reads them."""
    text = raw.decode("utf-8", errors="replace").rstrip("\r")
    try:
        return next(csv.reader([text]), [])
    except csv.Error:
        return text.split(",")


def _is_blank(raw: bytes) -> bool:
    """Whether pandas skips this line as blank (only spaces, tabs and CR)."""
    return not raw.strip(b" \t\r")


def _line_bounds(data: bytes) -> tuple[np.ndarray, np.ndarray]:
    """Start and end byte offsets of every physical line (ends exclude the break)."""
    buf = np.frombuffer(data, dtype=np.uint8)
    # Like pandas, a CR not followed by LF also ends a line (classic Mac files).
    newline = buf == ord("\n")
    if b"\r" in data:
        lone_cr = buf == ord("\r")
        lone_cr[:-1] &= ~newline[1:]
        newline |= lone_cr
    breaks = np.flatnonzero(newline)
    starts = np.concatenate(([0], breaks + 1))
    ends = np.concatenate((breaks, [buf.size]))
    if starts[-1] >= buf.size:  # the file ends with a line break
        starts, ends = starts[:-1], ends[:-1]
    return starts, ends


def _blank_lines(data: bytes, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """Which lines hold only spaces, tabs and CR (pandas and this reader skip them), vectorised."""
    buf = np.frombuffer(data, dtype=np.uint8)
    ink = np.concatenate(([0], np.cumsum((buf != ord(" ")) & (buf != ord("\t")) & (buf != ord("\r")))))
    return ink[ends] - ink[starts] == 0


_ROW = re.compile(r"column #(\d+): Row #(\d+): CSV conversion error to \w+: invalid value '(.*)'$", re.S)


def _read_body(body: bytes, unique: list[str], table: _CsvTable, rows: np.ndarray, n_fields: int, path: str):
    """The used columns as float64 by pyarrow's CSV reader; its bad rows become errors naming the file's line.

    ``rows`` maps pyarrow's row numbers (1-based, over the lines after the
    header that are not empty) to 0-based file lines. A line with the wrong
    number of fields is reported before a value that is not a number, as the
    field count is checked while the lines are split and the values after.
    """
    import pyarrow as pa
    from pyarrow import csv as pacsv

    invalid = []

    def on_invalid(row):
        if row.text.strip(" \t\r"):  # a line of spaces is blank, as pandas reads it
            invalid.append(row)
        return "skip"

    def line_of(number: int) -> int:
        return int(rows[number - 1]) + 1

    arrow = None
    try:
        arrow = pacsv.read_csv(
            io.BytesIO(body),
            # Latin-1 maps every byte, so a stray byte in an extra column (or a bad row's text) decodes;
            # the numbers are ASCII either way
            read_options=pacsv.ReadOptions(column_names=unique, use_threads=False, encoding="latin-1"),
            parse_options=pacsv.ParseOptions(invalid_row_handler=on_invalid),
            convert_options=pacsv.ConvertOptions(include_columns=table.used,
                                                 column_types={n: pa.float64() for n in table.used},
                                                 null_values=[""], strings_can_be_null=False))
    except pa.ArrowInvalid as exc:
        match = _ROW.search(str(exc))
        if not invalid and match:
            column, number = unique[int(match.group(1))], int(match.group(2))
            index = rows[number - 1]
            fields = _split_line(table.data[table.starts[index]:table.ends[index]])
            position = unique.index(column)
            text = fields[position] if position < len(fields) else match.group(3)
            text = text if len(text) <= 40 else text[:37] + "..."
            raise RawDataError(path, f"value {text!r} is not a number", line=line_of(number), column=column) from None
        if not invalid:
            raise RawDataError(path, f"cannot be parsed as CSV: {exc}") from None
    if invalid:
        row = invalid[0]
        count = row.actual_columns
        hint = "truncated or incomplete line" if count < n_fields else "a stray separator or a decimal comma?"
        raise RawDataError(path, f"line has {count} field(s) but the header has {n_fields} ({hint})",
                           line=line_of(row.number))
    return arrow


def _read_csv(path: str, task: str, channels: Mapping[str, str] | None = None) -> _CsvTable:
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError as exc:
        raise RawDataError(path, f"cannot be read: {exc.strerror or exc}") from exc
    if not data:
        raise RawDataError(path, "file is empty (0 bytes)")

    starts, ends = _line_bounds(data)
    header = next((i for i in range(starts.size) if not _is_blank(data[starts[i] : ends[i]])), None)
    if header is None:
        raise RawDataError(path, "file is empty (no header line, only blank lines)")
    header_line = header + 1
    try:
        # Lenient decoding, as for the data: a stray Latin-1 byte in an extra
        # column's name must not reject the file; required names stay ASCII.
        header_text = data[starts[header] : ends[header]].decode("utf-8-sig", errors="replace").rstrip("\r")
        names = [name.strip() for name in next(csv.reader([header_text]))]
    except csv.Error as exc:
        raise RawDataError(path, f"the header is not readable CSV text ({exc})", line=header_line) from exc
    file_names = list(names)
    if channels:
        names = _renamed(names, channels, path, header_line)

    candidates = {"time_s", "torque_nm", "theta_rad", "theta_deg", "target_rad", "target_deg"}
    seen: set[str] = set()
    for name in names:
        if name in seen and name in candidates:
            raise RawDataError(path, "column name appears more than once in the header", header_line, name)
        seen.add(name)
    theta, target = _select_columns(names, task, path, header_line)

    # pyarrow numbers the lines after the header that are not empty; the table's rows skip blank ones too
    lines = np.arange(header + 1, starts.size)
    buf = np.frombuffer(data, dtype=np.uint8)
    length = ends[lines] - starts[lines]
    length -= (length > 0) & (buf[np.maximum(ends[lines] - 1, 0)] == ord("\r"))  # CR of a CRLF line ending
    rows = lines[length > 0]
    line_index = rows[~_blank_lines(data, starts[rows], ends[rows])]
    if line_index.size == 0:
        raise RawDataError(path, "file has a header but no data rows")

    # pyarrow needs unique names; unused blank or repeated ones get placeholders.
    unique, taken = [], set()
    for i, name in enumerate(names):
        unique.append(name if name and name not in taken else f"\x00column{i}")
        taken.add(name)
    table = _CsvTable(path, theta, target, data, starts, ends, names, line_index)
    table.sources = {new: old for new, old in zip(names, file_names) if new != old}
    arrow = _read_body(data[starts[header + 1]:], unique, table, rows, len(names), path)
    if arrow.num_rows != line_index.size:
        table.line_index = None
    for name in table.used:
        table.columns[name] = arrow.column(name).to_numpy(zero_copy_only=False).astype(np.float64, copy=False)
    return table


# ---------------------------------------------------------------------------
# MATLAB
# ---------------------------------------------------------------------------


def _read_mat(path: str, task: str, channels: Mapping[str, str] | None = None,
              record: str | None = None) -> _Table:
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError as exc:
        raise RawDataError(path, f"cannot be read: {exc.strerror or exc}") from exc
    if not data:
        raise RawDataError(path, "file is empty (0 bytes)")
    channels = dict(channels or {})
    hdf5 = data.startswith(_HDF5_SIGNATURE) or data[512:520] == _HDF5_SIGNATURE
    if record is not None:
        return _read_nldat(path, task, channels, record)
    if hdf5:
        return _read_mat73(path, task, channels)
    from scipy.io import matlab  # only .mat files pay for importing it

    try:
        major, _minor = matlab.matfile_version(io.BytesIO(data))
    except Exception as exc:  # scipy raises several types on foreign files
        raise RawDataError(path, f"not a MATLAB .mat file ({exc})") from exc
    if major == 2:
        return _read_mat73(path, task, channels)

    back = {source: name for name, source in channels.items()}
    if major == 1:
        # v5 (-v6, -v7): check the structure in Python first, since scipy's
        # compiled reader can crash the process on a corrupted element.
        try:
            variables = _matv5.list_variables(data)
        except _matv5.MatFormatError as exc:
            raise RawDataError(path, f"corrupt MATLAB file: {exc}") from exc
        names = _renamed(sorted(v for v in variables if v), channels, path, what="variable")
        _hint_nldat(path, data, names, variables)
        table = _Table(path, *_select_columns(names, task, path))
        for name in table.used:
            try:
                _matv5.check_numeric(data, variables[channels.get(name, name)])
            except _matv5.MatFormatError as exc:
                raise RawDataError(
                    path, f"variable {exc}; every variable must be a real numeric vector", column=name
                ) from exc
        contents = _loadmat(path, data, [channels.get(name, name) for name in table.used])
    else:  # v4, whose reader is pure Python
        contents = _loadmat(path, data, None)
        names = _renamed(sorted(key for key in contents if not key.startswith("__")), channels, path,
                         what="variable")
        table = _Table(path, *_select_columns(names, task, path))
    contents = {back.get(key, key): value for key, value in contents.items()}
    table.sources = {name: source for name, source in channels.items() if name != source}
    return _vectors(path, table, contents)


def _vectors(path: str, table: _Table, contents: Mapping) -> _Table:
    """The used variables of ``contents`` as float64 vectors of one length in ``table``."""
    n = None
    for name in table.used:
        value = contents.get(name)
        shown = table.sources.get(name, name)
        if not isinstance(value, np.ndarray) or value.dtype.kind not in "iuf":
            kind = (
                "complex" if isinstance(value, np.ndarray) and value.dtype.kind == "c" else "not a real numeric array"
            )
            raise RawDataError(path, f"variable is {kind}; every variable must be a real numeric vector", column=shown)
        if value.ndim > 2 or (value.ndim == 2 and min(value.shape) > 1):
            shape = "x".join(map(str, value.shape))
            raise RawDataError(path, f"variable must be a vector, got a {shape} array", column=shown)
        values = value.astype(np.float64).ravel()
        if n is None:
            n = values.size
            if n == 0:
                raise RawDataError(path, "file has no data samples (time_s is empty)", column=shown)
        elif values.size != n:
            raise RawDataError(path, f"variable has {values.size} samples but time_s has {n}", column=shown)
        table.columns[name] = values
    return table


def _hint_nldat(path: str, data: bytes, names: Sequence[str], variables: Mapping) -> None:
    """A file of MATLAB objects (no ``time_s``) gets a message that says how to read them."""
    if "time_s" in names:
        return
    objects = [name for name, info in variables.items() if name and info.mclass in (3, 17)]
    if objects:
        held = f" (it holds {', '.join(sorted(objects))})"
        raise RawDataError(path, f"required column time_s is missing{held}; a file of NLID nldat objects is read "
                           "by naming them under the subject's recordings: {task: {file, objects: [...]}}",
                           column="time_s")


def _load_matio(path: str, names: Sequence[str] | None = None) -> dict:
    """Variables of a .mat file by the mat-io package (MATLAB classdef objects, v7.3/HDF5 files)."""
    import warnings

    with warnings.catch_warnings():  # mat-io sets a pandas option on import that pandas 3 calls deprecated
        warnings.simplefilter("ignore")
        import matio  # only NLID and v7.3 files pay for importing it

    try:
        return matio.load_from_mat(path, variable_names=list(names) if names else None)
    except Exception as exc:  # a foreign or corrupt file raises anything from KeyError to OSError
        raise RawDataError(path, f"cannot be read as a MATLAB file by mat-io ({type(exc).__name__}: {exc})") from exc


def _read_mat73(path: str, task: str, channels: Mapping[str, str]) -> _Table:
    """A MATLAB v7.3 (HDF5) file of one vector per column, read with mat-io."""
    contents = {key: value for key, value in _load_matio(path).items() if not key.startswith("__")}
    back = {source: name for name, source in channels.items()}
    names = _renamed(sorted(contents), channels, path, what="variable")
    table = _Table(path, *_select_columns(names, task, path))
    table.sources = {name: source for name, source in channels.items() if name != source}
    contents = {back.get(key, key): np.asarray(value) if isinstance(value, np.ndarray) else value
                for key, value in contents.items()}
    return _vectors(path, table, contents)


def _text(value) -> str:
    """A MATLAB char array or a cell holding one, as a Python string."""
    while isinstance(value, np.ndarray) and value.dtype == object and value.size == 1:
        value = value.item()
    if isinstance(value, np.ndarray):
        return "".join(str(v) for v in value.ravel())
    return str(value)


def _scalar(props: Mapping, key: str, path: str, record: str) -> float:
    value = np.asarray(props.get(key, np.nan), dtype=float).ravel()
    if value.size != 1 or not np.isfinite(value[0]):
        raise RawDataError(path, f"nldat object {record}: {key} must be one finite number, got {value.tolist()}",
                           column=key)
    return float(value[0])


class _NldatTable(_Table):
    """The channels of one NLID ``nldat`` object; samples are pointed at by number within it."""

    def __init__(self, path: str, theta: str, target: str | None, record: str) -> None:
        super().__init__(path, theta, target)
        self.record = record

    def where(self, row: int) -> str:
        return f"sample {row + 1} of object {self.record}"


def _read_nldat(path: str, task: str, channels: Mapping[str, str], record: str) -> _Table:
    """One NLID toolbox ``nldat`` object (MATLAB classdef): channels of ``dataSet`` by ``chanNames``.

    Time is ``domainStart + i * domainIncr`` (or ``domainValues`` where the
    toolbox stored explicit sample times); ``channels`` maps the contract's
    names to the object's channel names (``{"theta_rad": "pos1", "torque_nm": "tq1"}``).
    """
    contents = _load_matio(path)
    if record not in contents:
        held = ", ".join(sorted(k for k in contents if not k.startswith("__"))) or "none"
        raise RawDataError(path, f"no object {record!r} in the file (it holds: {held})")
    obj = contents[record]
    classname = getattr(obj, "classname", None)
    props = getattr(obj, "properties", None)
    if classname != "nldat" or not isinstance(props, Mapping):
        kind = classname or type(obj).__name__
        raise RawDataError(path, f"object {record} is a {kind}, not an NLID nldat object")
    data = np.asarray(props.get("dataSet"))
    if data.dtype.kind not in "iuf" or data.ndim != 2:
        raise RawDataError(path, f"nldat object {record}: dataSet must be a real samples x channels matrix, "
                           f"got {data.dtype} of shape {data.shape}", column="dataSet")
    names_cell = np.asarray(props.get("chanNames", np.empty((1, 0), dtype=object)), dtype=object).ravel()
    chan_names = [_text(v) for v in names_cell]
    if len(chan_names) != data.shape[1]:
        raise RawDataError(path, f"nldat object {record}: {len(chan_names)} chanNames for {data.shape[1]} "
                           "columns of dataSet", column="chanNames")
    names = _renamed(chan_names, channels, path, what="channel")
    names_with_time = ["time_s", *names] if "time_s" not in names else names
    table = _NldatTable(path, *_select_columns(names_with_time, task, path), record)
    table.sources = {name: f"{record}.{source}" for name, source in channels.items()}
    for name in table.used:
        if name in names:
            table.columns[name] = data[:, names.index(name)].astype(np.float64)
    if "time_s" not in names:
        n = data.shape[0]
        values = np.asarray(props.get("domainValues", np.nan), dtype=float).ravel()
        if values.size == n and np.all(np.isfinite(values)):
            table.columns["time_s"] = values
        else:
            start = _scalar(props, "domainStart", path, record)
            incr = _scalar(props, "domainIncr", path, record)
            table.columns["time_s"] = start + np.arange(n) * incr
    return table


def _loadmat(path: str, data: bytes, names: list[str] | None) -> dict:
    import scipy.io

    try:
        return scipy.io.loadmat(io.BytesIO(data), variable_names=names, squeeze_me=False, struct_as_record=True)
    except Exception as exc:  # corrupt files raise anything from ValueError to zlib.error
        raise RawDataError(path, f"cannot be read as a MATLAB v5-v7.2 file ({type(exc).__name__}: {exc})") from exc


#: file suffix (without the dot) -> reader ``(path, task) -> table of the file's columns``; the
#: content rules (:func:`_validate`) are the same for every reader.
READERS = Registry("raw reader")
READERS.register("csv", _read_csv, description="comma-separated text with a header line")
READERS.register("mat", _read_mat, description="MATLAB v4-v7.3 file with one vector per column name, or NLID "
                                               "nldat objects (by name)")
