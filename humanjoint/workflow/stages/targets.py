"""Stage ``recovery_targets``: every synthetic trial's profile of both paradigms against the recovery targets."""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence

import pandas as pd

from ...io.trials import read_table
from ...laws.tables import markdown
from ...profiles.targets import Targets, target_counts, target_row, target_table
from ..atomic import write_csv, write_text
from ..truth import truth_trial


def write_recovery_targets(profiles: Mapping[str, Sequence], truth_dirs: Mapping, targets: Targets, out_csv, out_md,
                           log: logging.Logger | None = None) -> pd.DataFrame:
    """Rule ``recovery_targets``: ``tables/recovery_targets.csv`` and ``.md``.

    ``profiles`` maps a paradigm's task (``disturbance``, ``position``) to its
    synthetic trials' profile files of ``targets.method``; ``truth_dirs`` a
    subject to the folder holding its ground truth. Each row is
    :func:`humanjoint.profiles.targets.target_row`, the one definition for both.
    """
    log = log or logging.getLogger(__name__)
    rows = []
    for paradigm, files in profiles.items():
        for path in files:
            profile, meta = read_table(path)
            if meta.get("method") != targets.method:
                raise ValueError(f"{path}: a {meta.get('method')} profile; the recovery targets score "
                                 f"{targets.method} profiles (profiles.recovery_targets.method)")
            truth = truth_trial(truth_dirs[meta["subject"]], paradigm, meta["trial"])
            rows.append(target_row(paradigm, profile, meta, truth, targets))
    table = target_table(rows)
    write_csv(table, out_csv)
    lo, hi = targets.coverage
    shown = table.drop(columns=["method"]).round({"corr": 3, "rms_over_sd": 3, "coverage": 3})
    notes = [f"The {targets.method} profile of every synthetic trial against its written k(t), on every analysis "
             f"sample after the first {targets.skip_s:g} s, the same for both paradigms (humanjoint/profiles/"
             "targets.py).",
             f"Targets: corr >= {targets.corr_min:g}; rms_over_sd (RMS error / SD of the true k) <= "
             f"{targets.rms_over_sd_max:g}; coverage (share of samples whose true k lies in the 95 % band) in "
             f"[{lo:g}, {hi:g}]. NaN: not computed (a failed fit, no band), and not met."]
    text = markdown(shown, "Recovery targets: synthetic subjects, both paradigms", notes) + "\n\n" + \
        markdown(target_counts(table), "Recovery targets met, per paradigm", ())
    write_text(text + "\n", out_md)
    for row in table.itertuples():
        log.info("%s %s trial %02d: corr %.3f, rms/sd %.3f, coverage %.3f -> %s", row.paradigm, row.subject,
                 row.trial, row.corr, row.rms_over_sd, row.coverage, "all met" if row.all_met else "not all met")
    return table
