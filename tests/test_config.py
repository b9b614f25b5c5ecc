"""Configuration: schema messages name the key; subjects and their trials."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from humanjoint.errors import ConfigError
from humanjoint.workflow import config as hj

REPO = Path(__file__).resolve().parents[1]
SCHEMA = REPO / "workflow" / "schemas" / "config.schema.yaml"


def load_default():
    return yaml.safe_load((REPO / "config" / "config.yaml").read_text())


def test_default_config_is_valid():
    cfg = load_default()
    hj.validate_schema(cfg, SCHEMA)
    hj.check_config(cfg)
    trials = hj.all_trials(cfg)
    assert sum(t.task == "disturbance" for t in trials) == 20
    assert sum(t.task == "step" for t in trials) == 72
    assert {t.subject for t in trials if t.task == "disturbance"} == {"S1", "S2"}


@pytest.mark.parametrize(
    "patch,message",
    [
        ({"mass_kg": -3}, r"subjects\.P1\.mass_kg: -3 is less than the minimum"),
        ({"colour": "red"}, r"subjects\.P1: unknown key\(s\) colour; allowed keys: height_m"),
        ({"synthetic": {"trials": {"step": 1}, "angle_unit": "grad"}}, r"angle_unit: 'grad' is not allowed; allowed values: rad, deg"),
        ({"synthetic": {"trials": {"walk": 1}}}, r"subjects\.P1\.synthetic\.trials: unknown key\(s\) walk"),
    ],
)
def test_schema_errors_name_the_key(patch, message):
    cfg = {"subjects": {"P1": {"height_m": 1.7, "mass_kg": 60, "synthetic": {"trials": {"step": 1}}, **patch}}}
    with pytest.raises(ConfigError, match=message):
        hj.validate_schema(cfg, SCHEMA)


def test_subject_without_data_source():
    cfg = {"subjects": {"P1": {"height_m": 1.7, "mass_kg": 60}}}
    with pytest.raises(ConfigError, match="needs raw_dir .* or synthetic"):
        hj.validate_schema(cfg, SCHEMA)


def test_real_subject_trials_are_the_files_found(tmp_path):
    for task, names in {"step": ["trial01.csv", "trial02.mat", "notes.txt"], "disturbance": ["trial03.csv"]}.items():
        (tmp_path / task).mkdir()
        for name in names:
            (tmp_path / task / name).write_text("")
    entry = {"height_m": 1.7, "mass_kg": 60, "raw_dir": str(tmp_path)}
    assert hj.subject_trials("P1", entry) == {"step": [1, 2], "disturbance": [3], "position": []}
    assert hj.raw_trial_path("P1", entry, "step", 2).name == "trial02.mat"


def test_missing_raw_dir_names_the_key(tmp_path):
    entry = {"height_m": 1.7, "mass_kg": 60, "raw_dir": str(tmp_path / "nope")}
    with pytest.raises(ConfigError, match=r"subjects\.P1\.raw_dir: .* is not a directory"):
        hj.check_config({"subjects": {"P1": entry}})


def test_ambiguous_trial_files(tmp_path):
    (tmp_path / "step").mkdir()
    for name in ("trial01.csv", "trial01.mat"):
        (tmp_path / "step" / name).write_text("")
    with pytest.raises(ConfigError, match="both trial01.csv and trial01.mat"):
        hj.subject_trials("P1", {"height_m": 1.7, "mass_kg": 60, "raw_dir": str(tmp_path)})


def test_fitting_stages_never_see_the_ground_truth():
    entry = load_default()["subjects"]["S1"]
    params = hj.subject_nmm(entry, "S1")
    assert params.K0 == 1.2 and params.G == 1.0  # docs/model.md defaults, not S1's true constants
    assert params.height_m == entry["height_m"]


def test_default_sweep_and_figure_trials():
    cfg = load_default()
    assert hj.sensitivity_trials(cfg) == [hj.TrialRef("S2", "disturbance", 2)]
    assert hj.figure_choices(cfg) == {"step_subject": "S2", "disturbance_trial": hj.TrialRef("S2", "disturbance", 1),
                                      "profile_trial": hj.TrialRef("S2", "disturbance", 2)}


def test_figure_choices_default_to_the_first_subject_with_such_trials():
    cfg = {"subjects": {"A": {"height_m": 1.7, "mass_kg": 60, "synthetic": {"trials": {"step": 2}}},
                        "B": {"height_m": 1.7, "mass_kg": 60, "synthetic": {"trials": {"disturbance": 3}}}}}
    assert hj.figure_choices(cfg) == {"step_subject": "A", "disturbance_trial": hj.TrialRef("B", "disturbance", 1),
                                      "profile_trial": hj.TrialRef("B", "disturbance", 1)}
    assert hj.sensitivity_trials(cfg) == []


@pytest.mark.parametrize("patch,message", [
    ({"sensitivity": {"trials": [{"subject": "S2", "trial": 11}]}},
     r"sensitivity\.trials\[0\]: subject S2 has no disturbance trial 11 \(its disturbance trials: \[1, 2"),
    ({"sensitivity": {"trials": [{"subject": "S3", "trial": 1}]}},
     r"sensitivity\.trials\[0\]: subject S3 has no disturbance trial 01 \(its disturbance trials: none\)"),
    ({"figures": {"step_subject": "P9"}}, r"figures\.step_subject: subject P9 is not in subjects"),
    ({"figures": {"disturbance_trial": {"subject": "S4", "trial": 1}}}, r"figures\.disturbance_trial: subject S4"),
])
def test_a_sweep_or_figure_of_a_missing_trial_is_a_config_error(patch, message):
    cfg = {**load_default(), **patch}
    with pytest.raises(ConfigError, match=message):
        hj.check_config(cfg)


def test_constant_and_sensitivity_keys_are_checked():
    cfg = load_default()
    cfg["constant"]["subject_free"] = ["K0", "height_m"]
    with pytest.raises(ConfigError, match=r"constant\.subject_free: \['K0', 'height_m'\] is not valid"):
        hj.validate_schema(cfg, SCHEMA)
    cfg = load_default()
    cfg["sensitivity"]["gain"]["spacing"] = "quadratic"
    with pytest.raises(ConfigError, match=r"sensitivity\.gain\.spacing: 'quadratic' is not allowed"):
        hj.validate_schema(cfg, SCHEMA)


# ---- cohort: virtual copies of a synthetic subject ------------------------------------


def test_clones_copy_the_template_under_new_names():
    cfg = load_default()
    cfg["cohort"] = {"clones": 3, "template": "S1"}
    hj.validate_schema(cfg, SCHEMA)
    subjects = hj.with_clones(cfg)
    assert list(subjects)[-3:] == ["V01", "V02", "V03"]
    assert len(subjects) == len(cfg["subjects"]) + 3
    assert subjects["V02"] == cfg["subjects"]["S1"] and subjects["V02"] is not cfg["subjects"]["S1"]
    cfg["subjects"] = subjects
    hj.check_config(cfg)
    trials = hj.all_trials(cfg)
    assert sum(t.task == "disturbance" for t in trials) == 20 + 3 * 10


def test_clones_draw_their_own_random_streams():
    from humanjoint.synth.cohort import trial_rng

    draws = {name: trial_rng(20140501, name, "disturbance", 1).random() for name in ("S1", "V01", "V02")}
    assert len(set(draws.values())) == 3


def test_no_cohort_key_leaves_the_default_cohort_as_it_is():
    cfg = load_default()
    assert hj.with_clones(cfg) == cfg["subjects"]
    cfg["cohort"] = {"clones": 0}
    assert hj.with_clones(cfg) == cfg["subjects"]


@pytest.mark.parametrize(
    "cohort,message",
    [
        ({"clones": 2, "template": "S99"}, r"cohort\.template: 'S99' is not a subject"),
        ({"clones": 2, "template": "R1"}, r"cohort\.template: R1 is not a synthetic subject"),
        ({"clones": 2, "template": "S1", "prefix": "S"}, r"cohort: clone S01 has the name of a subject"),
    ],
)
def test_clone_errors_name_the_key(cohort, message, tmp_path):
    (tmp_path / "step").mkdir()
    (tmp_path / "step" / "trial01.csv").write_text("")
    cfg = {"subjects": {"S1": {"height_m": 1.7, "mass_kg": 60, "synthetic": {"trials": {"step": 1}}},
                        "S01": {"height_m": 1.7, "mass_kg": 60, "synthetic": {"trials": {"step": 1}}},
                        "R1": {"height_m": 1.7, "mass_kg": 60, "raw_dir": str(tmp_path)}},
           "cohort": cohort}
    with pytest.raises(ConfigError, match=message):
        hj.with_clones(cfg)


def test_schema_checks_the_cohort_key():
    cfg = {"subjects": {"P1": {"height_m": 1.7, "mass_kg": 60, "synthetic": {"trials": {"step": 1}}}},
           "cohort": {"clones": -1}}
    with pytest.raises(ConfigError, match=r"cohort\.clones: -1 is less than the minimum"):
        hj.validate_schema(cfg, SCHEMA)
