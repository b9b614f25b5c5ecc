"""Synthetic subjects: a written ground truth turned into raw 1 kHz trials (docs/data-formats.md).

A virtual subject is an NMM (docs/model.md) whose stiffness follows a hidden law of
docs/model.md terms, plus an early high-magnitude transient (thesis Fig. 4.1),
driven by a multisine disturbance (0.1-2 Hz, new phases each trial) or a
visual step, with band-limited motor noise on the plant torque (unknown to the
subject's forward model), sensor noise and encoder quantization on the
recorded angle. The simulation runs with the stiffness updated every 1 ms (the
"continuous" human); the pipeline later sees only the raw files.

The ground truth is written beside the raw files and is read by no fitting
stage; only the recovery reports compare against it.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..nmm import NMMParams, StiffnessLaw, simulate
from ..tasks import NMM_TASKS, TASKS
from . import signals as sig


@dataclass(frozen=True)
class NoiseSpec:
    """Measurement and motor noise of the virtual rig."""

    encoder_counts_per_rev: int = 4096
    theta_sd_rad: float = 0.0003
    torque_sd_nm: float = 0.003
    motor_noise_sd_nm: float = 0.01
    motor_noise_band_hz: tuple[float, float] = (0.3, 5.0)


@dataclass(frozen=True)
class SynthSettings:
    """Cohort-wide settings of the synthetic rig (config key ``synthetic``)."""

    seed: int = 20140501
    rate_hz: float = 1000.0
    disturbance_duration_s: float = 20.0
    disturbance_band_hz: tuple[float, float] = (0.1, 2.0)
    disturbance_components: int = 20
    disturbance_peak_nm: float = 1.5
    step_duration_s: float = 4.0
    step_onset_s: tuple[float, float] = (0.8, 1.5)
    step_amplitude_deg: tuple[float, float] = (10.0, 30.0)
    transient_amplitude: float = 6.0
    transient_decay_s: float = 1.0
    transient_frequency_hz: float = 1.1
    law_delay_s: float = 0.02
    noise: NoiseSpec = field(default_factory=NoiseSpec)

    @classmethod
    def from_config(cls, cfg: dict) -> SynthSettings:
        cfg = dict(cfg or {})
        noise = NoiseSpec(**{k: tuple(v) if isinstance(v, list) else v for k, v in cfg.pop("noise", {}).items()})
        kwargs = {k: tuple(v) if isinstance(v, list) else v for k, v in cfg.items()}
        return cls(noise=noise, **kwargs)


@dataclass(frozen=True)
class SyntheticSubject:
    """Ground truth of one virtual subject.

    Parameters
    ----------
    name : str
    params : NMMParams
        True NMM constants (anthropometrics included).
    law : StiffnessLaw
        Hidden stiffness law, SI units.
    trials : dict
        Number of trials per task, e.g. ``{"step": 6, "disturbance": 10}``.
    transient_scale : float
        Multiplies the cohort's early stiffness transient (0 for none).
    angle_unit : str
        ``"rad"`` or ``"deg"``: the unit the raw files are written in.
    """

    name: str
    params: NMMParams
    law: StiffnessLaw
    trials: dict
    transient_scale: float = 1.0
    angle_unit: str = "rad"

    @classmethod
    def from_config(cls, name: str, entry: dict) -> SyntheticSubject:
        truth = entry["synthetic"]
        nmm = {"height_m": entry["height_m"], "mass_kg": entry["mass_kg"], **truth.get("nmm", {})}
        params = NMMParams.from_mapping(nmm, source=f"subjects.{name}.synthetic.nmm")
        law_map = truth.get("law") or {"1": params.K0}
        law = StiffnessLaw.from_dict(law_map, source=f"subjects.{name}.synthetic.law")
        # the NMM's tasks only: position trials have a ground truth of their own (humanjoint/synth/position.py)
        trials = {task: int(truth.get("trials", {}).get(task, 0)) for task in NMM_TASKS}
        return cls(name, params, law, trials, float(truth.get("transient_scale", 1.0)),
                   truth.get("angle_unit", "rad"))


def trial_rng(seed: int, subject: str, task: str, trial: int) -> np.random.Generator:
    """Independent, reproducible random stream per (subject, task, trial)."""
    return np.random.default_rng(np.random.SeedSequence([seed, zlib.crc32(subject.encode()), TASKS.index(task), trial]))


def generate_trial(subject: SyntheticSubject, task: str, trial: int, settings: SynthSettings) -> tuple[pd.DataFrame, pd.DataFrame]:
    """One raw trial and its ground truth.

    Returns
    -------
    raw : DataFrame
        docs/data-formats.md columns at ``settings.rate_hz``: ``time_s``,
        ``theta_rad`` (or ``theta_deg``), ``torque_nm``, ``target_rad`` (or ``target_deg``).
    truth : DataFrame
        At the raw rate: ``t``, noise-free ``theta``, true ``k`` and its
        ``k_law`` and ``k_transient`` parts [N m/rad], true torque ``D`` [N m]
        and ``motor_noise`` [N m].
    """
    rng = trial_rng(settings.seed, subject.name, task, trial)
    fs = settings.rate_hz
    h = 1.0 / fs
    if task == "disturbance":
        duration = settings.disturbance_duration_s
    else:
        duration = settings.step_duration_s
    n = int(round(duration * fs))
    t = np.arange(n) * h
    if task == "disturbance":
        D, dD, ddD = sig.multisine(t, settings.disturbance_band_hz, settings.disturbance_components,
                                   settings.disturbance_peak_nm, rng)
        target = np.zeros(n)
    else:
        D = dD = ddD = np.zeros(n)
        onset = rng.uniform(*settings.step_onset_s)
        amplitude = np.deg2rad(rng.uniform(*settings.step_amplitude_deg)) * rng.choice([-1.0, 1.0])
        target = np.where(t >= onset, amplitude, 0.0)
    noise = settings.noise
    motor = sig.band_limited_noise(n, fs, noise.motor_noise_band_hz, noise.motor_noise_sd_nm, rng)
    transient = subject.transient_scale * sig.stiffness_transient(
        t, settings.transient_amplitude, settings.transient_decay_s, settings.transient_frequency_hz,
        rng.uniform(0, 2 * np.pi))
    result = simulate(
        subject.params, D, target, dt=h, h=h, input_dt=h,
        stiffness=transient, law=subject.law,
        law_signals=np.column_stack([D, dD, ddD]),
        law_delay=settings.law_delay_s, plant_torque=D + motor,
    )
    if not result.ok:
        raise RuntimeError(
            f"synthetic subject {subject.name}, {task} trial {trial}: the ground-truth simulation "
            f"diverged at t={result.fail_time:.3f} s; make its hidden law or transient milder"
        )
    step = 2 * np.pi / noise.encoder_counts_per_rev
    theta_meas = sig.quantize(result.theta + rng.normal(0.0, noise.theta_sd_rad, n), step)
    torque_meas = D + rng.normal(0.0, noise.torque_sd_nm, n)
    if subject.angle_unit == "deg":
        raw = pd.DataFrame({"time_s": t, "theta_deg": np.rad2deg(theta_meas), "torque_nm": torque_meas,
                            "target_deg": np.rad2deg(target)})
    else:
        raw = pd.DataFrame({"time_s": t, "theta_rad": theta_meas, "torque_nm": torque_meas, "target_rad": target})
    truth = pd.DataFrame({"t": t, "theta": result.theta, "k": result.k, "k_law": result.k - transient,
                          "k_transient": transient, "D": D, "dD": dD, "ddD": ddD, "motor_noise": motor})
    return raw, truth


def truth_on_grid(truth: pd.DataFrame, dt: float = 0.02) -> pd.DataFrame:
    """The 1 kHz ground truth on the analysis grid.

    Signals are sampled at the grid times ``t_i``; the stiffness columns are
    averaged over each step ``[t_i, t_i + dt)``, the value a k(i) held over the
    step has to match.
    """
    h = float(truth["t"].iloc[1] - truth["t"].iloc[0])
    S = int(round(dt / h))
    N = len(truth) // S
    out = {"t": np.arange(N) * dt}
    for col in truth.columns.drop("t"):
        values = truth[col].to_numpy()[: N * S].reshape(N, S)
        out[col] = values.mean(axis=1) if col.startswith("k") else values[:, 0]
    return pd.DataFrame(out)


def truth_record(subject: SyntheticSubject, settings: SynthSettings) -> dict:
    """A subject's ground truth (constants, hidden law, rig settings) as the JSON ``truth/subject.json`` holds."""
    return {
        "synthetic": True,
        "subject": subject.name,
        "nmm": subject.params.to_dict(),
        "J": subject.params.J,
        "law": subject.law.to_dict(),
        "transient_scale": subject.transient_scale,
        "trials": subject.trials,
        "settings": _jsonable(settings),
    }


def _jsonable(obj):
    if hasattr(obj, "__dataclass_fields__"):
        return {k: _jsonable(getattr(obj, k)) for k in obj.__dataclass_fields__}
    if isinstance(obj, tuple):
        return list(obj)
    return obj
