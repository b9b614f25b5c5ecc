"""Bad configurations stop the workflow before any job runs, with messages naming the key and what is allowed.

``test_config.py`` covers the schema's basic messages (negative mass, an
unknown key, an unknown task under ``synthetic.trials``, a missing raw_dir);
here: wrong types, ranges the schema cannot express, agreements between keys,
a raw_dir whose layout would silently drop trials, and the same errors from
``snakemake -n``.
"""

from __future__ import annotations

import copy
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from humanjoint.errors import ConfigError
from humanjoint.workflow import config as hj

REPO = Path(__file__).resolve().parents[1]
SCHEMA = REPO / "workflow" / "schemas" / "config.schema.yaml"
DEFAULT = yaml.safe_load((REPO / "config" / "config.yaml").read_text())


def patched(path: str, value):
    cfg = copy.deepcopy(DEFAULT)
    *parents, last = path.split(".")
    node = cfg
    for key in parents:
        node = node.setdefault(key, {})
    node[last] = value
    return cfg


@pytest.mark.parametrize("path,value,message", [
    ("subjects.S1.mass_kg", "heavy", r"subjects\.S1\.mass_kg: 'heavy' is not of type 'number'"),
    ("subjects.S1.mass_kg", -70, r"subjects\.S1\.mass_kg: -70 is less than the minimum of 10"),
    ("subjects.S1.synthetic.trials", {"reach": 2}, r"subjects\.S1\.synthetic\.trials: unknown key\(s\) reach; "
                                                   r"allowed keys: step, disturbance"),
    ("profiles.methods", ["spline"], r"profiles\.methods\.0: 'spline' is not allowed; allowed values: interval, full"),
    ("profiles.k_bounds", [100], r"profiles\.k_bounds: \[100\] has 1 item\(s\); it needs exactly 2 \(\[lower, upper\]\)"),
    ("profiles.optimize_damping", "yes", r"profiles\.optimize_damping: 'yes' is not of type 'boolean'"),
    ("analysis.dt", 0, r"analysis\.dt: 0 is less than or equal to the minimum of 0"),
    ("analysis.limits.min_rate_hz", 20, r"analysis\.limits\.min_rate_hz: 20 is less than the minimum of 50"),
    ("sensitivity.trials", [{"subject": "S2", "trial": "two"}], r"sensitivity\.trials\.0\.trial: 'two' is not of type"),
    ("constant.bounds", {"height_m": [0, 1]}, r"constant\.bounds: 'height_m' is not allowed; allowed values: K0, B0, G"),
    ("synthetic.seed", 1.5, r"synthetic\.seed: 1\.5 is not of type 'integer'"),
])
def test_schema_errors_name_the_key_and_what_is_allowed(path, value, message):
    with pytest.raises(ConfigError, match=message):
        hj.validate_schema(patched(path, value), SCHEMA)


@pytest.mark.parametrize("path,value,message", [
    ("profiles.k_bounds", [100.0, -50.0], r"profiles\.k_bounds: \[100\.0, -50\.0\] must be \[lower, upper\]"),
    ("profiles.B_bounds", [2.0, 2.0], r"profiles\.B_bounds: .* lower < upper"),
    ("constant.bounds.G", [40.0, 0.25], r"constant\.bounds\.G: \[40\.0, 0\.25\] must be \[lower, upper\]"),
    ("synthetic.disturbance_band_hz", [2.0, 0.1], r"synthetic\.disturbance_band_hz: .* lower < upper"),
    ("sensitivity.gain", {"min": 40.0, "max": 0.25, "n": 5, "spacing": "log"},
     r"sensitivity\.gain: min \(40\.0\) must be below max \(0\.25\)"),
    ("sensitivity.stiffness", {"min": -1.0, "max": 20.0, "n": 5, "spacing": "log"},
     r"sensitivity\.stiffness: spacing log needs min > 0, got -1\.0; use spacing linear"),
    ("analysis.filter.cutoff_hz", 30.0, r"analysis\.filter\.cutoff_hz: 30\.0 Hz must lie below 25 Hz"),
    ("profiles.interval_s", 0.04, r"profiles\.interval_s: 0\.04 s is fewer than 3 analysis steps"),
    ("profiles.analysis_s", 30.0, r"profiles\.analysis_s: 30\.0 s is longer than the shortest disturbance trial "
                                  r"ingest accepts \(analysis\.limits\.min_duration_s\.disturbance 20\.0 s\)"),
    ("synthetic.disturbance_duration_s", 10.0, r"synthetic\.disturbance_duration_s: 10\.0 s is shorter than "
                                               r"analysis\.limits\.min_duration_s\.disturbance \(20\.0 s\)"),
    ("subjects.S1.synthetic.law", {"1": 0.9, "theta^2*wobble": 1.0}, r"subjects\.S1\.synthetic\.law: .*wobble"),
])
def test_ranges_and_agreements_between_keys(path, value, message):
    cfg = patched(path, value)
    hj.validate_schema(cfg, SCHEMA)  # each of these passes the schema ...
    with pytest.raises(ConfigError, match=message):  # ... and is caught before any job runs
        hj.check_config(cfg)


