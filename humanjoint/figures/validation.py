"""Figures of the validation stage (thesis Sections 5.4 and 7.1): not in the thesis, which had no data for them."""

from __future__ import annotations

import numpy as np
import pandas as pd

from .base import mark_synthetic, new_figure


def fig_cross_subject(table: pd.DataFrame, synthetic: bool):
    """Improvement over constant stiffness per model, subject and strategy (one point per held-out trial).

    ``table`` is ``results/validation/cross_subject.csv``.
    """
    fig, ax = new_figure(8.2, 4.2)
    groups = list(table.groupby(["model", "subject"]))
    strategies = list(dict.fromkeys(table.strategy))
    width = 0.8 / max(len(strategies), 1)
    colors = {"as_is": "tab:gray", "refit_constants": "tab:blue", "refit_law": "tab:red", "constants_only": "tab:green"}
    values_all = table.improvement.to_numpy(dtype=float)
    low = max(-1.5, np.nanmin(values_all, initial=0.0) - 0.1)
    for g, (_, frame) in enumerate(groups):
        for s, strategy in enumerate(strategies):
            values = frame[frame.strategy == strategy].improvement.to_numpy(dtype=float)
            x = g + (s - (len(strategies) - 1) / 2) * width
            ok = np.isfinite(values)
            color = colors.get(strategy, "k")
            inside = ok & (values >= low)
            ax.scatter(np.full(inside.sum(), x), values[inside], s=10, color=color,
                       label=strategy if g == 0 else None)
            below = ok & (values < low)
            if below.any():  # off the axis: a marker on its edge and the median written
                ax.scatter([x], [low + 0.03], marker="v", s=25, color=color)
                ax.annotate(f"{below.sum()} below\nmedian {np.median(values[ok]):.2f}", (x, low + 0.08),
                            ha="center", fontsize=5.5, color=color)
            if ok.any() and np.median(values[ok]) >= low:
                ax.plot([x - width / 2.5, x + width / 2.5], [np.median(values[ok])] * 2, color="k", lw=1.5)
            failed = (~ok).sum()
            if failed:
                ax.annotate(f"{failed} failed", (x, 1.0), ha="center", fontsize=5.5, color="tab:red")
    if not len(table):
        ax.text(0.5, 0.5, "no disturbance trial outside the models' training sets", ha="center",
                transform=ax.transAxes)
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xticks(range(len(groups)), [f"{m}\non {s}" for (m, s), _ in groups], fontsize=7)
    ax.set_ylabel("improvement 1 − SSE_law / SSE_const")
    ax.set_ylim(low, 1.05)
    ax.set_title("Laws on trials they were not fitted on (bars: medians)")
    if len(table):
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    mark_synthetic(fig, synthetic)
    return fig


def fig_mixed_effects(table: pd.DataFrame, synthetic: bool):
    """Each term's coefficient per subject (±2 SE) from the mixed model, with the hidden truth when known.

    ``table`` is ``results/validation/mixed_effects.csv``.
    """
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
    labels = [f"{t}\n{v}" for t, v in zip(terms, verdicts)]
    if "true_verdict" in table:  # the ground truth's verdict where it differs
        truth = table.groupby("term").true_verdict.first().loc[terms]
        labels = [f"{lab}\n(truth: {tv})" if tv != v else lab for lab, v, tv in zip(labels, verdicts, truth)]
    ax.set_xticks(range(len(terms)), labels, fontsize=6)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_ylabel("coefficient / largest |coefficient| of the term")
    ax.set_title("General or subject-specific: each term's coefficient per subject")
    ax.legend(fontsize=7)
    mark_synthetic(fig, synthetic)
    return fig
