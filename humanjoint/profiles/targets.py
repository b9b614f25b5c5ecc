"""Recovery targets: one definition of how well a profile recovers a synthetic subject's k(t), for every paradigm.

A disturbance-rejection trial (the NMM, thesis Chapter 4) and an
imposed-position trial (docs/methods/position.md) are scored alike: the
profile of one method (``full`` by default) against the written true k(t) on
*every* analysis sample after the first ``skip_s`` seconds -- no paradigm's
own notion of where k matters -- by three numbers, each computed by
:func:`humanjoint.profiles.report.recovery` (the one definition of each
metric):

* ``corr``: Pearson correlation of k and the true k,
* ``rms_over_sd``: RMS error over the standard deviation of the true k
  (``recovery``'s ``rmse_rel``; 0 is perfect, 1 is no better than a
  constant at the true mean),
* ``coverage``: the share of samples whose true k lies in the profile's
  95 % band (a calibrated band holds about 95 %).

A target is met when ``corr >= corr_min``, ``rms_over_sd <= rms_over_sd_max``
and ``coverage`` lies in ``[coverage_lo, coverage_hi]`` (config
``profiles.recovery_targets``; docs/methods/recovery.md says why these
bounds). A score that cannot be computed (a failed fit, no band, a constant
truth) is NaN and meets no target.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .report import recovery

#: Columns of ``results/tables/recovery_targets.csv``, in order.
TARGET_COLUMNS = ("paradigm", "subject", "trial", "method", "status", "n", "corr", "rms_over_sd", "coverage",
                  "corr_met", "rms_met", "coverage_met", "all_met")


@dataclass(frozen=True)
class Targets:
    """The bounds a recovery must meet (config ``profiles.recovery_targets``); scores are dimensionless."""

    method: str = "full"
    corr_min: float = 0.95
    rms_over_sd_max: float = 0.25
    coverage: tuple[float, float] = (0.90, 0.98)
    skip_s: float = 1.0

    def __post_init__(self) -> None:
        lo, hi = self.coverage
        if not (0.0 <= lo <= hi <= 1.0):
            raise ValueError(f"profiles.recovery_targets.coverage must be [lo, hi] with 0 <= lo <= hi <= 1, "
                             f"got {list(self.coverage)}")
        if self.skip_s < 0:
            raise ValueError(f"recovery targets: skip_s must be >= 0 s, got {self.skip_s}")

    @classmethod
    def from_config(cls, entry: Mapping | None, skip_s: float = 1.0) -> Targets:
        entry = dict(entry or {})
        if "coverage" in entry:
            entry["coverage"] = tuple(float(v) for v in entry["coverage"])
        return cls(**entry, skip_s=float(skip_s))

    def judge(self, corr: float, rms_over_sd: float, coverage: float) -> dict:
        """Whether each score meets its target (False for NaN) and all three do."""
        lo, hi = self.coverage
        met = {"corr_met": bool(np.isfinite(corr) and corr >= self.corr_min),
               "rms_met": bool(np.isfinite(rms_over_sd) and rms_over_sd <= self.rms_over_sd_max),
               "coverage_met": bool(np.isfinite(coverage) and lo <= coverage <= hi)}
        return {**met, "all_met": all(met.values())}


def target_row(paradigm: str, profile: pd.DataFrame, meta: Mapping, truth: pd.DataFrame, targets: Targets) -> dict:
    """One profile scored against its truth (``truth.k`` on the profile's grid) and judged: :data:`TARGET_COLUMNS`.

    ``paradigm`` is the trial's task (``disturbance``, ``position``); every
    sample after ``targets.skip_s`` [s] counts, whatever the paradigm.
    """
    if "k" not in truth:
        raise ValueError(f"{meta.get('subject')} {paradigm} trial {meta.get('trial')}: the ground truth has no "
                         f"column k (columns: {', '.join(map(str, truth.columns))})")
    scores = recovery(profile, dict(meta), truth, 0.0, targets.skip_s, column="k")
    row = {"paradigm": paradigm, "subject": meta.get("subject"), "trial": int(meta.get("trial")),
           "method": meta.get("method"), "status": meta.get("status"), "n": scores["n_identifiable"],
           "corr": scores["corr"], "rms_over_sd": scores["rmse_rel"], "coverage": scores["coverage"]}
    return {**row, **targets.judge(row["corr"], row["rms_over_sd"], row["coverage"])}


def target_table(rows: list[dict]) -> pd.DataFrame:
    """The rows as a table of :data:`TARGET_COLUMNS`, by paradigm, subject and trial."""
    table = pd.DataFrame(rows, columns=list(TARGET_COLUMNS))
    return table.sort_values(["paradigm", "subject", "trial"], kind="stable").reset_index(drop=True)


def target_counts(table: pd.DataFrame) -> pd.DataFrame:
    """Per paradigm: trials, and how many meet each target and all three."""
    return table.groupby("paradigm").agg(
        trials=("trial", "size"), corr_met=("corr_met", "sum"), rms_met=("rms_met", "sum"),
        coverage_met=("coverage_met", "sum"), all_met=("all_met", "sum")).reset_index()
