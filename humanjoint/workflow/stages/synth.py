"""Stage ``synth``: a synthetic subject's raw trials and, beside them, its ground truth (read by no fitting stage)."""

from __future__ import annotations

from pathlib import Path

from ...synth import TASKS, SyntheticSubject, SynthSettings, generate_trial, truth_on_grid, truth_record
from ...tasks import NMM_TASKS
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
        for trial in range(1, subject.trials.get(task, 0) + 1):
            write_trial(subject, task, trial, settings, out_dir / "raw" / task / f"trial{trial:02d}.csv",
                        out_dir / "truth" / task / f"trial{trial:02d}.parquet", analysis_dt)
    write_json(truth_record(subject, settings), out_dir / "truth" / "subject.json")


def write_position_subject(name: str, truth, trials: int, seed: int, out_dir, analysis_dt: float = 0.005) -> list:
    """A synthetic subject's position trials: ``raw/position/trial{NN}.csv``, ``truth/position/trial{NN}.parquet``
    on the position grid, ``truth/subject.json``; returns each trial's own constants (T0, angle order)."""
    from ...synth.position import generate_position_trial, position_truth_on_grid

    out_dir = Path(out_dir)
    constants = []
    for trial in range(1, trials + 1):
        raw, ground, own = generate_position_trial(name, truth, trial, seed)
        write_csv(raw, out_dir / "raw" / "position" / f"trial{trial:02d}.csv")
        write_parquet(position_truth_on_grid(ground, analysis_dt), out_dir / "truth" / "position" / f"trial{trial:02d}.parquet")
        constants.append(own)
    return constants


def write_synthetic(name: str, entry: dict, settings: dict, out_dir, analysis_dt: float = 0.02,
                    position_dt: float = 0.005) -> dict:
    """Rule ``synth_subject``: a synthetic subject's trials of every task it has, and its ground truth.

    The thesis's tasks come from its NMM ground truth (:func:`write_subject`),
    position trials from its position ground truth (``synthetic.position``).
    """
    from ...synth.position import PositionTruth, position_truth_record

    truth = entry["synthetic"]
    counts = {task: int(truth.get("trials", {}).get(task, 0)) for task in TASKS}
    rig = SynthSettings.from_config(settings)
    if any(counts[task] for task in NMM_TASKS):
        write_subject(SyntheticSubject.from_config(name, entry), rig, out_dir, analysis_dt=analysis_dt)
    if counts.get("position"):
        position = PositionTruth.from_config(truth["position"])
        constants = write_position_subject(name, position, counts["position"], rig.seed, out_dir, position_dt)
        if not any(counts[task] for task in NMM_TASKS):
            write_json(position_truth_record(name, position, counts["position"], constants, rig.seed),
                       Path(out_dir) / "truth" / "subject.json")
    return counts
