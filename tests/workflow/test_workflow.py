"""End to end: the workflow on a tiny synthetic cohort, in a scratch directory."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from humanjoint.io import TRIAL_COLUMNS, read_trial
from humanjoint.nmm import NMMParams
from humanjoint.workflow.plan import subject_rule

pytestmark = pytest.mark.workflow

REPO = Path(__file__).resolve().parents[2]
SNAKEMAKE = [sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile")]

TINY = {
    "synthetic": {"disturbance_duration_s": 20.0},
    "sensitivity": {"trials": [{"subject": "T1", "trial": 1}],
                    "gain": {"min": 0.25, "max": 40, "n": 5, "spacing": "log"},
                    "damping": {"min": 0.05, "max": 2, "n": 5, "spacing": "log"},
                    "stiffness": {"min": -1, "max": 20, "n": 5}},
    "models": {"model1": {"train": [{"subject": "T1", "trial": 1}]}},
    "subjects": {
        "T1": {
            "height_m": 1.7,
            "mass_kg": 65,
            "synthetic": {"trials": {"step": 1, "disturbance": 1}, "law": {"1": 1.2, "D^2": 1.0}},
        }
    },
}


def run(workdir: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([*SNAKEMAKE, "-d", str(workdir), *args], capture_output=True, text=True, cwd=workdir)


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("tiny")
    (workdir / "config").mkdir()
    (workdir / "config" / "config.yaml").write_text(yaml.safe_dump(TINY))
    result = run(workdir, "--cores", "2")
    assert result.returncode == 0, result.stderr[-3000:]
    return workdir


def test_builds_50hz_trials(built):
    frame, meta = read_trial(built / "results/trials/T1/disturbance/trial01.parquet")
    assert tuple(frame.columns) == TRIAL_COLUMNS
    assert len(frame) == 1000
    np.testing.assert_allclose(np.diff(frame.t), 0.02)
    assert meta["synthetic"] is True and meta["subject"] == "T1"
    # one ingest job for the subject's two trials
    assert (built / "results/benchmarks/ingest/T1.tsv").exists()
    assert "trial01.parquet: 1000 samples" in (built / "results/logs/ingest/T1.log").read_text()


def test_builds_constants_sweep_and_figures(built):
    fits = pd.read_csv(built / "results/constant/T1.csv")
    assert {"task", "trial", "K", "B", "sse", "status", "K_stderr", "nfev"} <= set(fits.columns)
    assert list(zip(fits.task, fits.trial)) == [("disturbance", 1), ("step", 1)]
    assert (fits.status == "ok").all() and np.isfinite(fits.sse).all()
    nmm = NMMParams.load(built / "results/constant/T1_nmm.json")
    assert nmm.height_m == 1.7 and nmm.mass_kg == 65
    np.testing.assert_allclose(fits.B, nmm.B0)
    sweep = pd.read_csv(built / "results/sensitivity/T1_trial01.csv")
    assert sweep.groupby("parameter").size().to_dict() == {"damping": 5, "gain": 5, "stiffness": 5}
    for n in ("2_5", "2_6", "2_7", "3_1", "3_2", "3_3"):
        assert (built / f"results/figures/fig{n}.png").stat().st_size > 10_000
    assert "no step trials" not in (built / "results/logs/constant/T1.log").read_text()
    assert (built / "results/benchmarks/sensitivity/T1_trial01.tsv").exists()


def test_builds_a_law_its_tables_and_figure(built, tmp_path):
    model = built / "results/models/model1"
    coefficients = pd.read_csv(model / "coefficients.csv")
    assert {"term", "coefficient", "stderr", "unit"} <= set(coefficients.columns) and "1" in set(coefficients.term)
    performance = pd.read_csv(model / "performance.csv")
    assert {"subject", "trial", "train", "sse_const", "sse_law", "improvement", "status"} <= set(performance.columns)
    assert performance.train.tolist() == [True] and performance.status.tolist() == ["ok"]
    np.testing.assert_allclose(performance.improvement, 1 - performance.sse_law / performance.sse_const)
    assert len(pd.read_csv(model / "step.csv")) == 1
    assert set(pd.read_csv(model / "recovery.csv").role) <= {"found", "missed", "extra"}
    for n in (1, 2, 5):
        assert (built / f"results/tables/table5_{n}.csv").exists() and (built / f"results/tables/table5_{n}.md").exists()
    assert not (built / "results/tables/table5_4.csv").exists()  # no combined model in this config
    assert (built / "results/figures/fig5_2.png").stat().st_size > 10_000
    # law.json is what `humanjoint simulate --law` reads (docs/model.md, "Command line")
    inputs = tmp_path / "inputs.csv"
    frame, _ = read_trial(built / "results/trials/T1/disturbance/trial01.parquet")
    pd.DataFrame({"time_s": frame.t, "torque_nm": frame.D, "target_rad": frame.target}).to_csv(inputs, index=False)
    out = tmp_path / "out.csv"
    cli = subprocess.run([sys.executable, "-m", "humanjoint.cli", "simulate", "--subject",
                          str(built / "results/constant/T1_nmm.json"), "--inputs", str(inputs), "--out", str(out),
                          "--law", str(model / "law.json")], capture_output=True, text=True)
    assert cli.returncode == 0, cli.stderr
    assert pd.read_csv(out).k.std() > 0


def dry_run_subjects(text: str, names) -> set[str]:
    """The subjects whose own jobs a dry run lists: by the wildcard ``subject`` or by a subject's rule name."""
    found = set()
    for rule, body in re.findall(r"^(?:local)?rule (\w+):\n((?:    .*\n)*)", text, flags=re.M):
        found |= set(re.findall(r"subject=([\w-]+)", body))
        found |= {s for s in names for stage in ("ingest", "profiles") if rule == subject_rule(stage, s)}
    return found


