"""Reading the workflow configuration: subjects, their trials, their NMM (docs/data-formats.md, "Adding a subject").

Kept free of Snakemake so that tests and command-line tools share it.
"""

from __future__ import annotations

import copy
import re
from dataclasses import dataclass
from pathlib import Path

from ..errors import ConfigError
from ..nmm import NMMParams
from ..registries import registry
from ..tasks import NMM_TASKS, TASKS

TRIAL_FILE = re.compile(r"^trial(\d{2})\.(csv|mat)$")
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
    """Directory holding ``{task}/trial{NN}.csv|mat`` for a subject."""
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
    if not root.is_dir():
        raise ConfigError(f"subjects.{name}.raw_dir: {root} is not a directory")
    _check_raw_layout(name, root)
    found: dict[str, list[int]] = {}
    recordings = entry.get("recordings") or {}
    for task, spec in recordings.items():
        path = root / spec["file"]
        if not path.is_file():
            raise ConfigError(f"subjects.{name}.recordings.{task}.file: {path} is not a file")
        if path.suffix.lower() != ".mat":
            raise ConfigError(f"subjects.{name}.recordings.{task}.file: {path.name} is not a .mat file; "
                              "nldat objects are read from MATLAB files")
    for task in TASKS:
        if task in recordings:
            found[task] = list(range(1, len(recordings[task]["objects"]) + 1))
            continue
        numbers: dict[int, Path] = {}
        task_dir = root / task
        for path in sorted(task_dir.iterdir()) if task_dir.is_dir() else []:
            m = TRIAL_FILE.match(path.name)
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
        raise ConfigError(f"subjects.{name}.raw_dir: no trial files ({{task}}/trialNN.csv or .mat) under {root}")
    return found


def raw_trial_path(name: str, entry: dict, task: str, trial: int) -> Path:
    """Path of one raw trial file (``.csv`` preferred for synthetic subjects)."""
    root = raw_dir(name, entry)
    if is_synthetic(entry) and "raw_dir" not in entry:
        return root / task / f"trial{trial:02d}.csv"
    if task in (entry.get("recordings") or {}):
        return root / entry["recordings"][task]["file"]
    for ext in ("csv", "mat"):
        path = root / task / f"trial{trial:02d}.{ext}"
        if path.exists():
            return path
    raise ConfigError(f"subjects.{name}: no {task} trial {trial:02d} under {root}")


def raw_options(entry: dict, task: str, trial: int) -> dict:
    """How one raw trial is read: the subject's ``channels``, the trial's nldat object (``recordings``), ``torque_sign``."""
    spec = (entry.get("recordings") or {}).get(task)
    return {"channels": dict(entry.get("channels") or {}),
            "record": spec["objects"][int(trial) - 1] if spec else None,
            "torque_sign": int(entry.get("torque_sign", 1))}


def all_trials(config: dict) -> list[TrialRef]:
    refs = []
    for name, entry in config.get("subjects", {}).items():
        for task, numbers in subject_trials(name, entry).items():
            refs += [TrialRef(name, task, n) for n in numbers]
    return refs


def validate_schema(config: dict, schema_path, *, set_defaults: bool = True) -> dict:
    """Check ``config`` against the JSON schema once, filling in its defaults; return it.

    One pass of a JSON-schema (2020-12) validator that also sets every
    property's ``default`` as it goes (the extension of the jsonschema
    documentation that Snakemake's ``validate`` uses, so the filled config is
    the one Snakemake's would be). Every error becomes one short line naming the
    key path, what is wrong, and what is allowed; they are raised together as
    one :class:`ConfigError`. ``config`` is changed in place.
    """
    import jsonschema

    schema = load_schema(schema_path)
    base = jsonschema.Draft202012Validator
    validator_class = jsonschema.validators.extend(base, {"properties": _properties_with_defaults(base)}) \
        if set_defaults else base
    errors = sorted(validator_class(schema).iter_errors(config), key=lambda e: list(map(str, e.absolute_path)))
    if not errors:
        return config
    lines = [_schema_message(e) for e in errors[:8]]
    more = f"\n  ... and {len(errors) - 8} more" if len(errors) > 8 else ""
    raise ConfigError("invalid configuration:\n  " + "\n  ".join(lines) + more)


