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

import sys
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
    """Zero-phase Butterworth low-pass of ``x`` sampled at ``fs`` Hz.

    The same filter, and the same numbers to the last bit, as
    ``scipy.signal.sosfiltfilt(scipy.signal.butter(order, cutoff, fs=fs, output="sos"), x,
    padtype="odd", padlen=min(n - 1, 3 fs / cutoff))`` (``tests/test_signals.py``
    checks it bit for bit), written here because importing ``scipy.signal`` took
    about 0.6 s of every ingest job's second or so.
    """
    x = np.asarray(x, dtype=float)
    nyquist = 0.5 * fs
    if spec.cutoff_hz >= nyquist:
        raise ValueError(
            f"filter cutoff {spec.cutoff_hz} Hz is not below the Nyquist frequency {nyquist} Hz "
            f"of a {fs} Hz signal"
        )
    sos = butter_sos(int(spec.order), spec.cutoff_hz, fs)
    padlen = min(x.size - 1, int(3 * fs / spec.cutoff_hz))
    return sosfiltfilt(sos, x, padlen)


# ---- Butterworth low-pass design and zero-phase filtering, as scipy.signal computes them ----


def butter_sos(order: int, cutoff_hz: float, fs: float) -> np.ndarray:
    """Second-order sections of a digital Butterworth low-pass, shape (ceil(order/2), 6).

    scipy.signal's own steps (``buttap``, ``lp2lp_zpk``, ``bilinear_zpk``,
    ``zpk2sos`` with its "nearest" pairing), in the same order of operations.
    """
    if int(order) != order or order < 1:
        raise ValueError(f"filter order must be a positive integer, got {order!r}")
    wn = np.asarray(cutoff_hz, dtype=np.float64) / (fs / 2)
    if not 0 < wn < 1:
        raise ValueError(f"cut-off {cutoff_hz} Hz must lie in (0, {fs / 2}) Hz")
    # analog prototype, pre-warped cut-off (the design runs at fs = 2)
    m = np.arange(-order + 1, order, 2, dtype=np.float64)
    p = -np.exp(1j * np.pi * m / (2 * order))
    warped = 2 * 2.0 * np.tan(np.pi * wn / 2.0)
    wo = float(warped)
    p = wo * p
    k = 1.0 * wo**order
    # bilinear transform; the zeros at infinity go to the Nyquist frequency
    k = k * np.real(np.prod(4.0 - np.asarray([], dtype=np.float64)) / np.prod(4.0 - p))
    p = (4.0 + p) / (4.0 - p)
    z = np.concatenate((np.asarray([], dtype=np.float64), -np.ones(order)))
    return _zpk2sos_nearest(z, p, k)


def _zpk2sos_nearest(z, p, k) -> np.ndarray:
    p = np.concatenate((p, np.zeros(max(len(z) - len(p), 0))))
    z = np.concatenate((z, np.zeros(max(len(p) - len(z), 0))))
    n_sections = (max(len(p), len(z)) + 1) // 2
    if len(p) % 2 == 1:
        p = np.concatenate((p, [0.0]))
        z = np.concatenate((z, [0.0]))
    z = np.concatenate(_cplxreal(z))
    p = np.concatenate(_cplxreal(p))
    k = np.asarray(k).real

    def worst(q):  # digital: the closest to the unit circle
        return np.argmin(np.abs(1 - np.abs(q)))

    sos = np.zeros((n_sections, 6))
    for si in range(n_sections - 1, -1, -1):
        p1_idx = worst(p)
        p1 = p[p1_idx]
        p = np.delete(p, p1_idx)
        if np.isreal(p1) and np.isreal(p).sum() == 0:
            z1_idx = _nearest(z, p1, "real")
            z1 = z[z1_idx]
            z = np.delete(z, z1_idx)
            sos[si] = _section([z1, 0], [p1, 0])
        elif len(p) + 1 == len(z) and not np.isreal(p1) and np.isreal(p).sum() == 1 and np.isreal(z).sum() == 1:
            z1_idx = _nearest(z, p1, "complex")
            z1 = z[z1_idx]
            z = np.delete(z, z1_idx)
            sos[si] = _section([z1, z1.conj()], [p1, p1.conj()])
        else:
            if np.isreal(p1):
                real = np.flatnonzero(np.isreal(p))
                p2_idx = real[worst(p[real])]
                p2 = p[p2_idx]
                p = np.delete(p, p2_idx)
            else:
                p2 = p1.conj()
            if len(z) > 0:
                z1_idx = _nearest(z, p1, "any")
                z1 = z[z1_idx]
                z = np.delete(z, z1_idx)
                if not np.isreal(z1):
                    sos[si] = _section([z1, z1.conj()], [p1, p2])
                elif len(z) > 0:
                    z2_idx = _nearest(z, p1, "real")
                    z2 = z[z2_idx]
                    z = np.delete(z, z2_idx)
                    sos[si] = _section([z1, z2], [p1, p2])
                else:
                    sos[si] = _section([z1], [p1, p2])
            else:
                sos[si] = _section([], [p1, p2])
    sos[0][:3] *= k
    return sos


