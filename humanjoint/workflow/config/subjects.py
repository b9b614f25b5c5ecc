"""Subjects and their trials: where a subject's raw files are, which trials it has, how each is read
(docs/data-formats.md, "Adding a subject").

Trial files are discovered under ``raw_dir`` as ``{task}/trialNN.<suffix>``
for the suffixes the raw readers declare (:data:`humanjoint.io.raw.READERS`);
nothing here lists a file type.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from pathlib import Path

from ...errors import ConfigError
from ...io.raw.readers import READERS
from ...nmm import NMMParams
from ...tasks import TASKS
from ..fetch import sha256_of

__all__ = ["REFERENCE_BODY", "SYNTHETIC_ROOT", "TrialRef", "all_trials", "is_synthetic", "raw_dir", "raw_options",
           "raw_trial_path", "subject_nmm", "subject_trials", "with_clones"]

#: Where the workflow writes a synthetic subject's raw files (relative to the repo).
SYNTHETIC_ROOT = "results/synthetic"


@dataclass(frozen=True)
class TrialRef:
    subject: str
    task: str
    trial: int

    @property
    def nn(self) -> str:
        return f"{self.trial:02d}"


def is_synthetic(entry: dict) -> bool:
    return "synthetic" in entry


def raw_dir(name: str, entry: dict) -> Path:
    """Directory holding ``{task}/trial{NN}.<suffix>`` for a subject (suffixes of the raw readers)."""
    if "raw_dir" in entry:
        return Path(entry["raw_dir"])
    if is_synthetic(entry):
        return Path(SYNTHETIC_ROOT) / name / "raw"
    raise ConfigError(f"subjects.{name}: needs raw_dir (real data) or synthetic (a ground truth)")


#: The body the NMM defaults describe (docs/model.md): a subject with position trials only, which needs
#: neither height nor mass (its inertia is estimated), gets an unused NMM of this size.
REFERENCE_BODY = {"height_m": 1.75, "mass_kg": 75.0}


def subject_nmm(entry: dict, name: str = "subject") -> NMMParams:
    """The NMM the fitting stages start from: docs/model.md defaults at the subject's size.

    Reads only ``height_m`` and ``mass_kg`` (and an optional ``nmm`` mapping of
    constants known for a real subject), never the ``synthetic`` ground truth.
    A subject without them (only position trials, checked by :func:`check_config`)
    gets the reference body's.
    """
    values = {"height_m": entry.get("height_m", REFERENCE_BODY["height_m"]),
              "mass_kg": entry.get("mass_kg", REFERENCE_BODY["mass_kg"]), **entry.get("nmm", {})}
    try:
        return NMMParams.from_mapping(values, source=f"subjects.{name}")
    except ValueError as exc:
        raise ConfigError(str(exc)) from None


def subject_trials(name: str, entry: dict) -> dict[str, list[int]]:
    """Trial numbers per task: from the ground truth for a synthetic subject, else
    from the files found under ``raw_dir`` (docs/data-formats.md, "Adding a subject")."""
    if is_synthetic(entry) and "raw_dir" not in entry:
        counts = entry["synthetic"].get("trials", {})
        return {task: list(range(1, int(counts.get(task, 0)) + 1)) for task in TASKS}
    root = raw_dir(name, entry)
    recordings = entry.get("recordings") or {}
    fetched = bool(recordings) and all(spec.get("url") for spec in recordings.values())
    if not root.is_dir() and not fetched:  # a fetched file's folder is made by rule fetch_raw
        raise ConfigError(f"subjects.{name}.raw_dir: {root} is not a directory")
    if root.is_dir():
        _check_raw_layout(name, root)
    found: dict[str, list[int]] = {}
    for task, spec in recordings.items():
        path = root / spec["file"]
        if path.is_file() and spec.get("sha256") and sha256_of(path) != spec["sha256"].lower():
            raise ConfigError(f"subjects.{name}.recordings.{task}.sha256: {path} is not the file pinned (its sha256 "
                              f"is {sha256_of(path)}); remove it{' to fetch it again' if spec.get('url') else ''}")
        if not path.is_file() and not spec.get("url"):
            raise ConfigError(f"subjects.{name}.recordings.{task}.file: {path} is not a file")
        if READERS.for_suffix(path.suffix, records=True) is None:
            raise ConfigError(f"subjects.{name}.recordings.{task}.file: {path.name} is not a "
                              f"{READERS.listed(records=True)} file; nldat objects are read from MATLAB files")
    for task in TASKS:
        if task in recordings:
            found[task] = list(range(1, len(recordings[task]["objects"]) + 1))
            continue
        numbers: dict[int, Path] = {}
        task_dir = root / task
        trial_file = READERS.trial_file()
        for path in sorted(task_dir.iterdir()) if task_dir.is_dir() else []:
            m = trial_file.match(path.name)
            if not m:
                continue
            n = int(m.group(1))
            if n == 0:
                raise ConfigError(f"subjects.{name}.raw_dir: {task}/{path.name}: trial numbers start at 01")
            if n in numbers:
                raise ConfigError(
                    f"subjects.{name}.raw_dir: both {numbers[n].name} and {path.name} in {task_dir}; keep one"
                )
            numbers[n] = path
        found[task] = sorted(numbers)
    if not any(found.values()):
        raise ConfigError(f"subjects.{name}.raw_dir: no trial files ({{task}}/trialNN{READERS.listed()}) under {root}")
    return found


def raw_trial_path(name: str, entry: dict, task: str, trial: int) -> Path:
    """Path of one raw trial file; a synthetic subject's, before it is written, in the default reader's format."""
    root = raw_dir(name, entry)
    if is_synthetic(entry) and "raw_dir" not in entry:
        # the generator writes the default reader's format (CSV), so the path is known before the file exists
        return root / task / f"trial{trial:02d}{READERS.suffixes_of(READERS.default())[0]}"
    if task in (entry.get("recordings") or {}):
        return root / entry["recordings"][task]["file"]
    path = READERS.trial_path(root / task, trial)
    if path is not None:
        return path
    raise ConfigError(f"subjects.{name}: no {task} trial {trial:02d} under {root}")


def raw_options(entry: dict, task: str, trial: int) -> dict:
    """How one raw trial is read: the subject's ``channels``, the trial's nldat object (``recordings``), ``torque_sign``,
    and the rate of a file without a time vector (``trial_rate_hz`` of the trial, else ``rate_hz``; position trials)."""
    spec = (entry.get("recordings") or {}).get(task)
    options = {"channels": dict(entry.get("channels") or {}),
               "record": spec["objects"][int(trial) - 1] if spec else None,
               "torque_sign": int(entry.get("torque_sign", 1))}
    if task == "position":
        per_trial = {int(k): v for k, v in (entry.get("trial_rate_hz") or {}).items()}
        rate = per_trial.get(int(trial), entry.get("rate_hz"))
        if rate is not None:
            options["rate_hz"] = float(rate)
    return options


def all_trials(config: dict) -> list[TrialRef]:
    refs = []
    for name, entry in config.get("subjects", {}).items():
        for task, numbers in subject_trials(name, entry).items():
            refs += [TrialRef(name, task, n) for n in numbers]
    return refs


def with_clones(config: dict) -> dict:
    """The ``subjects`` mapping with the virtual subjects of ``cohort`` added.

    ``cohort: {clones: N, template: NAME, prefix: P}`` adds N synthetic
    subjects named ``P01``, ``P02``, ... (two digits at least), each a copy of
    the synthetic subject NAME: same anthropometrics, ground truth and trial
    counts. Their raw trials still differ from the template's and from each
    other, because every (subject, task, trial) draws its own random stream
    from the master seed and the subject's name (``synth.cohort.trial_rng``):
    new multisine phases, noise and transients. With ``clones: 0`` (the
    default) the mapping is returned unchanged. Used to grow the cohort for
    cost measurements (``humanjoint benchmark cohort``).
    """
    subjects = dict(config.get("subjects") or {})
    cohort = config.get("cohort") or {}
    count = int(cohort.get("clones", 0))
    if count <= 0:
        return subjects
    template = cohort.get("template", "S1")
    prefix = cohort.get("prefix", "V")
    if template not in subjects:
        raise ConfigError(f"cohort.template: {template!r} is not a subject; name one under subjects:")
    entry = subjects[template]
    if not is_synthetic(entry) or "raw_dir" in entry:
        raise ConfigError(f"cohort.template: {template} is not a synthetic subject; clones copy a ground truth")
    width = max(2, len(str(count)))
    for i in range(1, count + 1):
        name = f"{prefix}{i:0{width}d}"
        if name in subjects:
            raise ConfigError(f"cohort: clone {name} has the name of a subject under subjects:; set cohort.prefix")
        subjects[name] = copy.deepcopy(entry)
    return subjects


def _check_raw_layout(name: str, root: Path) -> None:
    """Trial files a user meant as trials but that the contract's layout would silently skip."""
    trial_like, trial_file = READERS.trial_like(), READERS.trial_file()
    for folder in sorted(p for p in root.iterdir() if p.is_dir() and p.name not in TASKS):
        if any(trial_like.match(f.name) for f in folder.iterdir()):
            raise ConfigError(f"subjects.{name}.raw_dir: folder {folder.name}/ holds trial files but is not a task; "
                              f"allowed task folders: {', '.join(TASKS)}")
    for task in TASKS:
        task_dir = root / task
        for path in sorted(task_dir.iterdir()) if task_dir.is_dir() else []:
            if trial_like.match(path.name) and not trial_file.match(path.name):
                raise ConfigError(f"subjects.{name}.raw_dir: {task}/{path.name} is not named "
                                  f"{READERS.listed(prefix='trialNN')} (NN two digits from 01); rename it")