def load_schema(schema_path) -> dict:
    """The config schema with its ``x-registry`` nodes filled in from the registries (:mod:`humanjoint.registries`).

    ``x-registry: NAME`` -> ``enum`` of the registry's names (for a node with
    ``items``, the items'); ``x-registry-default: NAME`` -> ``default``, the
    registry's default names (a list where the node is an array, else the
    first); ``x-registry-properties: {registry: NAME, schema: S}`` -> one
    property ``S`` per name.
    """
    import yaml

    with open(schema_path) as fh:
        schema = yaml.safe_load(fh)

    def fill(node):
        if isinstance(node, dict):
            if "x-registry" in node:
                node["enum"] = list(registry(node["x-registry"]).names())
            if "x-registry-default" in node:
                names = list(registry(node["x-registry-default"]).defaults())
                node["default"] = names if node.get("type") == "array" or "items" in node else names[0]
            if "x-registry-properties" in node:
                spec = node["x-registry-properties"]
                for name in registry(spec["registry"]).names():
                    node.setdefault("properties", {}).setdefault(name, copy.deepcopy(spec["schema"]))
            for value in node.values():
                fill(value)
        elif isinstance(node, list):
            for value in node:
                fill(value)

    fill(schema)
    return schema


def _properties_with_defaults(validator_class):
    validate_properties = validator_class.VALIDATORS["properties"]

    def set_defaults(validator, properties, instance, schema):
        if isinstance(instance, dict):
            for name, subschema in properties.items():
                if "default" in subschema:
                    instance.setdefault(name, copy.deepcopy(subschema["default"]))
        yield from validate_properties(validator, properties, instance, schema)

    return set_defaults


def _schema_message(error) -> str:
    key = ".".join(str(p) for p in error.absolute_path) or "(top level)"
    if error.validator == "additionalProperties" and isinstance(error.schema.get("properties"), dict):
        allowed = ", ".join(error.schema["properties"])
        unexpected = sorted(set(error.instance) - set(error.schema["properties"]))
        return f"{key}: unknown key(s) {', '.join(unexpected)}; allowed keys: {allowed}"
    if error.validator == "anyOf" and {"raw_dir", "synthetic"} <= set(error.schema.get("properties", {})):
        return f"{key}: a subject needs raw_dir (real data) or synthetic (a ground truth)"
    if error.validator in ("minItems", "maxItems") and isinstance(error.instance, list):
        low, high = error.schema.get("minItems"), error.schema.get("maxItems")
        wanted = f"exactly {low}" if low == high else (f"at least {low}" if error.validator == "minItems"
                                                      else f"at most {high}")
        pair = " ([lower, upper])" if low == high == 2 else ""
        return f"{key}: {error.instance!r} has {len(error.instance)} item(s); it needs {wanted}{pair}"
    if error.validator == "enum":
        return f"{key}: {error.instance!r} is not allowed; allowed values: {', '.join(map(str, error.validator_value))}"
    return f"{key}: {error.message}"


def check_config(config: dict) -> None:
    """Checks a JSON schema cannot express; raises ConfigError naming the key."""
    subjects = config.get("subjects") or {}
    if not subjects:
        raise ConfigError("subjects: at least one subject is needed")
    for name, entry in subjects.items():
        if not re.fullmatch(r"[A-Za-z0-9_-]+", name):
            raise ConfigError(f"subjects.{name}: subject names may hold letters, digits, '_' and '-' only")
        subject_nmm(entry, name)
        trials = subject_trials(name, entry)
        nmm_tasks = [task for task in NMM_TASKS if trials.get(task)]
        missing = [key for key in ("height_m", "mass_kg") if key not in entry]
        if nmm_tasks and missing:
            raise ConfigError(f"subjects.{name}: {' and '.join(missing)} needed: the subject has {nmm_tasks[0]} "
                              "trials, whose model scales with the body (only a subject with position trials "
                              "alone goes without)")
        if is_synthetic(entry) and "raw_dir" not in entry:
            counts = entry["synthetic"].get("trials", {})
            if counts.get("position") and "position" not in entry["synthetic"]:
                raise ConfigError(f"subjects.{name}.synthetic: position trials need a position ground truth "
                                  "(synthetic.position)")
    sensitivity_trials(config)
    position_figure_trial(config)
    figure_choices(config)
    law_models(config)
    law_roles(config)
    other_subject_trial(config)
    laws = config.get("laws") or {}
    method = (laws.get("screen") or {}).get("profile_method", "full")
    methods = (config.get("profiles") or {}).get("methods", list(registry("profile_method").defaults()))
    tasks = model_tasks(config)
    if any(t == "disturbance" for t in tasks.values()) and law_models(config) and method not in methods:
        raise ConfigError(f"laws.screen.profile_method: {method!r} is not among profiles.methods ({', '.join(methods)}); "
                          "the screen needs that profile")
    position = config.get("position") or {}
    p_method = (position.get("laws") or {}).get("profile_method", "full")
    p_methods = (position.get("profiles") or {}).get("methods", list(registry("position_profile_method").defaults()))
    if any(t == "position" for t in tasks.values()) and p_method not in p_methods:
        raise ConfigError(f"position.laws.profile_method: {p_method!r} is not among position.profiles.methods "
                          f"({', '.join(p_methods)}); the screen needs that profile")
    check_ranges(config)


