"""Chapter 4 figures: the optimized stiffness profile and the NMM response with it (thesis Figs 4.1, 4.2)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import status as st
from .base import COLORS, data_label, mark_synthetic, new_figure

METHOD_STYLE = {"full": ("tab:blue", "-", "optimized, whole trial at once"),
                "interval": ("tab:orange", "--", "optimized, 1 s intervals (thesis)"),
                "interval_slsqp": ("tab:purple", ":", "optimized, SLSQP baseline")}


def _split(profiles: dict):
    return {m: frame for m, (frame, _) in profiles.items()}, {m: meta for m, (_, meta) in profiles.items()}


def fig4_1(profiles: dict, truth: pd.DataFrame | None = None, min_abs_theta: float = 0.05):
    """Optimized k(t) of one trial per method, with the true k(t) when the data are synthetic.

    Parameters
    ----------
    profiles : dict
        Method -> (profile table, its metadata), as :func:`humanjoint.io.trials.read_table` returns them.
    truth : DataFrame, optional
        The synthetic trial's ground truth on the analysis grid (``t k``).
    min_abs_theta : float
        Without a profile that has a band, samples where |theta| < this [rad]
        (k barely moves theta there, so it is not identifiable) are shaded.

    A profile with a pointwise band (``k_lo``, ``k_hi``) is drawn inside it, and
    the samples its band marks not identifiable (column ``identifiable``) are
    shaded instead of the fixed |theta| threshold.
    """
    frames, meta = _split(profiles)
    first = next(iter(meta.values()))
    synthetic = bool(first.get("synthetic"))
    fig, ax = new_figure(7.0, 4.2)
    banded = {m: f for m, f in frames.items() if "k_lo" in f and np.isfinite(f.k_lo.to_numpy()).all()
              and meta[m].get("status") == st.OK}
    any_frame = next(iter(banded.values()), next(iter(frames.values())))
    t = any_frame.t.to_numpy()
    if banded and "identifiable" in any_frame:
        hidden = ~any_frame.identifiable.to_numpy(dtype=bool)
        label = "band wider than the profile's spread: k not identifiable"
    else:
        hidden = np.abs(any_frame.theta_data.to_numpy()) < min_abs_theta
        label = f"|θ| < {np.degrees(min_abs_theta):.1f}°: k not identifiable"
    ax.fill_between(t, 0, 1, where=hidden, transform=ax.get_xaxis_transform(), color="0.92", step="mid",
                    label=label)
    for method, frame in banded.items():
        color = METHOD_STYLE.get(method, ("k",))[0]
        level = float(meta[method].get("noise", {}).get("level", 0.95))
        ax.fill_between(frame.t, frame.k_lo, frame.k_hi, color=color, alpha=0.18, lw=0, step="mid",
                        label=f"{100 * level:.0f} % band, {METHOD_STYLE.get(method, ('', '', method))[2]}")
    if truth is not None:
        n = min(len(truth), len(t))
        ax.plot(truth.t[:n], truth.k[:n], color=COLORS["truth"], lw=1.4, label="true k(t) (hidden law + transient)")
    for method, frame in frames.items():
        color, style, label = METHOD_STYLE.get(method, ("k", "-", method))
        status = meta[method].get("status")
        if status == st.OK:
            ax.plot(frame.t, frame.k, color=color, ls=style, lw=1.0, label=label)
        else:  # drawn faint and labelled: not a result
            ax.plot(frame.t, frame.k, color=color, ls=":", lw=0.8, alpha=0.6, label=f"{label} [{status}]")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("stiffness k [N m/rad]")
    ax.set_title(f"Optimized variable stiffness, subject {first['subject']}, trial {int(first['trial'])} "
                 f"({data_label(synthetic)})")
    ax.set_xlim(t[0], t[-1])
    ax.legend(fontsize=7, loc="upper right")
    mark_synthetic(fig, synthetic)
    return fig


def fig4_2(profiles: dict):
    """Measured angle and the NMM's with each optimized profile [deg] (thesis Fig. 4.2); ``profiles`` as Fig. 4.1."""
    frames, meta = _split(profiles)
    first = next(iter(meta.values()))
    synthetic = bool(first.get("synthetic"))
    fig, ax = new_figure(7.0, 4.0)
    any_frame = next(iter(frames.values()))
    ax.plot(any_frame.t, np.degrees(any_frame.theta_data), color=COLORS["data"], lw=1.6, label=data_label(synthetic))
    for method, frame in frames.items():
        color, style, label = METHOD_STYLE.get(method, ("k", "-", method))
        status = meta[method].get("status")
        if status == st.OK:
            sse = float(meta[method].get("sse", np.nan))
            ax.plot(frame.t, np.degrees(frame.theta_model), color=color, ls=style, lw=1.0,
                    label=f"NMM, {label} (SSE {sse:.2g} rad²)")
        else:  # drawn faint and labelled; its SSE is not a result
            ax.plot(frame.t, np.degrees(frame.theta_model), color=color, ls=":", lw=0.8, alpha=0.6,
                    label=f"NMM, {label} [{status}: no SSE]")
    # the data set the scale, so that a diverging model cannot squash them
    data_deg = np.degrees(any_frame.theta_data.to_numpy())
    span = max(float(np.ptp(data_deg)), 1.0)
    ax.set_ylim(data_deg.min() - 0.25 * span, data_deg.max() + 0.25 * span)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("elbow angle θ [deg]")
    ax.set_title(f"NMM response with optimized stiffness, subject {first['subject']}, trial {int(first['trial'])}")
    ax.legend(fontsize=7, loc="upper right")
    mark_synthetic(fig, synthetic)
    return fig
