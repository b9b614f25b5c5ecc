"""The `humanjoint simulate` command (docs/model.md, "Command line")."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from humanjoint import NMMParams, StiffnessLaw, simulate
from humanjoint.cli import main
from humanjoint.workflow.atomic import write_json


@pytest.fixture
def inputs(tmp_path, multisine_20s):
    t, D, _, _ = multisine_20s
    path = tmp_path / "inputs.csv"
    pd.DataFrame({"time_s": t, "torque_nm": D, "target_rad": np.zeros_like(t)}).to_csv(path, index=False)
    return path


@pytest.fixture
def subject(tmp_path):
    path = tmp_path / "subject.json"
    path.write_text(json.dumps({"height_m": 1.68, "mass_kg": 61, "K0": 2.0, "age": 31}))
    return path


def test_simulate_matches_the_library(tmp_path, inputs, subject, multisine_20s):
    out = tmp_path / "out.csv"
    assert main(["simulate", "--subject", str(subject), "--inputs", str(inputs), "--out", str(out)]) == 0
    frame = pd.read_csv(out)
    assert list(frame.columns) == ["time_s", "theta_rad", "k"]
    t, D, _, _ = multisine_20s
    expected = simulate(NMMParams(height_m=1.68, mass_kg=61, K0=2.0), D)
    np.testing.assert_allclose(frame.theta_rad, expected.theta, atol=1e-9)
    assert np.all(frame.k == 2.0)


def test_simulate_with_law_and_dt(tmp_path, inputs, subject):
    law = tmp_path / "law.json"
    write_json(StiffnessLaw.from_dict({"1": 1.0, "D": 0.5}).to_dict(), law)
    out = tmp_path / "out.csv"
    code = main(["simulate", "--subject", str(subject), "--inputs", str(inputs), "--out", str(out),
                 "--law", str(law), "--dt", "0.04"])
    assert code == 0
    frame = pd.read_csv(out)
    assert len(frame) == 500
    assert frame.k.std() > 0.1


def test_missing_column_is_a_clear_error(tmp_path, subject, capsys):
    path = tmp_path / "inputs.csv"
    pd.DataFrame({"time_s": [0, 0.02, 0.04], "target_rad": [0, 0, 0]}).to_csv(path, index=False)
    code = main(["simulate", "--subject", str(subject), "--inputs", str(path), "--out", str(tmp_path / "o.csv")])
    assert code == 1
    err = capsys.readouterr().err
    assert "missing column(s) torque_nm" in err and str(path) in err
    assert not (tmp_path / "o.csv").exists()


def test_unknown_term_is_a_clear_error(tmp_path, inputs, subject, capsys):
    law = tmp_path / "law.json"
    law.write_text(json.dumps({"1": 1.0, "jerk": 0.1}))
    code = main(["simulate", "--subject", str(subject), "--inputs", str(inputs), "--out", str(tmp_path / "o.csv"),
                 "--law", str(law)])
    assert code == 1
    assert "unknown signal 'jerk'" in capsys.readouterr().err


def test_unknown_subject_key_is_a_clear_error(tmp_path, inputs, capsys):
    path = tmp_path / "subject.json"
    path.write_text(json.dumps({"height_m": 1.7, "stiffness": 3}))
    code = main(["simulate", "--subject", str(path), "--inputs", str(inputs), "--out", str(tmp_path / "o.csv")])
    assert code == 1
    assert "unknown NMM parameter(s) ['stiffness']" in capsys.readouterr().err


def test_diverging_law_exits_3(tmp_path, inputs, subject, capsys):
    law = tmp_path / "law.json"
    law.write_text(json.dumps({"1": -45}))
    out = tmp_path / "o.csv"
    code = main(["simulate", "--subject", str(subject), "--inputs", str(inputs), "--out", str(out), "--law", str(law)])
    assert code == 3
    assert "diverged" in capsys.readouterr().err
    assert pd.read_csv(out).theta_rad.isna().any()


def test_console_script_help():
    result = subprocess.run([sys.executable, "-m", "humanjoint.cli", "simulate", "--help"], capture_output=True, text=True)
    assert result.returncode == 0
    assert "--subject" in result.stdout and "time_s theta_rad k" in result.stdout
