"""Figs 4.1 and 4.2: each method's profile as computed, a failed method faint and labelled, the truth when known."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from conftest import legend_labels, line_by_label

from humanjoint import status as st
from humanjoint.figures import ch4


def _profile(status: str, offset: float, n: int = 100):
    t = np.arange(n) * 0.02
    frame = pd.DataFrame({"t": t, "k": 2.0 + offset + np.sin(t), "B": 0.3, "theta_model": 0.1 * np.sin(t) + offset,
                          "theta_data": 0.1 * np.sin(t)})
    return frame, {"subject": "F1", "trial": 1, "method": "x", "status": status, "sse": 1e-3, "synthetic": True}


@pytest.mark.parametrize("status", [st.NOT_CONVERGED, st.DIVERGED, st.FAILED])
def test_a_failed_method_is_drawn_faint_and_labelled(status):
    profiles = {"interval": _profile(st.OK, 0.0), "full": _profile(status, 0.5)}
    ax = ch4.fig4_1(profiles).axes[0]
    assert any(f"[{status}]" in label for label in legend_labels(ax))
    failed = line_by_label(ax, f"[{status}]")
    assert failed.get_alpha() == 0.6 and failed.get_linestyle() == ":"
    np.testing.assert_allclose(failed.get_ydata(), profiles["full"][0].k)
    ax = ch4.fig4_2(profiles).axes[0]
    labels = legend_labels(ax)
    assert any(f"[{status}: no SSE]" in label for label in labels), labels
    assert sum("SSE" in label and "no SSE" not in label for label in labels) == 1  # only the ok one is scored
    data = np.degrees(profiles["interval"][0].theta_data)
    np.testing.assert_allclose(line_by_label(ax, "synthetic data").get_ydata(), data)
    low, high = ax.get_ylim()
    assert low < data.min() and high > data.max() and high - low < 2 * np.ptp(data) + 2


def test_fig4_1_draws_the_truth_and_shades_where_k_is_not_identifiable():
    profiles = {"full": _profile(st.OK, 0.0)}
    frame = profiles["full"][0]
    truth = pd.DataFrame({"t": frame.t, "k": 2.5 + np.sin(frame.t)})
    ax = ch4.fig4_1(profiles, truth, min_abs_theta=0.05).axes[0]
    np.testing.assert_allclose(line_by_label(ax, "true k(t)").get_ydata(), truth.k)
    np.testing.assert_allclose(line_by_label(ax, "whole trial").get_ydata(), frame.k)
    assert any("not identifiable" in label for label in legend_labels(ax))
