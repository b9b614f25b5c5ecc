"""Tables 5.1-5.5 and the config keys models / laws."""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import pytest
import yaml

from humanjoint.errors import ConfigError
from humanjoint.laws import tables, thesis
from humanjoint.workflow import config as hj

REPO = Path(__file__).resolve().parents[2]
SCHEMA = REPO / "workflow" / "schemas" / "config.schema.yaml"


def coefficients(mapping):
    return pd.DataFrame({"term": list(mapping), "coefficient": list(mapping.values()), "stderr": 0.01,
                         "unit": "", "drop_cost": 0.1})


def test_table5_5_puts_the_thesis_beside_ours_degree_based_and_si():
    ours = {"model1": coefficients({"1": 1.6, "theta": 1.8, "D*dD*omega": 0.15}),
            "combined": coefficients({"1": 1.7, "D^2": -0.25})}
    table = tables.table5_5(ours).set_index("term")
    assert table.loc["theta", "thesis_model1_printed"] == -0.0983
    assert table.loc["theta", "thesis_model1_si"] == pytest.approx(-0.0983 * 180 / math.pi)
    assert table.loc["alpha^3", "thesis_model1_si"] == pytest.approx(-6.38e-10 * (180 / math.pi) ** 3)
    assert table.loc["D", "thesis_model2_si"] == 0.464  # no angle in D: the same in both readings
    assert table.loc["theta", "unit_si"] == "N m/rad^2" and table.loc["D*dD*theta", "thesis_unit_printed"]
    assert table.loc["D^2", "combined_si"] == -0.25 and table.loc["D^2", "model1_si"] == 0.0
    assert math.isnan(table.loc["theta", "model2_si"])  # no model plays Model 2 here
    text = tables.markdown(table.reset_index(), "Table 5.5", ["note"])
    assert text.startswith("**Table 5.5**") and "| theta |" in text and text.rstrip().endswith("note")


def test_the_thesis_laws_read_as_degree_based():
    law = thesis.thesis_law("combined")
    assert set(law.terms) == {"1", "theta", "omega", "D", "D*dD*theta", "D*dD*omega"}
    assert law.to_dict()["theta"] == pytest.approx(-0.171 * 180 / math.pi)
    assert thesis.thesis_law("combined", si=False).to_dict()["theta"] == -0.171


def default_config():
    return yaml.safe_load((REPO / "config" / "config.yaml").read_text())


def test_default_models_are_the_thesis_three():
    cfg = default_config()
    hj.validate_schema(cfg, SCHEMA)
    models = hj.law_models(cfg)
    tasks = hj.model_tasks(cfg)
    assert {name: [(r.subject, r.trial) for r in refs] for name, refs in models.items()
            if tasks[name] == "disturbance"} == {
        "model1": [("S2", 1)], "model2": [("S2", 2)], "combined": [("S2", 1), ("S2", 2)]}
    # beside them, two models of the synthetic imposed-position cohort (A1's three trials, A6's one)
    assert {name for name, task in tasks.items() if task == "position"} == {"ankle_synthetic", "ankle_sweep"}
    assert hj.law_roles(cfg) == {"model1": "model1", "model2": "model2", "combined": "combined"}
    assert hj.other_subject_trial(cfg) == hj.TrialRef("S1", "disturbance", 1)


@pytest.mark.parametrize("patch,message", [
    ({"models": {"m": {"train": [{"subject": "S2", "trial": 11}]}}},
     r"models\.m\.train\[0\]: subject S2 has no disturbance trial 11"),
    ({"models": {"m": {"train": [{"subject": "S9", "trial": 1}]}}},
     r"models\.m\.train\[0\]: subject S9 has no disturbance trial 01 \(its disturbance trials: none\)"),
    ({"models": {"m": {"train": [{"subject": "P0", "trial": 1}]}}}, r"models\.m\.train\[0\]: subject P0 is not in"),
    ({"laws": {"thesis_models": {"combined": "nope"}}}, r"laws\.thesis_models\.combined: 'nope' is not a model"),
    ({"laws": {"other_subject_trial": {"subject": "S1", "trial": 12}}}, r"laws\.other_subject_trial: subject S1"),
    ({"laws": {"screen": {"profile_method": "interval_slsqp"}}}, r"laws\.screen\.profile_method"),
])
def test_model_config_errors_name_the_key(patch, message):
    cfg = default_config()
    for key, value in patch.items():
        cfg[key] = {**cfg.get(key, {}), **value}
    with pytest.raises(ConfigError, match=message):
        hj.check_config(cfg)


@pytest.mark.parametrize("patch,message", [
    ({"models": {"m": {"train": []}}}, r"models\.m\.train: \[\] has 0 item\(s\); it needs at least 1"),
    ({"models": {"m": {"trials": [{"subject": "S2", "trial": 1}]}}}, r"models\.m: unknown key\(s\) trials"),
    ({"laws": {"screen": {"method": "backward"}}}, r"laws\.screen\.method: 'backward' is not allowed"),
    ({"laws": {"prune": {"threshold": 1.5}}}, r"laws\.prune\.threshold"),
])
def test_model_schema_errors_name_the_key(patch, message):
    cfg = {**default_config(), **patch}
    with pytest.raises(ConfigError, match=message):
        hj.validate_schema(cfg, SCHEMA)
