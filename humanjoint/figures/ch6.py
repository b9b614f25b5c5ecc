"""Chapter 6 figures: the simulated motor bench with constant and predictive stiffness (Figs 6.4, 6.5)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from .base import COLORS, new_figure

CASES = {"constant": ("constant stiffness k = {k:g} N m/rad", COLORS["nmm"], "-"),
         "law": ("predictive stiffness, bench (updated every 0.1 ms)", COLORS["law"], "-"),
         "law_nmm_dt": ("predictive stiffness as the NMM runs it (20 ms)", COLORS["other"], "--")}


def _simulated_bench(fig) -> None:
    fig.text(0.995, 0.005, "SIMULATED BENCH (replaces the dSPACE rig of Chapter 6)", ha="right", va="bottom",
             fontsize=7, color="0.4")


def fig6_4(frame: pd.DataFrame, constant_k: float = 1.2, law_name: str = "combined"):
    """~20 degree step of the simulated bench (thesis Fig. 6.4); ``frame`` is ``results/bench/step.csv``."""
    fig, ax = new_figure(6.4, 4.0)
    ax.plot(frame.t, np.degrees(frame.theta_ref), color="0.5", lw=1.0, ls=":", label="set-point")
    for case, (label, color, style) in CASES.items():
        ax.plot(frame.t, np.degrees(frame[f"theta_{case}"]), color=color, ls=style, lw=1.2,
                label=label.format(k=constant_k))
    ax.set_xlabel("time [s]")
    ax.set_ylabel("arm angle θ [deg]")
    ax.set_title(f"Simulated motor bench: step with constant and '{law_name}' stiffness")
    ax.legend(fontsize=7, loc="lower right")
    _simulated_bench(fig)
    return fig


def fig6_5(frame: pd.DataFrame, constant_k: float = 1.2, law_name: str = "combined"):
    """Rubber-band disturbance at 0.2 rad/s: theta minus the set-point (thesis Fig. 6.5); ``results/bench/rotation.csv``."""
    fig, ax = new_figure(6.8, 4.0)
    for case, (label, color, style) in CASES.items():
        ax.plot(frame.t, frame[f"theta_{case}"] - frame.theta_ref, color=color, ls=style, lw=1.2,
                label=label.format(k=constant_k))
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("θ − set-point [rad]")
    ax.set_title(f"Simulated bench, D(t) = −0.4 cos(4πt/30 + 1) N m, '{law_name}' law")
    ax.legend(fontsize=7, loc="upper right")
    _simulated_bench(fig)
    return fig
