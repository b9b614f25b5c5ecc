"""Stage ``synth``: a synthetic subject's raw trials and, beside them, its ground truth (read by no fitting stage)."""

from __future__ import annotations

from pathlib import Path

from ...synth import TASKS, SyntheticSubject, SynthSettings, generate_trial, truth_on_grid, truth_record
from ..atomic import write_csv, write_json, write_parquet


def write_trial(subject: SyntheticSubject, task: str, trial: int, settings: SynthSettings,
                raw_path, truth_path, analysis_dt: float = 0.02) -> None:
    """One raw trial (the CSV format of docs/data-formats.md) and its ground truth on the analysis grid."""
    raw, truth = generate_trial(subject, task, trial, settings)
    write_csv(raw, Path(raw_path))
    write_parquet(truth_on_grid(truth, analysis_dt), Path(truth_path))


def write_subject(subject: SyntheticSubject, settings: SynthSettings, out_dir, analysis_dt: float = 0.02) -> None:
    """Rule ``synth_subject``: every raw trial of a subject and its ground truth under ``out_dir``.

    Layout: ``raw/{task}/trial{NN}.csv`` and, beside it, ``truth/subject.json``
    and ``truth/{task}/trial{NN}.parquet``.
    """
    out_dir = Path(out_dir)
    for task in TASKS:
        for trial in range(1, subject.trials[task] + 1):
            write_trial(subject, task, trial, settings, out_dir / "raw" / task / f"trial{trial:02d}.csv",
                        out_dir / "truth" / task / f"trial{trial:02d}.parquet", analysis_dt)
    write_json(truth_record(subject, settings), out_dir / "truth" / "subject.json")
