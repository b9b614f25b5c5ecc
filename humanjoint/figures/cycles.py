"""The figure of a trial's movement cycles (docs/methods/position.md, "Movement cycles").

:func:`phase_figure` -- k, B and T0 over the cycle phase with their bootstrap
bands, the constant fit's K beside k(φ), and behind k(φ) the whole-trial
``full`` k(t) of every cycle laid over the phase (one faint line per cycle)
with its mean over cycles.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .base import COLORS, mark_synthetic


def phase_figure(subject: str, number: int, table: pd.DataFrame, K_const: float, n_cycles: int, cycle_s: float,
                 synthetic: bool, folded: np.ndarray | None = None):
    """k(φ) with its band and the constant K above; B(φ) and T0(φ) with their bands below.

    ``folded``: the ``full`` k(t) over the phase, shape (n_cycles, len(table)), drawn faint behind k(φ).
    """
    import matplotlib.pyplot as plt

    fig, (ax, axb, axt) = plt.subplots(3, 1, figsize=(7.0, 6.0), sharex=True, constrained_layout=True,
                                       gridspec_kw={"height_ratios": [3, 1, 1]})
    phase = table["phase"].to_numpy()
    if folded is not None and len(folded):
        # each cycle's own k(t), faint, so the spread the phase model averages over stays visible
        alpha = float(np.clip(3.0 / len(folded), 0.04, 0.4))
        for j, row in enumerate(folded):
            ax.plot(phase, row, color="0.35", lw=0.6, alpha=alpha, zorder=1,
                    label="full k(t), each cycle" if j == 0 else None)
        ax.plot(phase, folded.mean(axis=0), color="0.15", lw=1.0, ls=":", zorder=2,
                label="full k(t), mean over cycles")
    for axis, name, unit in ((ax, "k", "N m/rad"), (axb, "B", "N m s/rad"), (axt, "T0", "N m")):
        axis.fill_between(phase, table[f"{name}_lo"], table[f"{name}_hi"], color="tab:blue", alpha=0.25, lw=0,
                          label="95 % band over cycles")
        axis.plot(phase, table[name], color="tab:blue", lw=1.2, label=f"{name}(phase)")
        axis.set_ylabel(f"{name} [{unit}]")
    ax.axhline(K_const, color=COLORS["data"], ls="--", lw=1.0, label="constant fit K")
    ax.legend(fontsize=7, loc="best")
    axt.set_xlabel(f"cycle phase (mean cycle {cycle_s:.3g} s)")
    axt.set_xlim(0.0, 1.0)
    kind = "synthetic" if synthetic else "measured"
    ax.set_title(f"Stiffness over the movement cycle, {subject} trial {number:02d} ({n_cycles} cycles, {kind})")
    mark_synthetic(fig, synthetic)
    return fig