def _trial_exists(config: dict, ref: TrialRef, key: str) -> TrialRef:
    subjects = config.get("subjects") or {}
    if ref.subject not in subjects:
        raise ConfigError(f"{key}: subject {ref.subject} is not in subjects ({', '.join(subjects)})")
    numbers = subject_trials(ref.subject, subjects[ref.subject]).get(ref.task, [])
    if ref.trial not in numbers:
        raise ConfigError(f"{key}: subject {ref.subject} has no {ref.task} trial {ref.trial:02d} "
                          f"(its {ref.task} trials: {numbers or 'none'})")
    return ref


def sensitivity_trials(config: dict) -> list[TrialRef]:
    """The disturbance trials ``sensitivity.trials`` names (thesis Section 3.2); each must exist."""
    entries = (config.get("sensitivity") or {}).get("trials") or []
    return [_trial_exists(config, TrialRef(e["subject"], "disturbance", int(e["trial"])), f"sensitivity.trials[{i}]")
            for i, e in enumerate(entries)]


def figure_choices(config: dict) -> dict[str, TrialRef | str | None]:
    """What Figs 2.5-2.7 show (config key ``figures``).

    Returns ``{"step_subject": name or None, "disturbance_trial": TrialRef or None,
    "profile_trial": TrialRef or None}`` (the last for Figs 4.1, 4.2):
    the configured choice (which must exist), else the first subject with
    step trials and the first disturbance trial of the first subject that has
    one, else None (the figure is not made).
    """
    figures = config.get("figures") or {}
    subjects = config.get("subjects") or {}
    trials = {name: subject_trials(name, entry) for name, entry in subjects.items()}
    step_subject = figures.get("step_subject")
    if step_subject is not None:
        if step_subject not in subjects:
            raise ConfigError(f"figures.step_subject: subject {step_subject} is not in subjects ({', '.join(subjects)})")
        if not trials[step_subject].get("step"):
            raise ConfigError(f"figures.step_subject: subject {step_subject} has no step trials")
    else:
        step_subject = next((name for name, t in trials.items() if t.get("step")), None)
    chosen = figures.get("disturbance_trial")
    if chosen is not None:
        disturbance = _trial_exists(config, TrialRef(chosen["subject"], "disturbance", int(chosen["trial"])),
                                    "figures.disturbance_trial")
    else:
        disturbance = next((TrialRef(name, "disturbance", t["disturbance"][0])
                            for name, t in trials.items() if t.get("disturbance")), None)
    chosen = figures.get("profile_trial")
    if chosen is not None:
        profile = _trial_exists(config, TrialRef(chosen["subject"], "disturbance", int(chosen["trial"])),
                                "figures.profile_trial")
    else:
        profile = disturbance
    return {"step_subject": step_subject, "disturbance_trial": disturbance, "profile_trial": profile}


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


def model_tasks(config: dict) -> dict[str, str]:
    """Each model's task (config ``models.NAME.task``, ``disturbance`` by default)."""
    return {str(name): (entry or {}).get("task", "disturbance") for name, entry in (config.get("models") or {}).items()}


def position_figure_trial(config: dict) -> TrialRef | None:
    """The position trial the single-trial position figures show: ``position.figures.trial``, else the first."""
    chosen = ((config.get("position") or {}).get("figures") or {}).get("trial")
    if chosen is not None:
        return _trial_exists(config, TrialRef(chosen["subject"], "position", int(chosen["trial"])),
                             "position.figures.trial")
    for name, entry in (config.get("subjects") or {}).items():
        numbers = subject_trials(name, entry).get("position", [])
        if numbers:
            return TrialRef(name, "position", numbers[0])
    return None