def real_subject(tmp_path, files):
    for name in files:
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text("")
    return {"subjects": {"P1": {"height_m": 1.7, "mass_kg": 60, "raw_dir": str(tmp_path)}}}


@pytest.mark.parametrize("files,message", [
    (["step/trial01.csv", "disturbances/trial01.csv"],
     r"subjects\.P1\.raw_dir: folder disturbances/ holds trial files but is not a task; allowed task folders: "
     r"step, disturbance"),
    (["step/trial01.csv", "step/trial2.csv"], r"subjects\.P1\.raw_dir: step/trial2\.csv is not named trialNN\.csv"),
    (["disturbance/trial00.mat"], r"subjects\.P1\.raw_dir: disturbance/trial00\.mat: trial numbers start at 01"),
])
def test_a_raw_dir_that_would_silently_drop_trials(tmp_path, files, message):
    with pytest.raises(ConfigError, match=message):
        hj.check_config(real_subject(tmp_path, files))


def test_other_files_beside_the_trials_are_fine(tmp_path):
    cfg = real_subject(tmp_path, ["step/trial01.csv", "step/notes.txt", "step/trial01_raw.bin", "calibration/a.csv",
                                  "README.md"])
    hj.check_config(cfg)
    assert hj.subject_trials("P1", cfg["subjects"]["P1"]) == {"step": [1], "disturbance": [], "position": []}


@pytest.mark.workflow
def test_snakemake_stops_before_any_job_and_names_every_bad_key(tmp_path):
    (tmp_path / "config").mkdir()
    bad = {"subjects": {"P1": {"height_m": 1.7, "mass_kg": -60, "synthetic": {"trials": {"walk": 1}}}},
           "profiles": {"methods": ["spline"]}}
    (tmp_path / "config" / "config.yaml").write_text(yaml.safe_dump(bad))
    result = subprocess.run([sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile"), "-d", str(tmp_path),
                             "--cores", "1"], capture_output=True, text=True, cwd=tmp_path)
    assert result.returncode != 0
    for line in ("profiles.methods.0: 'spline' is not allowed; allowed values: interval, full, interval_slsqp",
                 "subjects.P1.mass_kg: -60 is less than the minimum of 10",
                 "subjects.P1.synthetic.trials: unknown key(s) walk; allowed keys: step, disturbance"):
        assert line in result.stdout + result.stderr, result.stderr
    assert not (tmp_path / "results").exists()


@pytest.mark.workflow
def test_snakemake_stops_on_a_missing_raw_dir(tmp_path):
    (tmp_path / "config").mkdir()
    cfg = {"subjects": {"P1": {"height_m": 1.7, "mass_kg": 60, "raw_dir": str(tmp_path / "no" / "such")}}}
    (tmp_path / "config" / "config.yaml").write_text(yaml.safe_dump(cfg))
    result = subprocess.run([sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile"), "-d", str(tmp_path),
                             "-n"], capture_output=True, text=True, cwd=tmp_path)
    assert result.returncode != 0
    assert f"subjects.P1.raw_dir: {tmp_path}/no/such is not a directory" in result.stdout + result.stderr
