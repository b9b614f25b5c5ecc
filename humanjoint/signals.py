"""Signal conditioning shared by ingest, the simulator and the law (thesis Sections 2.3, 4.2).

The documented derivative filter: a zero-phase Butterworth low-pass
(``order`` poles, run forward and backward, so the magnitude response is
``1/(1+(f/fc)^(2*order))`` and there is no lag), then second-order central
differences on the filtered signal (one-sided at the ends). It doubles as the
anti-aliasing filter before decimation to 50 Hz: with the default 10 Hz
cutoff, content at the 25 Hz Nyquist frequency of the analysis grid is
attenuated by 1/(1+2.5^8) (-32 dB), while the 0.1-2 Hz disturbance band
passes with a gain above 0.99999.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FilterSpec:
    """Low-pass used for anti-aliasing and derivatives.

    Parameters
    ----------
    cutoff_hz : float
        Cut-off frequency [Hz]; must lie below the Nyquist frequency of every
        rate it is applied at.
    order : int
        Butterworth order of one pass (the zero-phase filter has twice it).
    """

    cutoff_hz: float = 10.0
    order: int = 4

    def __post_init__(self) -> None:
        if not self.cutoff_hz > 0:
            raise ValueError(f"filter cutoff_hz must be > 0, got {self.cutoff_hz!r}")
        if int(self.order) != self.order or self.order < 1:
            raise ValueError(f"filter order must be a positive integer, got {self.order!r}")


def lowpass(x: np.ndarray, fs: float, spec: FilterSpec = FilterSpec()) -> np.ndarray:
    """Zero-phase Butterworth low-pass of ``x`` sampled at ``fs`` Hz."""
    from scipy import signal as _signal  # here: importing scipy.signal costs most of a short job's start-up

    x = np.asarray(x, dtype=float)
    nyquist = 0.5 * fs
    if spec.cutoff_hz >= nyquist:
        raise ValueError(
            f"filter cutoff {spec.cutoff_hz} Hz is not below the Nyquist frequency {nyquist} Hz "
            f"of a {fs} Hz signal"
        )
    sos = _signal.butter(int(spec.order), spec.cutoff_hz, fs=fs, output="sos")
    padlen = min(x.size - 1, int(3 * fs / spec.cutoff_hz))
    return _signal.sosfiltfilt(sos, x, padlen=padlen, padtype="odd")


def derivatives(x: np.ndarray, fs: float, spec: FilterSpec = FilterSpec()) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Filtered signal and its first two time derivatives.

    Parameters
    ----------
    x : ndarray, shape (n,)
        Uniformly sampled signal (any unit u).
    fs : float
        Sample rate [Hz].

    Returns
    -------
    x_f, dx, ddx : ndarray, shape (n,)
        Filtered signal [u], its derivative [u/s] and second derivative [u/s^2].
    """
    x_f = lowpass(x, fs, spec)
    step = 1.0 / fs
    dx = np.gradient(x_f, step, edge_order=2)
    ddx = np.gradient(dx, step, edge_order=2)
    return x_f, dx, ddx


def resample_linear(t_in: np.ndarray, x: np.ndarray, t_out: np.ndarray) -> np.ndarray:
    """Linear interpolation of ``x(t_in)`` at ``t_out`` (held at the ends)."""
    return np.interp(t_out, t_in, x)


def resample_hold(t_in: np.ndarray, x: np.ndarray, t_out: np.ndarray) -> np.ndarray:
    """Zero-order hold (previous sample) of ``x(t_in)`` at ``t_out``.

    Used for the target, a step signal that linear interpolation would smear.
    """
    idx = np.searchsorted(t_in, t_out + 1e-9 * (t_in[1] - t_in[0] if t_in.size > 1 else 1.0), side="right") - 1
    return np.asarray(x)[np.clip(idx, 0, len(x) - 1)]
