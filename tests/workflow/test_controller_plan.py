"""profiles.controller in the plan: which constants file the profile job and the law model read."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from humanjoint.workflow import config as hj
from humanjoint.workflow.plan import Plan

REPO = Path(__file__).resolve().parents[2]
SCHEMA = REPO / "workflow" / "schemas" / "config.schema.yaml"


def plan_with(profiles: dict) -> Plan:
    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    cfg["profiles"].update(profiles)
    hj.validate_schema(cfg, SCHEMA)
    hj.check_config(cfg)
    return Plan(cfg)


def test_joint_routes_the_profiles_and_laws_to_the_joint_constants():
    plan = plan_with({"controller": "joint"})
    assert set(plan.controller_subjects()) == {"S1", "S2"}  # the subjects with two or more disturbance trials
    assert plan.profile_subject_inputs("S2")["nmm"] == "results/constant/S2/controller_joint.json"
    assert "results/constant/S2/controller_joint.csv" in plan.profile_outputs()
    model = next(m for m, refs in plan.models.items() if refs[0]["subject"] == "S2")
    inputs = plan.model_train_inputs(type("W", (), {"model": model})())
    assert all(f.endswith("controller_joint.json") for f in inputs["nmm"])


def test_step_keeps_the_step_constants():
    plan = plan_with({"controller": "step"})
    assert plan.controller_subjects() == []
    assert plan.profile_subject_inputs("S2")["nmm"] == "results/constant/S2_nmm.json"


def test_unknown_controller_and_settings_are_refused():
    with pytest.raises(Exception, match="controller"):
        plan_with({"controller": "both"})
    with pytest.raises(Exception, match="rounds"):
        plan_with({"controller_joint": {"rounds": 2}})