def test_adding_a_subject_reruns_no_job_of_another(built):
    extra = built / "extra.yaml"
    extra.write_text(yaml.safe_dump({"subjects": {"T2": {"height_m": 1.8, "mass_kg": 80,
                                                        "synthetic": {"trials": {"step": 1}}}}}))
    result = run(built, "-n", "--configfile", "config/config.yaml", str(extra))
    assert result.returncode == 0, result.stderr[-3000:]
    out = result.stdout + result.stderr
    assert "rule ingest_T2:" in out and "rule profiles_T1:" not in out
    assert dry_run_subjects(out, ("T1", "T2")) == {"T2"}


def test_every_job_times_its_science_and_only_the_kernel_jobs_compile(built):
    root = built / "results" / "benchmarks"
    jobs = [p for p in root.rglob("*.tsv") if p.relative_to(root).parts[0] != "summary"]
    assert len(jobs) >= 20
    for tsv in jobs:
        record = json.loads(tsv.with_suffix(".json").read_text())  # beside its benchmark (runner.timing_path)
        assert record["ok"] and 0 < record["stage_s"] < 300 and 0 < record["startup_s"] < 60, tsv
        if tsv.parent.name != "kernels":
            assert record["compiled"] == [], f"{tsv}: compiled {record['compiled']} (not done by rule kernels)"
    kernels = json.loads((root / "kernels" / "jacobian.compiled.json").read_text())["kernels"]
    assert kernels["jacobian_kernel"]["signatures"]
    summary = pd.read_csv(root / "summary.csv").set_index("stage")
    assert summary.loc["total", "jobs"] == len(jobs)
    assert summary.loc["total", "stage_s_total"] <= summary.loc["total", "wall_s_total"]
    assert summary.loc["total", "kernels_compiled"] == summary.loc["kernels", "kernels_compiled"]


def test_a_broken_raw_file_fails_its_subjects_ingest_job(built, tmp_path):
    raw = tmp_path / "P9"
    (raw / "step").mkdir(parents=True)
    lines = ["time_s,theta_rad,torque_nm,target_rad"] + [f"{i / 1000},0.0,0.0,0.1" for i in range(3000)]
    (raw / "step" / "trial01.csv").write_text("\n".join(lines) + "\n")
    lines[1500] = "1.499,nan,0.0,0.1"
    (raw / "step" / "trial02.csv").write_text("\n".join(lines) + "\n")
    extra = built / "real.yaml"
    extra.write_text(yaml.safe_dump({"subjects": {"P9": {"height_m": 1.7, "mass_kg": 70, "raw_dir": str(raw)}}}))
    result = run(built, "--cores", "2", "--keep-going", "--configfile", "config/config.yaml", str(extra))
    assert result.returncode != 0
    # the subject's one ingest job tried both trials, named the broken one, and wrote neither
    assert not (built / "results/trials/P9/step/trial01.parquet").exists()
    assert not (built / "results/trials/P9/step/trial02.parquet").exists()
    log = (built / "results/logs/ingest/P9.log").read_text()
    assert "trial02.csv: line 1501, column theta_rad" in log
    assert "ERROR: RawDataError:" in log and "trial01.csv" not in log.split("ERROR: RawDataError:")[1].splitlines()[0]


def test_the_true_constants_check_refits_a_built_subjects_profiles_with_both_constant_sets(built):
    """humanjoint.benchmark.true_constants on the tiny build: both constant sets are the files' own, and each
    profile is scored against the written truth."""
    from humanjoint.benchmark.true_constants import compare

    scores, constants = compare(built / "results", "T1", config_path=built / "config" / "config.yaml")
    truth = json.loads((built / "results/synthetic/T1/truth/subject.json").read_text())["nmm"]
    fitted = json.loads((built / "results/constant/T1_nmm.json").read_text())
    assert constants["true"].to_dict() == {k: truth[k] for k in constants.index}
    assert constants["fitted"].to_dict() == {k: fitted[k] for k in constants.index}
    assert sorted(scores.constants) == ["fitted", "true"] and (scores.status == "ok").all()
    assert scores[["corr", "rms_over_sd", "coverage"]].notna().all().all()
    with pytest.raises(SystemExit, match="no disturbance trials"):
        compare(built / "results", "T1", trials=[9], config_path=built / "config" / "config.yaml")
