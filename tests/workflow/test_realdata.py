"""The real-data example end to end: five stationary ankle trials of a person (config/examples/reklab_ankle.yaml).

The workflow builds them alone, in a scratch directory, fetching the published
file as the example says, from a local HTTP server of its shared copy (rule
fetch_raw; the real URL needs network this test does not assume) and reading
its nldat objects; the test then checks the targets against an ordinary
least-squares fit of each whole trial that it computes itself from the CSV
copies of the same trials (a test fixture only) (the recipe of the recordings' own notes:
4th-order zero-phase low-pass at 40 Hz at 1 kHz, central differences,
torque = K (theta - mean theta) + B omega + I alpha + T0).
"""

from __future__ import annotations

import functools
import http.server
import os
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from scipy import signal

pytestmark = pytest.mark.workflow

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "config" / "examples" / "reklab_ankle.yaml"
#: the shared copy of the recordings (HUMANJOINT_REALDATA names another copy of the same directory)
RAW = Path(os.environ.get("HUMANJOINT_REALDATA", REPO / "../shared/realdata/reklab_ankle_stationary")).resolve()


def least_squares_K(path: Path) -> float:
    frame = pd.read_csv(path)
    fs = 1.0 / np.median(np.diff(frame.time_s))
    b, a = signal.butter(4, 40.0, fs=fs)
    theta = signal.filtfilt(b, a, frame.theta_rad.to_numpy())
    torque = signal.filtfilt(b, a, frame.torque_nm.to_numpy())
    omega = np.gradient(theta, 1 / fs)
    alpha = np.gradient(omega, 1 / fs)
    X = np.column_stack([theta - theta.mean(), omega, alpha, np.ones_like(theta)])
    return float(np.linalg.lstsq(X, torque, rcond=None)[0][0])


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    if not RAW.is_dir():
        pytest.skip("the shared real recordings are not beside the repository")
    workdir = tmp_path_factory.mktemp("reklab")
    config = yaml.safe_load(EXAMPLE.read_text())
    spec = config["subjects"]["RK1"]["recordings"]["position"]
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(RAW / "original"))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    spec["url"] = f"http://127.0.0.1:{httpd.server_address[1]}/{spec['file']}"
    (workdir / "config").mkdir()
    (workdir / "config" / "config.yaml").write_text(yaml.safe_dump(config))
    try:
        result = subprocess.run([sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile"), "-d",
                                 str(workdir), "--cores", "2"], capture_output=True, text=True, cwd=workdir)
    finally:
        httpd.shutdown()
        thread.join()
    assert result.returncode == 0, result.stderr[-3000:]
    assert (workdir / config["subjects"]["RK1"]["raw_dir"] / spec["file"]).is_file()  # fetched, then read
    return workdir


def test_the_targets_against_an_independent_least_squares_fit(built):
    table = pd.read_csv(built / "results/tables/position_trials.csv")
    assert list(table.trial) == [1, 2, 3, 4, 5] and not table.synthetic.any()
    independent = np.array([least_squares_K(RAW / "position" / f"trial{n:02d}.csv") for n in table.trial])
    np.testing.assert_allclose(table.K_ols, independent, rtol=0.01)  # the pipeline's OLS is the same fit
    constants = pd.read_csv(built / "results/constant/RK1.csv").set_index("trial").loc[table.trial]
    plain = ~constants.reflex.to_numpy(dtype=bool)  # the trials whose fit holds no reflex pathway (the verdict's)
    assert plain.any() and np.all(np.abs(table.K[plain] / independent[plain] - 1) < 0.05)  # the constant K
    # measured, not a known answer (docs/methods/position.md): the pathway under plantarflexor contraction
    # (trials 1, 2) is a reflex by held-out torque; trial 4's delay sits on its bound
    assert constants.loc[[1, 2], "reflex_decided"].eq("on").all() and constants.loc[4, "reflex_decided"] != "on"
    assert np.all(np.abs(table.k_full_median / table.K - 1) < 0.05)  # the full k(t)'s median, about its trial's K
    assert np.all(table.k_full_iqr_pct[plain] < 25)  # flat after the first second
    # with the pathway the k of trial 1 is half the size and its IQR 26 % of it, over the 25 % target: the measured
    # shortfall docs/methods/position.md states; this guards it from growing
    assert np.all(table.k_full_iqr_pct < 30)
    # measured: every trial's k(t) is flat within its own band (the trial's K inside it on 89-99 % of the samples),
    # trial 1's spread too; a k(t) that moved by more than its band would hold K on far fewer
    assert np.all(table.K_in_band > 0.85)
    assert np.all((table.vaf > 50) & (table.vaf < 100))  # intrinsic impedance only: not all of the torque
    assert np.all(table.vaf_added_by_reflex > 0)  # the reflex pathway explains part of the rest
    relation = pd.read_csv(built / "results/tables/position_background.csv")
    assert relation.trials.tolist() == [5] and np.isfinite(relation.r_K_absT0).all()


def test_every_stage_wrote_its_files_in_the_contracts_form(built):
    trial = pd.read_parquet(built / "results/trials/RK1/position/trial01.parquet")
    assert {"t", "theta", "target", "torque"} <= set(trial.columns) and len(trial) == 12000
    np.testing.assert_allclose(np.diff(trial.t), 0.005)
    constants = pd.read_csv(built / "results/constant/RK1.csv")
    assert {"K", "B", "I", "T0", "K_stderr", "I_stderr", "T0_stderr", "vaf"} <= set(constants.columns)
    assert (constants.status == "ok").all() and constants.I.nunique() == 1
    profile = pd.read_parquet(built / "results/profiles/RK1/position/trial03.full.parquet")
    assert {"t", "k", "B", "torque_model", "torque_data", "k_lo", "k_hi"} <= set(profile.columns)
    assert len(profile) == 12000 and (profile.k_lo <= profile.k_hi).all()
    summary = pd.read_csv(built / "results/profiles/summary.csv")
    assert set(summary.task) == {"position"} and (summary.status == "ok").all() and len(summary) == 10
    performance = pd.read_csv(built / "results/models/reklab_ankle/performance.csv")
    assert {"subject", "trial", "train", "sse_const", "sse_law", "improvement", "vaf_const", "vaf_law"} <= set(
        performance.columns) and len(performance) == 5
    validation = pd.read_csv(built / "results/validation/position/reklab_ankle.csv")
    assert (validation.strategy == "leave_one_out").sum() == 5
    for name in ("stiffness_angle", "stiffness_torque", "torque", "profile", "frf"):
        assert (built / f"results/figures/position/RK1_position_{name}.png").stat().st_size > 10_000
    text = (built / "results/summary.md").read_text()
    assert "## Imposed-position trials: measured subjects" in text and "synthetic subjects (recovery" not in text
    log = (built / "results/logs/profiles/RK1.log").read_text()  # the subject's one profile job
    assert "the whole trial (60 s at 200 Hz) analysed" in log
