"""The project's zero-phase Butterworth equals scipy.signal's to the last bit (it exists to avoid importing it)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from humanjoint.signals import FilterSpec, butter_sos, lowpass, sosfiltfilt


@pytest.mark.parametrize("order", [1, 2, 3, 4, 5, 6, 8])
@pytest.mark.parametrize("cutoff, fs", [(10.0, 1000.0), (10.0, 50.0), (40.0, 1000.0), (3.3, 200.0), (45.0, 100.0)])
def test_design_is_scipys(order, cutoff, fs):
    np.testing.assert_array_equal(butter_sos(order, cutoff, fs), signal.butter(order, cutoff, fs=fs, output="sos"))


@pytest.mark.parametrize("compiled", [False, True])
@pytest.mark.parametrize("order, cutoff, fs, n", [(4, 10.0, 1000.0, 20000), (4, 10.0, 1000.0, 301), (2, 5.0, 100.0, 57),
                                                  (5, 40.0, 1000.0, 4000)])
def test_filtering_is_scipys(order, cutoff, fs, n, compiled):
    x = np.cumsum(np.random.default_rng(order + n).normal(size=n))
    sos = signal.butter(order, cutoff, fs=fs, output="sos")
    padlen = min(n - 1, int(3 * fs / cutoff))
    expected = signal.sosfiltfilt(sos, x, padlen=padlen, padtype="odd")
    np.testing.assert_array_equal(sosfiltfilt(sos, x, padlen, compiled=compiled), expected)
    np.testing.assert_array_equal(lowpass(x, fs, FilterSpec(cutoff, order)), expected)


def test_a_sine_in_the_pass_band_passes_and_one_above_is_stopped():
    t = np.arange(5000) / 1000.0
    slow, fast = np.sin(2 * np.pi * 1.0 * t), np.sin(2 * np.pi * 100.0 * t)
    y = lowpass(slow + fast, 1000.0, FilterSpec(10.0, 4))
    np.testing.assert_allclose(y[1000:-1000], slow[1000:-1000], atol=1e-7)  # 100 Hz: -160 dB of a 10 Hz 4th order, twice
