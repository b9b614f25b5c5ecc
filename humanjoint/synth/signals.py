"""Excitation and noise signals of the synthetic cohort (thesis Sections 2.3, 4.6)."""

from __future__ import annotations

import numpy as np
from scipy import signal as _signal


def multisine(t: np.ndarray, band_hz: tuple[float, float], n_components: int, peak: float,
              rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Multisine disturbance with new random phases (thesis Fig. 2.7).

    Components are spaced evenly over ``band_hz`` with amplitude ``1/sqrt(f)``
    (more slow push than fast shake, like a human-safe robot disturbance),
    and the sum is scaled so that its largest absolute value is ``peak``.
    A half-second raised-cosine fade-in avoids a torque jump at t = 0.

    Returns
    -------
    D, dD, ddD : ndarray, shape (n,)
        Torque [N m] and its exact first and second derivatives.
    """
    lo, hi = band_hz
    freqs = np.linspace(lo, hi, n_components)
    phases = rng.uniform(0.0, 2 * np.pi, n_components)
    amps = 1.0 / np.sqrt(freqs)
    w = 2 * np.pi * freqs[:, None]
    arg = w * t[None, :] + phases[:, None]
    s = (amps[:, None] * np.sin(arg)).sum(0)
    ds = (amps[:, None] * w * np.cos(arg)).sum(0)
    dds = -(amps[:, None] * w**2 * np.sin(arg)).sum(0)
    # fade-in envelope e(t) and its derivatives
    T = 0.5
    tau = np.clip(t / T, 0.0, 1.0)
    inside = (t < T).astype(float)
    e = 0.5 - 0.5 * np.cos(np.pi * tau)
    de = inside * 0.5 * np.pi / T * np.sin(np.pi * tau)
    dde = inside * 0.5 * (np.pi / T) ** 2 * np.cos(np.pi * tau)
    D = e * s
    dD = de * s + e * ds
    ddD = dde * s + 2 * de * ds + e * dds
    scale = peak / np.max(np.abs(D))
    return D * scale, dD * scale, ddD * scale


def band_limited_noise(n: int, fs: float, band_hz: tuple[float, float], sd: float,
                       rng: np.random.Generator) -> np.ndarray:
    """Gaussian noise band-passed to ``band_hz`` (4th-order Butterworth, zero phase), SD ``sd``."""
    if sd == 0:
        return np.zeros(n)
    white = rng.standard_normal(n + 2000)
    sos = _signal.butter(4, band_hz, btype="bandpass", fs=fs, output="sos")
    x = _signal.sosfiltfilt(sos, white)[1000:-1000]
    return x * (sd / x.std())


def stiffness_transient(t: np.ndarray, amplitude: float, decay_s: float, frequency_hz: float,
                        phase: float) -> np.ndarray:
    """Early high-magnitude stiffness swing that dies out in ~3 s (thesis Fig. 4.1) [N m/rad]."""
    return amplitude * np.exp(-t / decay_s) * np.sin(2 * np.pi * frequency_hz * t + phase)


def quantize(x: np.ndarray, step: float) -> np.ndarray:
    """Round to a multiple of ``step`` (encoder counts)."""
    return np.round(x / step) * step