def _cplxreal(z):
    z = np.atleast_1d(z)
    if z.size == 0:
        return z, z
    tol = 100 * np.finfo((1.0 * z).dtype).eps
    z = z[np.lexsort((abs(z.imag), z.real))]
    real_indices = abs(z.imag) <= tol * abs(z)
    zr = z[real_indices].real
    if len(zr) == len(z):
        return np.array([]), zr
    z = z[~real_indices]
    zp = z[z.imag > 0]
    zn = z[z.imag < 0]
    same_real = np.diff(zp.real) <= tol * abs(zp[:-1])
    diffs = np.diff(np.concatenate(([0], same_real, [0])))
    for start, stop in zip(np.nonzero(diffs > 0)[0], np.nonzero(diffs < 0)[0] + 1):
        for chunk in (zp[start:stop], zn[start:stop]):
            chunk[...] = chunk[np.lexsort([abs(chunk.imag)])]
    return (zp + zn.conj()) / 2, zr


def _nearest(fro, to, which: str):
    order = np.argsort(np.abs(fro - to))
    if which == "any":
        return order[0]
    mask = np.isreal(fro[order])
    if which == "complex":
        mask = ~mask
    return order[np.nonzero(mask)[0][0]]


def _poly(zeros) -> np.ndarray:
    zeros = np.atleast_1d(np.asarray(zeros))
    if zeros.shape[0] == 0:
        return np.asarray(1.0, dtype=np.real(zeros).dtype)
    a = np.ones((1,), dtype=zeros.dtype)
    one = np.ones_like(zeros[0])
    for zero in zeros:
        a = np.convolve(a, np.stack((one, -zero)), mode="full")
    if np.iscomplexobj(a):
        roots = np.asarray(zeros, dtype=np.complex128)
        if np.all(np.sort(np.imag(roots)) == np.sort(np.imag(np.conj(roots)))):
            a = np.asarray(np.real(a), copy=True)
    return a


def _section(z, p) -> np.ndarray:
    z, p = np.asarray(z), np.asarray(p)
    k = np.asarray(1, dtype=np.result_type(np.real(z), np.real(p), 1))
    if np.issubdtype(k.dtype, np.integer):
        k = k.astype(np.float64)
    b = np.multiply(np.atleast_1d(k), _poly(z))
    a = np.atleast_1d(_poly(p))
    sos = np.zeros(6)
    sos[3 - len(b):3] = b
    sos[6 - len(a):6] = a
    return sos


def _sosfilt_zi(sos: np.ndarray) -> np.ndarray:
    zi = np.empty((sos.shape[0], 2))
    scale = 1.0
    for section in range(sos.shape[0]):
        b, a = sos[section, :3], sos[section, 3:]
        if a[0] != 1.0:
            b, a = b / a[0], a / a[0]
        companion = np.zeros((2, 2))
        companion[0, :] = -a[1:] / (1.0 * a[0:1])
        companion[1, 0] = 1
        zi[section, ...] = scale * np.linalg.solve(np.eye(2) - companion.T, b[1:] - a[1:] * b[0])
        scale *= np.sum(b) / np.sum(a)
    return zi


def _sosfilt(sos: np.ndarray, x: np.ndarray, zi: np.ndarray) -> np.ndarray:
    """Direct form II transposed, section by section, sample by sample (the order of scipy's loop)."""
    sections = [tuple(float(v) for v in row) for row in sos]
    state = [[float(v) for v in row] for row in zi]
    y = x.tolist()
    for n, x_n in enumerate(y):
        for (b0, b1, b2, _, a1, a2), z in zip(sections, state):
            x_cur = b0 * x_n + z[0]
            z[0] = b1 * x_n - a1 * x_cur + z[1]
            z[1] = b2 * x_n - a2 * x_cur
            x_n = x_cur
        y[n] = x_n
    return np.asarray(y)


#: Samples from which :func:`sosfiltfilt` runs scipy's compiled filter loop instead of the Python one.
_COMPILED_FROM = 50_000


def sosfiltfilt(sos: np.ndarray, x: np.ndarray, padlen: int, *, compiled: bool | None = None) -> np.ndarray:
    """Forward-backward filtering with odd extension of ``padlen`` samples (scipy.signal.sosfiltfilt).

    ``compiled``: run scipy's compiled loop (True) or the Python one (False); None picks scipy's for a
    long signal or once scipy.signal is loaded. Both give the same bits.
    """
    x = np.asarray(x, dtype=np.float64)
    if x.shape[0] <= padlen:
        raise ValueError(f"The length of the input vector x must be greater than padlen, which is {padlen}.")
    if padlen > 0:
        ext = np.concatenate((2 * x[0:1] - x[padlen:0:-1], x, 2 * x[-1:] - x[-2:-(padlen + 2):-1]))
    else:
        ext = x
    zi = _sosfilt_zi(sos)
    run = _sosfilt
    if compiled is None:
        compiled = ext.size > _COMPILED_FROM or "scipy.signal" in sys.modules
    if compiled:
        # scipy's compiled loop gives the same bits (tests/test_signals.py); importing scipy.signal costs ~0.6 s,
        # which the Python loop (~4 us per sample and pass) exceeds from ~70 000 samples, or once it is loaded.
        from scipy.signal import sosfilt

        def run(sos, x, zi):
            return sosfilt(sos, x, zi=zi)[0]
    y = run(sos, ext, zi * ext[0])
    y = run(sos, y[::-1], zi * y[-1])[::-1]
    return y[padlen:-padlen] if padlen > 0 else y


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
