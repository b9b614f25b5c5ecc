"""The raw data contract: the columns, their units, the limits, and :class:`RawTrial` (docs/data-formats.md).

A raw trial has the columns

- ``time_s``: sample time [s], strictly increasing and uniform, >= 50 Hz;
- ``theta_rad`` or ``theta_deg`` (exactly one): measured elbow angle;
- ``torque_nm``: external torque applied by the robot [N m];
- ``target_rad`` or ``target_deg`` (at most one): target angle, required for
  step trials, 0 for disturbance trials when absent.

Extra columns are allowed and ignored. A subject's ``channels`` mapping
(contract name -> the file's name, e.g. ``{torque_nm: Torque}``) renames a
lab's columns, variables or ``nldat`` channels to these; ``position`` trials
(imposed angle, measured torque) need at least :data:`POSITION_MIN_RATE_HZ`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from ...tasks import TASKS
from ..errors import RawDataError

__all__ = ["CONTRACT_COLUMNS", "CYCLE_START_COLUMN", "POSITION_MAX_ABS_TORQUE_NM", "POSITION_MIN_RATE_HZ", "TASKS", "RawTrial",
           "ValidationLimits", "check_channels", "renamed"]

_DEFAULT_MIN_DURATION_S = {"disturbance": 20.0, "step": 1.0, "position": 5.0}
#: Lowest raw rate of an imposed-position trial [Hz] (docs/data-formats.md): its perturbation reaches ~20 Hz.
POSITION_MIN_RATE_HZ = 200.0
#: Largest plausible |torque| of an imposed-position trial [N m]: a contracting human ankle
#: reaches 100-200 N m (the elbow limit of 50 N m would reject it).
POSITION_MAX_ABS_TORQUE_NM = 300.0
#: The optional column of a ``position`` trial that marks where each movement cycle starts (1 at its first
#: sample, 0 elsewhere; docs/data-formats.md, "Movement cycles in the file").
CYCLE_START_COLUMN = "cycle_start"
#: The contract's column names a ``channels`` mapping may rename.
CONTRACT_COLUMNS = ("time_s", "torque_nm", "theta_rad", "theta_deg", "target_rad", "target_deg", CYCLE_START_COLUMN)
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
    cycle_bounds_s : tuple of float or None
        Where the file marks movement cycles (a ``cycle_start`` column, or a
        file of cycle matrices): the cycles' boundaries in seconds since the
        first sample, increasing; cycle ``j`` spans ``[b_j, b_{j+1})``. None
        when the file marks none.
    cycle_source : str or None
        What marked them: ``"cycle_start"`` (the column) or ``"matrix"``.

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
    cycle_bounds_s: tuple[float, ...] | None = None
    cycle_source: str | None = None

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
        if self.cycle_bounds_s is not None:
            bounds = tuple(float(b) for b in self.cycle_bounds_s)
            if len(bounds) < 2 or not all(np.isfinite(bounds)) or np.any(np.diff(bounds) <= 0):
                raise ValueError(f"cycle_bounds_s must be at least two increasing finite times, got {bounds[:5]}")
            object.__setattr__(self, "cycle_bounds_s", bounds)

    @property
    def n_samples(self) -> int:
        """Number of samples [-]."""
        return int(self.time_s.size)

    @property
    def duration_s(self) -> float:
        """Duration ``n_samples / rate_hz`` [s] (each sample covers one period)."""
        return self.n_samples / self.rate_hz


def check_channels(path: str, channels: Mapping[str, str] | None) -> dict[str, str]:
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


def renamed(names: Sequence[str], channels: Mapping[str, str], path: str, line: int | None = None,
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

