"""`humanjoint benchmark position`: the imposed-position stages and the cycle analysis on one synthetic trial.

The 150 s measurement itself is a benchmark (docs/performance.md), not a timed test: this runs it on a short
trial and checks what it reports (no timing assertions): the trial is the one written, each stage's answer is
the known one, and each baseline solves the same problem.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from humanjoint.benchmark.position import cyclic_k, write_cyclic_trial
from humanjoint.cli import main
from humanjoint.io import read_raw_trial


def test_the_cyclic_trial_is_a_valid_raw_trial_with_its_cycles_marked(tmp_path):
    path = tmp_path / "trial01.csv"
    made = write_cyclic_trial(path, duration_s=12.0)
    raw = read_raw_trial(path, "position")
    assert made["samples"] == raw.n_samples == 12000
    assert len(raw.cycle_bounds_s) == made["cycles"]
    lengths = np.diff(raw.cycle_bounds_s)
    assert np.all((lengths >= 1.35 - 1e-9) & (lengths <= 1.65 + 1e-9))


def test_cli_runs_every_stage_with_known_answers(tmp_path, capsys):
    out = tmp_path / "position.csv"
    assert main(["benchmark", "position", "--duration", "12", "--repeats", "1", "--workdir", str(tmp_path / "w"),
                 "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "one 12 s imposed-position trial" in printed and "baseline / ours" in printed
    table = pd.read_csv(out, keep_default_na=False, na_values=[""])
    assert list(table.columns) == ["stage", "seconds", "cpu_s", "baseline", "baseline_s", "baseline_cpu_s", "ratio",
                                   "detail"]
    stages = table.set_index("stage")
    for stage in ("ingest", "constant", "profile interval", "profile full", "full: one window solve",
                  "position stages", "cycle analysis"):
        assert stages.loc[stage, "seconds"] > 0 and stage in printed
    for stage in ("ingest", "constant", "full: one window solve", "cycle analysis"):
        assert stages.loc[stage, "baseline_s"] > 0
        assert stages.loc[stage, "ratio"] == pytest.approx(stages.loc[stage, "baseline_cpu_s"] / stages.loc[stage, "cpu_s"])
    # lsmr and the banded solve agree on the same problem
    difference = float(stages.loc["full: one window solve", "detail"].split("max |k difference| ")[1].split(" %")[0])
    assert difference < 1.0
    detail = stages.loc["cycle analysis", "detail"]
    assert float(detail.split("r(k, truth) ")[1].split(",")[0]) >= 0.95  # the phase model finds the cyclic k
    total = stages.loc[["ingest", "constant", "profile interval", "profile full"], "seconds"].sum()
    assert stages.loc["position stages", "seconds"] == pytest.approx(total)
    cpu = stages.loc[["ingest", "constant", "profile interval", "profile full"], "cpu_s"].sum()
    assert stages.loc["position stages", "cpu_s"] == pytest.approx(cpu)
    assert len(pd.read_parquet(tmp_path / "w" / "trials" / "trial01.parquet")) == 2400  # 12 s on the 200 Hz grid
    assert cyclic_k(np.array([0.0, 0.5])) == pytest.approx([40.0, 140.0])
