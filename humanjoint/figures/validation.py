"""Figures of the validation stage (thesis Sections 5.4 and 7.1): not in the thesis, which had no data for them."""

from __future__ import annotations

import numpy as np
import pandas as pd

from .base import mark_synthetic, new_figure, save


def fig_cross_subject(cross_csv, out_png, synthetic: bool) -> None:
    """Improvement over constant stiffness per model, subject and strategy (one point per held-out trial)."""
    table = pd.read_csv(cross_csv)
    fig, ax = new_figure(7.2, 4.2)
    groups = list(table.groupby(["model", "subject"]))
    strategies = list(dict.fromkeys(table.strategy))
    width = 0.8 / max(len(strategies), 1)
    colors = {"as_is": "tab:gray", "refit_constants": "tab:blue", "refit_law": "tab:red"}
    for g, (_, frame) in enumerate(groups):
        for s, strategy in enumerate(strategies):
            values = frame[frame.strategy == strategy].improvement.to_numpy()
            x = g + (s - (len(strategies) - 1) / 2) * width
            ok = np.isfinite(values)
            ax.scatter(np.full(ok.sum(), x), values[ok], s=10, color=colors.get(strategy, "k"),
                       label=strategy if g == 0 else None)
            if ok.any():
                ax.plot([x - width / 2.5, x + width / 2.5], [np.median(values[ok])] * 2, color="k", lw=1.5)
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xticks(range(len(groups)), [f"{m}\non {s}" for (m, s), _ in groups], fontsize=7)
    ax.set_ylabel("improvement 1 − SSE_law / SSE_const")
    ax.set_ylim(max(-1.5, np.nanmin(table.improvement.to_numpy(dtype=float), initial=0) - 0.1), 1.05)
    ax.set_title("Laws on trials they were not fitted on (bars: medians)")
    ax.legend(fontsize=7, loc="lower left")
    mark_synthetic(fig, synthetic)
    save(fig, out_png)


def fig_mixed_effects(mixed_csv, out_png, synthetic: bool) -> None:
    """Each term's coefficient per subject (±2 SE) from the mixed model, with the hidden truth when known."""
    table = pd.read_csv(mixed_csv)
    terms = list(dict.fromkeys(table.term))
    subjects = list(dict.fromkeys(table.subject))
    fig, ax = new_figure(7.2, 4.2)
    width = 0.8 / max(len(subjects), 1)
    for s, subject in enumerate(subjects):
        rows = table[table.subject == subject].set_index("term").loc[terms]
        scale = np.maximum(table.groupby("term").coefficient.apply(lambda c: np.abs(c).max()).loc[terms], 1e-12)
        x = np.arange(len(terms)) + (s - (len(subjects) - 1) / 2) * width
        ax.errorbar(x, rows.coefficient / scale, yerr=2 * rows.stderr / scale, fmt="o", ms=4, capsize=2,
                    label=f"{subject} (mixed model)")
        if "true_coefficient" in rows:
            ax.scatter(x, rows.true_coefficient / scale, marker="x", color="k", s=25,
                       label="hidden law" if s == 0 else None)
    verdicts = table.groupby("term").verdict.first().loc[terms]
    ax.set_xticks(range(len(terms)), [f"{t}\n{v}" for t, v in zip(terms, verdicts)], fontsize=6)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_ylabel("coefficient / largest |coefficient| of the term")
    ax.set_title("General or subject-specific: each term's coefficient per subject")
    ax.legend(fontsize=7)
    mark_synthetic(fig, synthetic)
    save(fig, out_png)