def law_models(config: dict) -> dict[str, list[TrialRef]]:
    """The predictive models of config ``models`` (docs/data-formats.md, "Adding a subject"): name -> its training
    trials (of the model's task, disturbance by default).

    Every training trial must exist; the error names the key (``models.<name>.train[i]``).
    """
    models = config.get("models") or {}
    out = {}
    for name, entry in models.items():
        if not re.fullmatch(r"[A-Za-z0-9_-]+", str(name)):
            raise ConfigError(f"models.{name}: model names may hold letters, digits, '_' and '-' only")
        train = (entry or {}).get("train") or []
        if not train:
            raise ConfigError(f"models.{name}.train: name at least one training trial, e.g. [{{subject: S2, trial: 1}}]")
        task = (entry or {}).get("task", "disturbance")
        refs = [_trial_exists(config, TrialRef(e["subject"], task, int(e["trial"])), f"models.{name}.train[{i}]")
                for i, e in enumerate(train)]
        if len(set(refs)) != len(refs):
            raise ConfigError(f"models.{name}.train: a trial is named twice")
        out[str(name)] = refs
    return out


#: The thesis's model roles (Tables 5.2-5.4, Figs 5.2-5.4): Model 1, Model 2, Combined.
LAW_ROLES = ("model1", "model2", "combined")


def law_roles(config: dict) -> dict[str, str]:
    """Which model plays each thesis role (config ``laws.thesis_models``; default the model of that name)."""
    tasks = model_tasks(config)
    models = {name: refs for name, refs in law_models(config).items() if tasks.get(name) == "disturbance"}
    chosen = (config.get("laws") or {}).get("thesis_models") or {}
    out = {}
    for role in LAW_ROLES:
        name = chosen.get(role, role if role in models else None)
        if name is None:
            continue
        if name not in models:
            raise ConfigError(f"laws.thesis_models.{role}: {name!r} is not a model under models: "
                              f"({', '.join(models) or 'none'})")
        out[role] = name
    return out


def other_subject_trial(config: dict) -> TrialRef | None:
    """Fig. 5.6: a disturbance trial of a subject the combined model was not trained on.

    The configured ``laws.other_subject_trial`` (which must exist), else the
    first disturbance trial of the first subject outside the combined model's
    training set; None without a combined model or such a trial.
    """
    roles = law_roles(config)
    if "combined" not in roles:
        return None
    chosen = (config.get("laws") or {}).get("other_subject_trial")
    if chosen is not None:
        return _trial_exists(config, TrialRef(chosen["subject"], "disturbance", int(chosen["trial"])),
                             "laws.other_subject_trial")
    trained = {ref.subject for ref in law_models(config)[roles["combined"]]}
    for name, entry in (config.get("subjects") or {}).items():
        numbers = subject_trials(name, entry).get("disturbance", [])
        if name not in trained and numbers:
            return TrialRef(name, "disturbance", numbers[0])
    return None
# ---- checks across keys (before any job runs) -----------------------------------------

_TRIAL_LIKE = re.compile(r"^trial.*\.(csv|mat)$", re.IGNORECASE)


def _check_raw_layout(name: str, root: Path) -> None:
    """Trial files a user meant as trials but that the contract's layout would silently skip."""
    for folder in sorted(p for p in root.iterdir() if p.is_dir() and p.name not in TASKS):
        if any(_TRIAL_LIKE.match(f.name) for f in folder.iterdir()):
            raise ConfigError(f"subjects.{name}.raw_dir: folder {folder.name}/ holds trial files but is not a task; "
                              f"allowed task folders: {', '.join(TASKS)}")
    for task in TASKS:
        task_dir = root / task
        for path in sorted(task_dir.iterdir()) if task_dir.is_dir() else []:
            if _TRIAL_LIKE.match(path.name) and not TRIAL_FILE.match(path.name):
                raise ConfigError(f"subjects.{name}.raw_dir: {task}/{path.name} is not named trialNN.csv or "
                                  f"trialNN.mat (NN two digits from 01); rename it")


def _section(config: dict, *keys):
    node = config
    for key in keys:
        node = (node or {}).get(key) if isinstance(node, dict) else None
    return node


def _ordered(config: dict, *keys: str) -> None:
    pair = _section(config, *keys)
    if pair is not None and len(pair) == 2 and not pair[0] < pair[1]:
        raise ConfigError(f"{'.'.join(keys)}: {list(pair)} must be [lower, upper] with lower < upper")


