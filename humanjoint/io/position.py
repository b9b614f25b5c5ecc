"""Imposed-position trials on their analysis grid, and the rules only they have (docs/model.md, "Imposed-position trials").

A ``position`` trial's angle is imposed by a stiff actuator: a slow movement
(the operating angle θ_op) with a small fast perturbation on it, and the
torque is measured. Its analysis grid is finer than the thesis's 50 Hz one,
since the perturbation reaches ~20 Hz: :attr:`PositionSettings.rate_hz`
(default 200 Hz), with the zero-phase anti-aliasing/derivative low-pass at
``cutoff_ratio`` times the rate (0.2: 40 Hz at 200 Hz, the same ratio as the
thesis grid's 10 Hz at 50 Hz, -32 dB at the grid's Nyquist frequency).

The table has the columns of every analysis trial (:data:`~humanjoint.io.trials.TRIAL_COLUMNS`:
``D`` is the measured torque, ``target`` is θ_op, ``err = target - theta`` is
minus the perturbation) plus ``torque`` (= ``D``), so that one reader serves
every task.

Rules of the task (each a one-line :class:`~humanjoint.io.errors.RawDataError`
naming the file and the column):

* the angle must move beyond its noise (checked first): the perturbation's power between the
  θ_op cut-off and the analysis cut-off must be at least
  ``min_perturbation_snr`` times the noise power in that band; the noise is
  white by assumption and its level is the median Welch spectrum of the raw
  angle in the top 60 % of its band (above any actuator's bandwidth at 1 kHz);
* a target column must carry only the slow movement: if the part of it above
  ``8 x theta_op_cutoff_hz`` (4 Hz) follows the angle's own fast part (the
  least-squares share of the angle's fast variance it accounts for is at
  least ``max_target_share``), the file put the perturbation into the target.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..signals import FilterSpec, derivatives, lowpass, resample_linear
from .errors import RawDataError
from .raw import RawTrial
from .trials import NYQUIST_MARGIN, TRIAL_COLUMNS

__all__ = ["POSITION_COLUMNS", "PositionSettings", "check_perturbation", "operating_angle", "perturbation_snr",
           "target_share", "to_position_grid"]

#: Columns of a position analysis trial: every task's columns plus the measured torque under its own name.
POSITION_COLUMNS = (*TRIAL_COLUMNS, "torque")


@dataclass(frozen=True)
class PositionSettings:
    """How a position trial is gridded and checked (config ``analysis.position``).

    Parameters
    ----------
    rate_hz : float
        Analysis rate [Hz]; 200 Hz resolves perturbations up to 20 Hz with the
        default cut-off ratio.
    cutoff_ratio : float
        Anti-aliasing low-pass cut-off / analysis rate [-].
    order : int
        Butterworth order of one pass of that low-pass.
    theta_op_cutoff_hz : float
        Cut-off of the low-pass that gives θ_op when a trial has no target [Hz].
    min_perturbation_snr : float
        Smallest accepted perturbation-to-noise power ratio in the perturbation band [-].
    max_target_share : float
        Largest accepted share of the angle's fast variance that a target column may follow [-].
    """

    rate_hz: float = 200.0
    cutoff_ratio: float = 0.2
    order: int = 4
    theta_op_cutoff_hz: float = 0.5
    min_perturbation_snr: float = 10.0
    max_target_share: float = 0.5

    def __post_init__(self) -> None:
        for name in ("rate_hz", "cutoff_ratio", "theta_op_cutoff_hz", "min_perturbation_snr", "max_target_share"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value)
                                                                                       and value > 0):
                raise ValueError(f"PositionSettings.{name} must be a finite number > 0, got {value!r}")
        if not self.cutoff_ratio < 0.5:
            raise ValueError(f"PositionSettings.cutoff_ratio must lie below 0.5 (the grid's Nyquist), "
                             f"got {self.cutoff_ratio!r}")
        if not self.theta_op_cutoff_hz < self.cutoff_hz:
            raise ValueError(f"PositionSettings.theta_op_cutoff_hz ({self.theta_op_cutoff_hz}) must lie below "
                             f"the analysis cut-off {self.cutoff_hz:g} Hz")

    @property
    def dt(self) -> float:
        """Analysis step [s]."""
        return 1.0 / self.rate_hz

    @property
    def cutoff_hz(self) -> float:
        """Anti-aliasing cut-off at the analysis rate [Hz]."""
        return self.cutoff_ratio * self.rate_hz

    def spec(self, raw_rate_hz: float) -> tuple[FilterSpec, bool]:
        """The low-pass applicable at ``raw_rate_hz`` and whether it had to be lowered (below 2.5x cut-off)."""
        if raw_rate_hz < NYQUIST_MARGIN * self.cutoff_hz:
            return FilterSpec(cutoff_hz=raw_rate_hz / NYQUIST_MARGIN, order=self.order), True
        return FilterSpec(cutoff_hz=self.cutoff_hz, order=self.order), False


def operating_angle(raw: RawTrial, settings: PositionSettings) -> tuple[np.ndarray, str]:
    """θ_op at the raw rate [rad] and where it came from.

    The target if the file has one. Else θ low-passed at
    ``theta_op_cutoff_hz`` -- unless that slow part moves less than the fast
    part riding on it (standard deviations), i.e. the trial holds one angle:
    then θ_op is the mean angle. A pseudo-random perturbation has much of its
    power at low frequencies (a third below 0.5 Hz in the ankle recordings of
    docs/data-formats.md), which the low-pass would move from the perturbation
    into θ_op, changing the stiffness the fit sees by a fifth; a slow
    movement no larger than the perturbation is the perturbation's own.
    """
    if raw.has_target:
        return np.asarray(raw.target_rad, dtype=float), "target"
    theta = np.asarray(raw.theta_rad, dtype=float)
    slow = lowpass(theta, raw.rate_hz, FilterSpec(cutoff_hz=settings.theta_op_cutoff_hz, order=settings.order))
    if np.std(slow) < np.std(theta - slow):
        return np.full(theta.size, float(theta.mean())), (
            f"mean angle (fixed-angle trial: theta low-passed at {settings.theta_op_cutoff_hz:g} Hz moves less "
            f"than the perturbation on it, SD {np.std(slow):.3g} vs {np.std(theta - slow):.3g} rad)")
    return slow, f"theta low-passed at {settings.theta_op_cutoff_hz:g} Hz"


def _theta_op(raw: RawTrial, settings: PositionSettings) -> np.ndarray:
    return operating_angle(raw, settings)[0]


def perturbation_snr(raw: RawTrial, settings: PositionSettings = PositionSettings()) -> dict:
    """The perturbation's power against the angle's noise floor in the perturbation band.

    Returns
    -------
    dict
        ``snr`` [-], ``perturbation_rms_rad``, ``noise_psd`` [rad^2/Hz] (one-sided,
        the median Welch level in the top 60 % of the raw band), ``band_hz``.
    """
    from scipy import signal as _signal

    fs = raw.rate_hz
    spec, _ = settings.spec(fs)
    theta = np.asarray(raw.theta_rad, dtype=float)
    nperseg = int(min(theta.size, max(256, round(fs))))  # 1 s segments: 1 Hz resolution
    freq, psd = _signal.welch(theta - theta.mean(), fs=fs, nperseg=nperseg)
    top = freq >= 0.4 * fs
    noise_psd = float(np.median(psd[top])) if top.any() else 0.0
    low, high = settings.theta_op_cutoff_hz, spec.cutoff_hz
    p = lowpass(theta - _theta_op(raw, settings), fs, spec)
    power = float(np.mean(p ** 2))
    noise = noise_psd * (high - low)
    snr = power / noise if noise > 0 else (math.inf if power > 0 else 0.0)
    return {"snr": snr, "perturbation_rms_rad": math.sqrt(power), "noise_psd": noise_psd, "band_hz": (low, high)}


#: Where the target's "fast part" starts, in multiples of the θ_op cut-off (4 Hz at the default 0.5 Hz): a
#: slow imposed movement (ramps of half a second and longer) has next to no content above it, a perturbation
#: has much (a tenth of the ankle recordings' power lies above 3.2 Hz).
FAST_FACTOR = 8.0


def target_share(raw: RawTrial, settings: PositionSettings = PositionSettings()) -> float:
    """Least-squares share of the angle's fast part (above :data:`FAST_FACTOR` x the θ_op cut-off) that the
    target follows [-]: ~0 for a slow imposed movement, 1 for a target that is the angle."""
    fs = raw.rate_hz
    slow = FilterSpec(cutoff_hz=FAST_FACTOR * settings.theta_op_cutoff_hz, order=settings.order)
    fast_theta = raw.theta_rad - lowpass(raw.theta_rad, fs, slow)
    fast_target = raw.target_rad - lowpass(raw.target_rad, fs, slow)
    energy = float(fast_theta @ fast_theta)
    return float(fast_target @ fast_theta) / energy if energy > 0 else 0.0


def check_perturbation(raw: RawTrial, settings: PositionSettings = PositionSettings(),
                       angle_column: str = "theta_rad", target_column: str = "target_rad") -> dict:
    """Apply the rules of the position task; returns :func:`perturbation_snr`'s numbers (plus ``target_share``).

    Raises
    ------
    RawDataError
        Naming the file and the column: a target that carries the
        perturbation, or an angle that does not move beyond its noise.
    """
    snr = perturbation_snr(raw, settings)
    if not snr["snr"] >= settings.min_perturbation_snr:
        low, high = snr["band_hz"]
        around = "its target" if raw.has_target else "its operating angle"
        hint = (" -- or the target column carries the perturbation (it must hold the slow imposed movement only)"
                if raw.has_target else "")
        raise RawDataError(raw.path, f"no perturbation: the angle's power between {low:g} and {high:g} Hz around "
                           f"{around} is {snr['snr']:.3g} times its noise floor (at least "
                           f"{settings.min_perturbation_snr:g} needed); an imposed-position trial needs a "
                           f"perturbation that moves the joint{hint}", column=angle_column)
    share = target_share(raw, settings) if raw.has_target else 0.0
    if raw.has_target and share >= settings.max_target_share:
        raise RawDataError(raw.path, f"the target carries the perturbation: it follows {100 * share:.0f} % of the "
                           f"angle's variation above {FAST_FACTOR * settings.theta_op_cutoff_hz:g} Hz; it must hold "
                           "the slow imposed movement only (drop the column and the operating angle is the angle "
                           f"low-passed at {settings.theta_op_cutoff_hz:g} Hz)", column=target_column)
    return {**snr, "target_share": share}


def to_position_grid(raw: RawTrial, settings: PositionSettings = PositionSettings()) -> pd.DataFrame:
    """Filter, differentiate and resample a position trial onto its analysis grid (``settings.rate_hz``).

    Parameters
    ----------
    raw : RawTrial
        A validated ``position`` raw trial, torque already in the actuator's
        sign (positive pushes θ positive).
    settings : PositionSettings

    Returns
    -------
    pandas.DataFrame
        float64 columns :data:`POSITION_COLUMNS` [SI]; ``df.attrs`` records
        ``raw_rate_hz``, ``dt_s``, ``filter_cutoff_hz``, ``filter_order``,
        ``filter_cutoff_lowered``, ``theta_op_source``.

    Raises
    ------
    RawDataError
        If the trial is shorter than two analysis steps.
    """
    dt = settings.dt
    # 1e-6 of a step: a rate computed from decimal time stamps is off by round-off (60000 samples
    # at 1 kHz must give 12000 steps of 5 ms, not 11999)
    n_grid = math.floor(raw.duration_s / dt + 1e-6)
    if n_grid < 2 or raw.n_samples < 3:
        raise RawDataError(raw.path, f"the trial lasts {raw.duration_s:.6g} s ({raw.n_samples} samples), shorter "
                           f"than the two analysis steps of {dt:g} s its grid needs", column="time_s")
    spec, lowered = settings.spec(raw.rate_hz)
    t_raw = raw.time_s - raw.time_s[0]
    grid = np.arange(n_grid) * dt
    theta, omega, alpha = (resample_linear(t_raw, x, grid) for x in derivatives(raw.theta_rad, raw.rate_hz, spec))
    torque, d_torque, dd_torque = (resample_linear(t_raw, x, grid)
                                   for x in derivatives(raw.torque_nm, raw.rate_hz, spec))
    op, source = operating_angle(raw, settings)
    theta_op = resample_linear(t_raw, op, grid)
    columns = {"t": grid, "theta": theta, "omega": omega, "alpha": alpha, "D": torque, "dD": d_torque,
               "ddD": dd_torque, "target": theta_op, "err": theta_op - theta, "torque": torque}
    df = pd.DataFrame({name: np.asarray(columns[name], dtype=np.float64) for name in POSITION_COLUMNS})
    df.attrs.update(raw_rate_hz=float(raw.rate_hz), dt_s=dt, filter_cutoff_hz=float(spec.cutoff_hz),
                    filter_order=int(spec.order), filter_cutoff_lowered=lowered, theta_op_source=source)
    return df
