"""Movement cycles in the workflow: the config declares them, the plan finds them, the stage writes the phase model."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from known_trials import save_trial
from test_cycles import CYCLE_S, cyclic_trial, varying_k

from humanjoint.io.trial import Trial
from humanjoint.workflow import config as hj
from humanjoint.workflow.plan import Plan
from humanjoint.workflow.stages.position_phase import PHASE_TABLE_COLUMNS, write_position_phase

REPO = Path(__file__).resolve().parents[2]
SCHEMA = REPO / "workflow" / "schemas" / "config.schema.yaml"


def plan_with(patch: dict) -> Plan:
    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    cfg["subjects"]["A1"].update(patch)
    hj.validate_schema(cfg, SCHEMA)
    hj.check_config(cfg)
    return Plan(cfg)


def test_the_default_build_has_the_cycles_of_A3_alone():
    """A3, the synthetic subject whose stiffness changes within each 1.5 s cycle, declares them; no other does."""
    plan = plan_with({})
    assert plan.position_cycles() == {("A3", 1): 1.5, ("A3", 2): 1.5}
    assert "results/profiles/A3/position/trial02.phase.csv" in plan.position_phase_outputs()


def test_a_subject_cycle_and_a_trial_override():
    plan = plan_with({"cycle_s": 1.5, "trial_cycle_s": {2: 2.0}})
    cycles = {ref: c for ref, c in plan.position_cycles().items() if ref[0] == "A1"}
    assert cycles == {("A1", 1): 1.5, ("A1", 2): 2.0, ("A1", 3): 1.5}
    assert "results/profiles/A1/position/trial02.phase.csv" in plan.position_phase_outputs()
    assert "results/tables/position_phase.csv" in plan.position_phase_outputs()
    assert "results/figures/position/A1_trial03_phase.png" in plan.position_phase_outputs()


def test_cycles_from_the_file_and_a_list_of_starts():
    plan = plan_with({"cycle_s": "file", "trial_cycle_starts_s": {"3": [0.0, 1.4, 2.9]}, "rate_hz": 1000})
    cycles = {ref: c for ref, c in plan.position_cycles().items() if ref[0] == "A1"}  # A3 declares its own
    assert cycles == {("A1", 1): "file", ("A1", 2): "file", ("A1", 3): [0.0, 1.4, 2.9]}
    inputs = plan.position_phase_inputs(None)
    mine = [p for p in inputs["profiles"] if "/A1/" in p]
    assert mine == [f"results/profiles/A1/position/trial0{n}.full.parquet" for n in (1, 2, 3)]
    refs = list(plan.position_cycles())
    assert plan.position_phase_params()["cycles"][refs.index(("A1", 3))] == [0.0, 1.4, 2.9]


def test_starts_that_do_not_increase_are_named():
    with pytest.raises(ValueError, match=r"subjects\.A1\.trial_cycle_starts_s\.2: the times must increase"):
        plan_with({"trial_cycle_starts_s": {2: [0.0, 2.0, 1.0]}}).position_cycles()


def test_a_trial_cycle_of_a_missing_trial_is_named():
    with pytest.raises(ValueError, match=r"subjects\.A1\.trial_cycle_s: trial\(s\) \[7\]"):
        plan_with({"trial_cycle_s": {7: 1.5}}).position_cycles()


def test_stage_writes_the_phase_csv_and_the_table(tmp_path):
    arrays = cyclic_trial(varying_k, duration_s=15.0)
    zeros = np.zeros_like(arrays["t"])
    trial = Trial(t=arrays["t"], theta=arrays["theta"], omega=arrays["omega"], alpha=arrays["alpha"], D=arrays["D"],
                  dD=zeros, ddD=zeros, target=arrays["target"], subject="C1", task="position", number=1)
    path = tmp_path / "trial01.parquet"
    save_trial(trial, path)
    phase, table_file = tmp_path / "trial01.phase.csv", tmp_path / "position_phase.csv"
    figure = tmp_path / "C1_trial01_phase.png"
    write_position_phase(["C1"], [1], [CYCLE_S], [str(path)], [str(phase)], str(table_file), logging.getLogger("t"),
                         figure_files=[str(figure)], synthetic=[True])
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    table = pd.read_csv(table_file)
    assert list(table.columns) == list(PHASE_TABLE_COLUMNS)
    row = table.iloc[0]
    assert row.n_cycles == 10 and row.vaf_phase > row.vaf_const
    assert row.k_min == pytest.approx(10.0, rel=0.2) and row.k_max == pytest.approx(100.0, rel=0.1)
    assert np.corrcoef(pd.read_csv(phase)["k"], varying_k(pd.read_csv(phase)["phase"]))[0, 1] >= 0.95
