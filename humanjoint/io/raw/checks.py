"""The checks every reader's table passes, whatever the file's format (docs/data-formats.md, "What the reader checks").

A reader (:mod:`.readers`) turns a file into a :class:`Table`: the file's
numeric columns under the contract's names, and the means to point at a
sample of the file in a message. :func:`validate` then applies the content
rules -- finite values, sample count, strictly increasing and uniform time,
rate, duration, angle and torque ranges -- the same for every format, and
returns the :class:`~.contract.RawTrial`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..errors import RawDataError
from .contract import _ROUND_OFF, CYCLE_START_COLUMN, RawTrial, ValidationLimits

__all__ = ["Table", "optional_columns", "read_bytes", "select_columns", "validate"]


def read_bytes(path: str) -> bytes:
    """The whole file; a missing, unreadable or empty file is refused."""
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError as exc:
        raise RawDataError(path, f"cannot be read: {exc.strerror or exc}") from exc
    if not data:
        raise RawDataError(path, "file is empty (0 bytes)")
    return data


class Table:
    """Numeric columns of one file and the means to point at a sample in it: what a reader returns.

    Parameters
    ----------
    path : str
        The file read.
    theta, target : str, str or None
        The angle column chosen (``theta_rad`` or ``theta_deg``) and the target
        column (or None), as :func:`select_columns` picks them.

    Notes
    -----
    A reader fills ``columns`` (contract name -> float64 array, one per name of
    :attr:`used`, all of one length) and ``sources`` (contract name -> the
    file's own name, where a ``channels`` mapping renamed it, for messages). A
    format that knows the file line of a sample overrides :meth:`line`,
    :meth:`where` and :meth:`cell` (see :class:`~.csvfile.CsvTable`).
    """

    def __init__(self, path: str, theta: str, target: str | None) -> None:
        self.path = path
        self.theta = theta
        self.target = target
        self.columns: dict[str, np.ndarray] = {}
        #: contract name -> the file's own name, where a ``channels`` mapping renamed it (for messages)
        self.sources: dict[str, str] = {}
        #: optional columns the file has and the task reads (``cycle_start``: :func:`optional_columns`)
        self.optional: list[str] = []
        #: cycle boundaries [s since the first sample] a reader found in the file's layout (cycle matrices)
        self.cycle_bounds_s: tuple[float, ...] | None = None

    @property
    def used(self) -> list[str]:
        return ["time_s", self.theta, "torque_nm"] + ([self.target] if self.target else []) + list(self.optional)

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


def select_columns(names: Sequence[str], task: str, path: str, line: int | None = None) -> tuple[str, str | None]:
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


def optional_columns(names: Sequence[str], task: str) -> list[str]:
    """The optional columns among ``names`` that ``task`` reads: ``cycle_start`` of a ``position`` trial."""
    return [CYCLE_START_COLUMN] if task == "position" and CYCLE_START_COLUMN in names else []


def _cycle_marks(table: Table, t: np.ndarray) -> tuple[float, ...]:
    """The boundaries [s since the first sample] that a ``cycle_start`` column marks (1 at each cycle's first sample)."""
    marks = table.columns[CYCLE_START_COLUMN]
    row = _first((marks != 0) & (marks != 1))
    if row is not None:
        raise table.error(f"value {table.cell(row, CYCLE_START_COLUMN)!r} is neither 0 nor 1; {CYCLE_START_COLUMN} "
                          "is 1 at the first sample of each movement cycle and 0 elsewhere", row, CYCLE_START_COLUMN)
    starts = np.flatnonzero(marks == 1)
    if starts.size < 2:
        raise table.error(f"{CYCLE_START_COLUMN} marks {starts.size} sample(s); a whole cycle needs two marks "
                          "(its start and the next cycle's, or the end of the last cycle)", column=CYCLE_START_COLUMN)
    return tuple(float(v) for v in t[starts] - t[0])


def _first(mask: np.ndarray) -> int | None:
    """Index of the first True in ``mask``, or None."""
    hits = np.flatnonzero(mask)
    return int(hits[0]) if hits.size else None


def validate(table: Table, task: str, limits: ValidationLimits) -> RawTrial:
    """Apply the content rules common to every reader's table; the checked trial in SI units."""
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
    if CYCLE_START_COLUMN in table.optional and table.cycle_bounds_s is not None:
        raise table.error(f"a file of cycle matrices marks its cycles by its columns; drop {CYCLE_START_COLUMN}",
                          column=CYCLE_START_COLUMN)
    bounds, source = table.cycle_bounds_s, "matrix" if table.cycle_bounds_s is not None else None
    if CYCLE_START_COLUMN in table.optional:
        bounds, source = _cycle_marks(table, t), CYCLE_START_COLUMN
    return RawTrial(
        path=table.path,
        task=task,
        time_s=t,
        theta_rad=angles[table.theta],
        torque_nm=torque,
        target_rad=target,
        rate_hz=rate,
        has_target=table.target is not None,
        cycle_bounds_s=bounds,
        cycle_source=source,
    )

