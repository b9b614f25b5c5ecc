"""Synthetic imposed-position trials: a written ground truth turned into raw 1 kHz trials (docs/data-formats.md).

A virtual joint is driven through a ramp-and-hold movement over several
operating angles (raised-cosine ramps between holds, the angles in a new
order each trial, or as written with ``angle_order: as_given``) with a small pseudo-random perturbation on it (a random
binary sequence with a minimum switching interval, smoothed by a
second-order actuator of ``actuator_hz``). The torque it returns is the
model of docs/model.md ("Imposed-position trials") with a stiffness that is a
hidden function of the operating angle, plus what that model does not hold:
a delayed, half-wave rectified, low-passed velocity reflex and sensor noise::

    D = I α + B ω + k(t) (θ - θ_op) + T0(t) + g LP[max(ω(t - δ), 0)] + noise

with LP a first-order low-pass of time constant ``reflex_tau_s`` or, when
``reflex_wn_hz`` is given, the second-order ``ωn² / (s² + 2 ζ ωn s + ωn²)``
of the field's parallel-cascade model (the form the reflex pathway fits).

The stiffness ``shape`` says what k(t) follows (:data:`SHAPES`):

* ``exponential``, ``polynomial`` -- a function of the operating angle,
  ``k(t) = f(θ_op(t))``; T0 is drawn per trial (a new contraction level) and
  held constant;
* ``cycle`` -- at one fixed operating angle, k rises and falls once in every
  cycle of ``cycle_s`` seconds (a raised cosine between ``k_low`` and
  ``k_high``, cycles counted from t = 0), T0 drawn per trial as above;
* ``ramp`` -- at one fixed operating angle, a contraction: T0(t) rises over
  the trial from ``T0_nm[0]`` to ``T0_nm[1]`` (a raised cosine) and
  ``k(t) = k0 + gain T0(t)``.

The elastic torque at the operating angle is taken as held by T0, so the
intrinsic part is exactly the model's. The ground truth (k(t) and T0(t) on the
analysis grid, the constants, the reflex torque) is written beside the raw
files and read by no fitting stage.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

#: How a trial visits ``angles_rad``: in a random order per trial, or as written (e.g. a sweep up and down).
ANGLE_ORDERS = ("shuffled", "as_given")
#: The stiffness shapes a ground truth may name (module docstring).
SHAPES = ("exponential", "polynomial", "cycle", "ramp")
#: The shapes whose k is a function of the operating angle alone.
ANGLE_SHAPES = ("exponential", "polynomial")
#: Keys each shape needs beside ``shape``.
_SHAPE_KEYS = {"exponential": ("k0", "rate"), "polynomial": ("coefficients",),
               "cycle": ("k_low", "k_high", "cycle_s"), "ramp": ("k0", "gain", "T0_nm")}
#: Index of this task in the synthetic seed sequence (``TASKS.index("position")``).
_TASK_INDEX = 2


@dataclass(frozen=True)
class PositionTruth:
    """Ground truth of one synthetic position subject (config ``subjects.NAME.synthetic.position``).

    Parameters
    ----------
    stiffness : dict
        ``{"shape": "exponential", "k0": K, "rate": a}`` for ``k = K exp(a θ_op)``,
        ``{"shape": "polynomial", "coefficients": [c0, c1, ...]}`` for ``k = sum c_j θ_op^j``,
        ``{"shape": "cycle", "k_low": k1, "k_high": k2, "cycle_s": P}`` for
        ``k = k1 + (k2 - k1) (1 - cos(2 π t / P)) / 2``, or
        ``{"shape": "ramp", "k0": a, "gain": b, "T0_nm": [T_start, T_end]}`` for ``k = a + b T0(t)``
        [N m/rad; 1/rad for ``gain``; s for ``cycle_s``; N m for ``T0_nm``]. ``cycle`` and ``ramp``
        hold one operating angle.
    inertia : float
        I [kg m^2].
    damping : float
        B [N m s/rad].
    background_nm : (float, float)
        Range of the per-trial background torque T0 [N m] (not used by ``ramp``, whose T0(t) is written).
    reflex_gain, reflex_delay_s, reflex_tau_s : float
        The reflex pathway: gain [N m s/rad], delay [s], first-order low-pass time constant [s].
    reflex_wn_hz, reflex_zeta : float or None, float
        When ``reflex_wn_hz`` is set, a second-order low-pass of natural frequency [Hz] and damping [-]
        in place of the first-order one.
    angles_rad : tuple of float
        Operating angles of the holds [rad].
    angle_order : str
        ``shuffled`` (a new random order each trial) or ``as_given`` (the holds in the written order, a
        value written twice held twice: a sweep up and down visits every angle in each half of the trial).
    hold_s, ramp_s : float
        Length of each hold and of each ramp between holds [s].
    perturbation_rad : float
        Amplitude of the binary perturbation before the actuator [rad].
    switch_s : float
        Shortest interval between its switches [s].
    actuator_hz : float
        Natural frequency of the second-order (critically damped) actuator that smooths it [Hz].
    theta_sd_rad, torque_sd_nm : float
        White sensor noise on the recorded angle and torque.
    rate_hz : float
        Raw sample rate [Hz].
    length_s : float or None
        Trial length [s]; None: one hold and one ramp per operating angle.
    """

    stiffness: dict = field(default_factory=lambda: {"shape": "exponential", "k0": 90.0, "rate": 4.0})
    inertia: float = 0.016
    damping: float = 0.8
    background_nm: tuple = (1.0, 10.0)
    reflex_gain: float = 6.0
    reflex_delay_s: float = 0.04
    reflex_tau_s: float = 0.05
    reflex_wn_hz: float | None = None
    reflex_zeta: float = 1.0
    angles_rad: tuple = (-0.2, -0.1, 0.0, 0.1, 0.2)
    angle_order: str = "shuffled"
    hold_s: float = 4.0
    ramp_s: float = 1.0
    perturbation_rad: float = 0.015
    switch_s: float = 0.03
    actuator_hz: float = 12.0
    theta_sd_rad: float = 2e-5
    torque_sd_nm: float = 0.2
    rate_hz: float = 1000.0
    length_s: float | None = None

    def __post_init__(self) -> None:
        shape = self.stiffness.get("shape")
        if shape not in SHAPES:
            raise ValueError(f"synthetic.position.stiffness.shape must be one of {SHAPES}, got {shape!r}")
        missing = [key for key in _SHAPE_KEYS[shape] if self.stiffness.get(key) in (None, [], ())]
        if missing:
            raise ValueError(f"synthetic.position.stiffness: shape {shape} needs {', '.join(_SHAPE_KEYS[shape])}; "
                             f"missing {', '.join(missing)}")
        if self.angle_order not in ANGLE_ORDERS:
            raise ValueError(f"synthetic.position.angle_order must be one of {ANGLE_ORDERS}, got {self.angle_order!r}")
        if len(self.angles_rad) < 1 or self.hold_s <= 0 or self.ramp_s <= 0:
            raise ValueError("synthetic.position: angles_rad, hold_s and ramp_s must describe at least one hold")
        if self.length_s is not None and not self.length_s > 0:
            raise ValueError(f"synthetic.position.length_s must be a positive number of seconds, got {self.length_s}")
        if shape in ANGLE_SHAPES:
            k = self.k(np.asarray(self.angles_rad, dtype=float))
            if np.any(k <= 0):
                raise ValueError(f"synthetic.position.stiffness is not positive over the operating angles: {k}")
            return
        if len(self.angles_rad) != 1:
            raise ValueError(f"synthetic.position: stiffness shape {shape} holds one operating angle; "
                             f"angles_rad has {len(self.angles_rad)}")
        if shape == "cycle":
            low, high, period = (float(self.stiffness[key]) for key in ("k_low", "k_high", "cycle_s"))
            if not (0 < low <= high and period > 0):
                raise ValueError(f"synthetic.position.stiffness: a cycle needs 0 < k_low <= k_high and cycle_s > 0, "
                                 f"got {low}, {high}, {period}")
        else:
            T0 = [float(v) for v in self.stiffness["T0_nm"]]
            if len(T0) != 2:
                raise ValueError(f"synthetic.position.stiffness.T0_nm must be [start, end] [N m], got {T0}")
            k = float(self.stiffness["k0"]) + float(self.stiffness["gain"]) * np.asarray(T0)
            if np.any(k <= 0):
                raise ValueError(f"synthetic.position.stiffness: a ramp's k = k0 + gain T0 is not positive "
                                 f"over T0_nm {T0}: {k}")

    @classmethod
    def from_config(cls, entry: dict) -> PositionTruth:
        values = {k: tuple(v) if isinstance(v, list) and k != "stiffness" else v for k, v in dict(entry).items()}
        return cls(**values)

    @property
    def angle_law(self) -> bool:
        """Whether k is a function of the operating angle alone (then :meth:`k` gives it)."""
        return self.stiffness["shape"] in ANGLE_SHAPES

    def k(self, theta_op: np.ndarray) -> np.ndarray:
        """The hidden stiffness at the operating angle [N m/rad] (shapes ``exponential``, ``polynomial``)."""
        if not self.angle_law:
            raise ValueError(f"synthetic.position.stiffness: shape {self.stiffness['shape']} is not a function of "
                             "the operating angle; use stiffness_and_background(t, ...)")
        theta_op = np.asarray(theta_op, dtype=float)
        if self.stiffness["shape"] == "exponential":
            return float(self.stiffness["k0"]) * np.exp(float(self.stiffness["rate"]) * theta_op)
        return np.polynomial.polynomial.polyval(theta_op, [float(c) for c in self.stiffness["coefficients"]])

    def stiffness_and_background(self, t: np.ndarray, theta_op: np.ndarray, T0_trial: float) -> tuple[np.ndarray, np.ndarray]:
        """k(t) [N m/rad] and T0(t) [N m] at the times ``t`` [s], operating angle ``theta_op`` [rad].

        ``T0_trial`` is the trial's drawn background torque [N m], held by every
        shape but ``ramp``, whose T0(t) is the written rise.
        """
        t = np.asarray(t, dtype=float)
        shape, p = self.stiffness["shape"], self.stiffness
        if shape in ANGLE_SHAPES:
            return self.k(theta_op), np.full(t.size, float(T0_trial))
        if shape == "cycle":
            phase = 0.5 - 0.5 * np.cos(2.0 * np.pi * t / float(p["cycle_s"]))
            k = float(p["k_low"]) + (float(p["k_high"]) - float(p["k_low"])) * phase
            return k, np.full(t.size, float(T0_trial))
        start, end = (float(v) for v in p["T0_nm"])
        T0 = start + (end - start) * (0.5 - 0.5 * np.cos(np.pi * np.clip(t / self.duration_s, 0.0, 1.0)))
        return float(p["k0"]) + float(p["gain"]) * T0, T0

    @property
    def duration_s(self) -> float:
        """Trial length [s]: ``length_s``, or one hold and one ramp per operating angle."""
        if self.length_s is not None:
            return float(self.length_s)
        return len(self.angles_rad) * (self.hold_s + self.ramp_s)


def trial_rng(seed: int, subject: str, trial: int) -> np.random.Generator:
    """The random stream of one position trial (as :func:`humanjoint.synth.cohort.trial_rng` seeds the others)."""
    return np.random.default_rng(np.random.SeedSequence([seed, zlib.crc32(subject.encode()), _TASK_INDEX, trial]))


def _movement(truth: PositionTruth, t: np.ndarray, order: np.ndarray) -> np.ndarray:
    """θ_op: from the first angle, a raised-cosine ramp to each next one, then a hold [rad]."""
    angles = np.asarray(truth.angles_rad, dtype=float)[order]
    out = np.full(t.size, angles[0])
    period = truth.hold_s + truth.ramp_s
    for j in range(1, angles.size):
        start = j * period - truth.ramp_s
        tau = np.clip((t - start) / truth.ramp_s, 0.0, 1.0)
        out += (angles[j] - angles[j - 1]) * (0.5 - 0.5 * np.cos(np.pi * tau))
    return out


def _perturbation(truth: PositionTruth, n: int, fs: float, rng: np.random.Generator) -> np.ndarray:
    """A random binary sequence (switch intervals >= ``switch_s``) through a critically damped actuator [rad]."""
    from scipy import signal

    levels = np.empty(n)
    i, value = 0, rng.choice([-1.0, 1.0])
    min_steps = max(1, int(round(truth.switch_s * fs)))
    while i < n:
        length = min_steps * int(rng.integers(1, 5))
        levels[i: i + length] = value
        value = -value if rng.random() < 0.7 else value
        i += length
    wn = 2 * np.pi * truth.actuator_hz
    b, a = signal.bilinear([wn ** 2], [1.0, 2 * wn, wn ** 2], fs=fs)
    smooth = signal.lfilter(b, a, levels)
    return truth.perturbation_rad * (smooth - smooth.mean())


def reflex(omega: np.ndarray, fs: float, gain: float, delay_s: float, tau_s: float,
           wn_hz: float | None = None, zeta: float = 1.0) -> np.ndarray:
    """``gain LP[max(ω(t - delay), 0)]`` [N m]: first-order low-pass of ``tau_s`` (exact discretization), or
    with ``wn_hz`` the second-order ``ωn² / (s² + 2 ζ ωn s + ωn²)`` (bilinear, prewarped at ωn; at 1 kHz near exact)."""
    from scipy.signal import bilinear, lfilter

    shift = int(round(delay_s * fs))
    delayed = np.concatenate([np.zeros(shift), omega[: omega.size - shift]]) if shift else omega
    if wn_hz is None:
        a = np.exp(-1.0 / (fs * tau_s))
        return gain * lfilter([1.0 - a], [1.0, -a], np.maximum(delayed, 0.0))
    w = 2.0 * fs * np.tan(np.pi * wn_hz / fs)
    b, a = bilinear([w * w], [1.0, 2.0 * zeta * w, w * w], fs=fs)
    return gain * lfilter(b, a, np.maximum(delayed, 0.0))


def generate_position_trial(name: str, truth: PositionTruth, trial: int, seed: int) -> tuple[pd.DataFrame, pd.DataFrame, dict]:
    """One raw position trial, its ground truth at the raw rate, and the trial's own constants.

    Returns
    -------
    raw : DataFrame
        ``time_s theta_rad torque_nm target_rad`` (the raw format of docs/data-formats.md).
    truth : DataFrame
        ``t theta theta_op k T0 reflex intrinsic torque`` at the raw rate, noise-free.
    constants : dict
        ``T0`` [N m] of this trial (a ramp's: its mean over the trial) and the angle order.
    """
    rng = trial_rng(seed, name, trial)
    fs = truth.rate_hz
    n = int(round(truth.duration_s * fs))
    t = np.arange(n) / fs
    order = rng.permutation(len(truth.angles_rad))  # drawn for both orders: the rest of the stream is the same
    if truth.angle_order == "as_given":
        order = np.arange(len(truth.angles_rad))
    theta_op = _movement(truth, t, order)
    theta = theta_op + _perturbation(truth, n, fs, rng)
    omega = np.gradient(theta, 1.0 / fs, edge_order=2)
    alpha = np.gradient(omega, 1.0 / fs, edge_order=2)
    T0_trial = float(rng.uniform(*truth.background_nm))
    k, T0 = truth.stiffness_and_background(t, theta_op, T0_trial)
    reflex_torque = reflex(omega, fs, truth.reflex_gain, truth.reflex_delay_s, truth.reflex_tau_s,
                           truth.reflex_wn_hz, truth.reflex_zeta)
    intrinsic = truth.inertia * alpha + truth.damping * omega + k * (theta - theta_op) + T0
    torque = intrinsic + reflex_torque
    raw = pd.DataFrame({"time_s": t, "theta_rad": theta + rng.normal(0.0, truth.theta_sd_rad, n),
                        "torque_nm": torque + rng.normal(0.0, truth.torque_sd_nm, n), "target_rad": theta_op})
    ground = pd.DataFrame({"t": t, "theta": theta, "theta_op": theta_op, "k": k, "T0": T0, "reflex": reflex_torque,
                           "intrinsic": intrinsic, "torque": torque})
    return raw, ground, {"T0": float(np.mean(T0)), "order": [float(truth.angles_rad[i]) for i in order]}


def position_truth_on_grid(ground: pd.DataFrame, dt: float) -> pd.DataFrame:
    """The raw-rate ground truth sampled at the analysis grid ``t_i = i dt``."""
    h = float(ground["t"].iloc[1] - ground["t"].iloc[0])
    step = int(round(dt / h))
    n = int(np.floor(len(ground) / step + 1e-6))
    out = ground.iloc[: n * step: step].reset_index(drop=True).copy()
    out["t"] = np.arange(len(out)) * dt
    return out


def position_truth_record(name: str, truth: PositionTruth, trials: int, constants: list[dict], seed: int) -> dict:
    """The subject's ground truth as ``truth/subject.json`` holds it."""
    return {"synthetic": True, "subject": name, "paradigm": "impedance",
            "position": {k: (list(v) if isinstance(v, tuple) else v) for k, v in truth.__dict__.items()},
            "trials": {"position": trials}, "seed": seed, "trial_constants": constants}
