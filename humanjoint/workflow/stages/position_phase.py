"""The stage of movement cycles: the phase model of every position trial that declares a cycle (docs/methods/position.md, "Movement cycles")."""

from __future__ import annotations

import logging
from collections.abc import Sequence

import numpy as np
import pandas as pd

from ...io.trial import Trial
from ...io.trials import read_table, read_trial
from ...paradigms.impedance.cycles import fold, phase_model
from ..atomic import write_csv, write_figure

#: Columns of ``results/tables/position_phase.csv``.
PHASE_TABLE_COLUMNS = ("subject", "trial", "cycle_source", "cycle_s", "cycle_sd_s", "n_cycles", "vaf_const",
                       "vaf_phase", "k_min", "k_max", "k_full_r", "k_full_rmse")
#: Columns the phase CSV gains from the whole-trial ``full`` k(t) folded over the cycle.
FOLDED_COLUMNS = ("k_full", "k_full_sd")


def cycle_spec(cycles, meta: dict, trial_file: str) -> tuple[float | None, list | None, str]:
    """``(cycle_s, bounds_s, source)`` of one trial from its configured cycle: a period [s], ``"file"`` (the
    boundaries the trial file marked, kept in the analysis trial's metadata) or a list of boundaries [s]."""
    if isinstance(cycles, str):
        if cycles != "file":
            raise ValueError(f"{trial_file}: cycle {cycles!r} is neither a period [s], a list of boundaries nor 'file'")
        bounds = meta.get("cycle_bounds_s")
        if not bounds:
            raise ValueError(f"{trial_file}: the configuration takes this trial's cycles from its file (cycle_s: "
                             "file), but the raw file marked none: give it a cycle_start column (1 at each cycle's "
                             "first sample), store it as samples x cycles matrices with rate_hz, or give cycle_s")
        return None, list(bounds), str(meta.get("cycle_source", "file"))
    if isinstance(cycles, (list, tuple)):
        return None, [float(b) for b in cycles], "config"
    return float(cycles), None, "cycle_s"


def folded_k(profile_file: str, n_grid: int, cycle_s, bounds_s) -> np.ndarray:
    """The ``full`` profile's k(t) of one trial over the cycle phase: (n_cycles, n_grid) [N m/rad]."""
    frame, _ = read_table(profile_file)
    return fold(frame["t"].to_numpy(), frame["k"].to_numpy(), n_grid, cycle_s=cycle_s, bounds_s=bounds_s)


def write_position_phase(subjects: Sequence[str], trials: Sequence[int], cycles: Sequence,
                         trial_files: Sequence[str], phase_files: Sequence[str], table_file: str,
                         log: logging.Logger, *, n_bases: int = 12, figure_files: Sequence[str] = (),
                         synthetic: Sequence[bool] = (), profile_files: Sequence[str] = ()) -> pd.DataFrame:
    """Fit the phase model of each (subject, trial, cycle) and write its phase CSV and one row of the table.

    The sequences are parallel: one entry per trial with a cycle, in the order of ``phase_files``;
    ``cycles`` holds each trial's cycle (a period [s], a list of boundaries [s] or ``"file"``,
    :func:`cycle_spec`); ``figure_files`` (optional) get each trial's
    :func:`~humanjoint.figures.cycles.phase_figure`; ``profile_files`` (optional) the trials' ``full``
    profiles, whose k(t) is folded over the cycle: its mean and spread over cycles join the phase CSV
    (:data:`FOLDED_COLUMNS`), its correlation and RMS difference with the phase model's k the table, and
    each cycle's k a faint line of the figure.
    """
    if not (len(subjects) == len(trials) == len(cycles) == len(trial_files) == len(phase_files)):
        raise ValueError("write_position_phase: subjects, trials, cycles, trial_files and phase_files differ in length")
    if profile_files and len(profile_files) != len(trial_files):
        raise ValueError("write_position_phase: profile_files must be one per trial (or none)")
    rows = []
    for j, (subject, number, cycle, trial_file, phase_file) in enumerate(
            zip(subjects, trials, cycles, trial_files, phase_files)):
        frame, meta = read_trial(trial_file)
        trial = Trial.from_frame(frame, meta)
        where = f"{trial_file} (subject {subject}, position trial {number}, cycle {cycle})"
        cycle_s, bounds_s, source = cycle_spec(cycle, meta, trial_file)
        try:
            model = phase_model(trial, cycle_s, n_bases=n_bases, bounds_s=bounds_s)
        except ValueError as err:
            raise ValueError(f"{where}: {err}") from None
        table = model.table.copy()
        k = table["k"].to_numpy()
        folded, r, rmse = None, np.nan, np.nan
        if profile_files:
            folded = folded_k(profile_files[j], len(table), cycle_s, bounds_s)
            if folded.shape[0] == 0:
                raise ValueError(f"{profile_files[j]}: the full profile holds no whole cycle of {where}")
            table["k_full"], table["k_full_sd"] = folded.mean(axis=0), folded.std(axis=0)
            mean = table["k_full"].to_numpy()
            # a flat curve has no correlation; NaN says so rather than a number from round-off
            r = float(np.corrcoef(mean, k)[0, 1]) if np.std(mean) > 0 and np.std(k) > 0 else np.nan
            rmse = float(np.sqrt(np.mean((mean - k) ** 2)))
        write_csv(table, phase_file)
        if figure_files:
            from ...figures.cycles import phase_figure

            write_figure(phase_figure(subject, int(number), table, model.K_const, model.n_cycles, model.cycle_s,
                                      bool(synthetic[j]) if synthetic else False, folded=folded), figure_files[j])
        rows.append({"subject": subject, "trial": int(number), "cycle_source": source, "cycle_s": model.cycle_s,
                     "cycle_sd_s": model.cycle_sd_s, "n_cycles": model.n_cycles, "vaf_const": model.vaf_const,
                     "vaf_phase": model.vaf_phase, "k_min": float(np.min(k)), "k_max": float(np.max(k)),
                     "k_full_r": r, "k_full_rmse": rmse})
        log.info("%s trial %02d: %d cycles of %.3g s (%s), VAF %.1f %% constant -> %.1f %% phase model, k %.3g..%.3g, "
                 "full k(t) folded: r %.3f", subject, number, model.n_cycles, model.cycle_s, source, model.vaf_const,
                 model.vaf_phase, k.min(), k.max(), r)
    table = pd.DataFrame(rows, columns=list(PHASE_TABLE_COLUMNS))
    write_csv(table, table_file)
    return table