def check_ranges(config: dict) -> None:
    """Ranges and agreements between keys that the schema cannot check (a job would fail on them).

    Each rule raises ConfigError naming the key(s) and what is allowed; keys a
    config leaves out (before Snakemake fills the defaults) are skipped.
    """
    for keys in (("profiles", "k_bounds"), ("profiles", "B_bounds"), ("synthetic", "disturbance_band_hz"),
                 ("synthetic", "step_onset_s"), ("synthetic", "step_amplitude_deg"),
                 ("synthetic", "noise", "motor_noise_band_hz")):
        _ordered(config, *keys)
    for constant in _section(config, "constant", "bounds") or {}:
        _ordered(config, "constant", "bounds", constant)
    for parameter in ("gain", "damping", "stiffness"):
        sweep = _section(config, "sensitivity", parameter)
        if not sweep:
            continue
        key = f"sensitivity.{parameter}"
        if not sweep["min"] < sweep["max"]:
            raise ConfigError(f"{key}: min ({sweep['min']}) must be below max ({sweep['max']})")
        if sweep.get("spacing") == "log" and sweep["min"] <= 0:
            raise ConfigError(f"{key}: spacing log needs min > 0, got {sweep['min']}; use spacing linear")

    dt = _section(config, "analysis", "dt")
    cutoff = _section(config, "analysis", "filter", "cutoff_hz")
    if dt and cutoff and not cutoff < 0.5 / dt:
        raise ConfigError(f"analysis.filter.cutoff_hz: {cutoff} Hz must lie below {0.5 / dt:g} Hz, the Nyquist "
                          f"frequency of the analysis grid (analysis.dt {dt} s), or the 50 Hz trials alias")
    interval = _section(config, "profiles", "interval_s")
    if dt and interval and round(interval / dt) < 3:
        raise ConfigError(f"profiles.interval_s: {interval} s is fewer than 3 analysis steps of {dt} s")

    durations = _section(config, "analysis", "limits", "min_duration_s") or {}
    analysis_s = _section(config, "profiles", "analysis_s")
    shortest = durations.get("disturbance")
    if analysis_s is not None and shortest is not None and analysis_s > shortest * (1 + 1e-9):
        raise ConfigError(f"profiles.analysis_s: {analysis_s} s is longer than the shortest disturbance trial "
                          f"ingest accepts (analysis.limits.min_duration_s.disturbance {shortest} s); a trial "
                          f"shorter than the analysis would be fitted on fewer seconds. Raise that limit to at "
                          f"least {analysis_s} or lower profiles.analysis_s")

    synthetic = [(n, e) for n, e in (config.get("subjects") or {}).items() if is_synthetic(e) and "raw_dir" not in e]
    rig = config.get("synthetic") or {}
    for name, entry in synthetic:
        _check_ground_truth(name, entry)
        counts = entry["synthetic"].get("trials", {})
        for task, key in (("disturbance", "disturbance_duration_s"), ("step", "step_duration_s")):
            if counts.get(task) and key in rig and task in durations and rig[key] < durations[task] * (1 - 1e-9):
                raise ConfigError(f"synthetic.{key}: {rig[key]} s is shorter than analysis.limits.min_duration_s."
                                  f"{task} ({durations[task]} s); every {task} trial of {name} would fail ingest")
    min_rate = _section(config, "analysis", "limits", "min_rate_hz")
    if synthetic and "rate_hz" in rig and min_rate and rig["rate_hz"] < min_rate:
        raise ConfigError(f"synthetic.rate_hz: {rig['rate_hz']} Hz is below analysis.limits.min_rate_hz ({min_rate})")


def _check_ground_truth(name: str, entry: dict) -> None:
    """The synthetic subject's law and constants, as the generator will read them."""
    from ..synth.cohort import SyntheticSubject
    from ..synth.position import PositionTruth

    counts = entry["synthetic"].get("trials", {})
    try:
        if "position" in entry["synthetic"]:
            PositionTruth.from_config(entry["synthetic"]["position"])
        if any(counts.get(task) for task in NMM_TASKS):
            SyntheticSubject.from_config(name, entry)
    except (ValueError, TypeError) as exc:  # LawError and NMMParams' errors name subjects.NAME.synthetic...
        raise ConfigError(f"subjects.{name}.synthetic: {exc}" if "subjects." not in str(exc) else str(exc)) from None
