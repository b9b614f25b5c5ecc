"""The published real file fetched by the workflow (humanjoint/workflow/fetch.py, rule fetch_raw), served here from a
local HTTP server: the file arrives pinned by its SHA-256, is read as the nldat objects the example names, and
without a server the job stops with one line saying which file to put where."""

from __future__ import annotations

import functools
import http.server
import json
import os
import subprocess
import sys
import threading
from pathlib import Path

import pytest
import yaml

from humanjoint.workflow.fetch import FetchError, fetch, sha256_of

REPO = Path(__file__).resolve().parents[2]
ORIGINAL = (REPO / "../shared/realdata/reklab_ankle_stationary/original").resolve()
EXAMPLE = REPO / "config" / "examples" / "reklab_ankle.yaml"
UNREACHABLE = "http://127.0.0.1:9/experimental_data.mat"  # the discard port: nothing listens
RECORD = "results/raw/RK1_position.fetched.json"  # rule fetch_raw's output for the example's recording


def snakemake(workdir: Path, *targets: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile"), "-d", str(workdir),
                           "--cores", "1", *targets], capture_output=True, text=True, cwd=workdir)


def example_recording() -> dict:
    return yaml.safe_load(EXAMPLE.read_text())["subjects"]["RK1"]["recordings"]["position"]


class Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@pytest.fixture(scope="module")
def server():
    """A local HTTP server of the shared copy of the published file: its base URL."""
    if not (ORIGINAL / "experimental_data.mat").is_file():
        pytest.skip("the shared real recordings are not beside the repository")
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(Quiet, directory=str(ORIGINAL)))
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()
    thread.join()


def test_the_example_pins_the_published_file_by_its_checksum():
    if not (ORIGINAL / "experimental_data.mat").is_file():
        pytest.skip("the shared real recordings are not beside the repository")
    spec = example_recording()
    assert spec["url"].startswith("https://github.com/reklab/reklab_public/raw/")
    assert spec["url"].endswith("/stiffnessID/" + spec["file"])
    assert sha256_of(ORIGINAL / spec["file"]) == spec["sha256"]


def test_a_url_without_its_checksum_is_refused_when_the_configuration_loads():
    from humanjoint.errors import ConfigError
    from humanjoint.workflow.config import validate_schema

    config = yaml.safe_load(EXAMPLE.read_text())
    del config["subjects"]["RK1"]["recordings"]["position"]["sha256"]
    with pytest.raises(ConfigError, match=r"subjects\.RK1\.recordings\.position: url needs sha256 as well"):
        validate_schema(config, REPO / "workflow" / "schemas" / "config.schema.yaml")


def test_a_file_already_there_that_is_not_the_one_pinned_stops_the_load(tmp_path):
    from humanjoint.errors import ConfigError
    from humanjoint.workflow import config as hj

    entry = yaml.safe_load(EXAMPLE.read_text())["subjects"]["RK1"]
    entry["raw_dir"] = str(tmp_path)
    assert hj.subject_trials("RK1", entry)["position"] == [1, 2, 3, 4, 5]  # not there yet: rule fetch_raw gets it
    (tmp_path / "experimental_data.mat").write_bytes(b"an older file")
    with pytest.raises(ConfigError, match=r"subjects\.RK1\.recordings\.position\.sha256: .* is not the file pinned "
                                          r"\(its sha256 is [0-9a-f]{64}\); remove it to fetch it again"):
        hj.subject_trials("RK1", entry)


def test_a_download_is_checked_and_read_as_the_nldat_objects(server, tmp_path):
    from humanjoint.io.raw import read_raw_trial

    spec = example_recording()
    dest = tmp_path / "raw" / spec["file"]
    assert fetch(f"{server}/{spec['file']}", spec["sha256"], dest) == dest
    assert sha256_of(dest) == spec["sha256"] and [p.name for p in dest.parent.iterdir()] == [dest.name]
    raw = read_raw_trial(dest, "position", channels={"theta_rad": "pos1", "torque_nm": "tq1"},
                         record=spec["objects"][3])
    assert raw.rate_hz == pytest.approx(1000.0) and len(raw.time_s) == 60000
    # a file already there with the right checksum is not fetched again (the server is not asked)
    assert fetch(UNREACHABLE, spec["sha256"], dest) == dest


def test_a_file_that_is_not_the_one_pinned_is_refused_and_not_kept(server, tmp_path):
    dest = tmp_path / "experimental_data.mat"
    with pytest.raises(FetchError, match=r"sent a file whose sha256 is c8f08330.*not the pinned 0{64}: put the file"):
        fetch(f"{server}/experimental_data.mat", "0" * 64, dest)
    assert list(tmp_path.iterdir()) == []
    dest.write_bytes(b"not the file")
    with pytest.raises(FetchError, match=r"is there but its sha256 is .*: remove it"):
        fetch(f"{server}/experimental_data.mat", "0" * 64, dest)


def test_without_network_one_line_says_which_file_to_put_where(tmp_path):
    dest = tmp_path / "resources" / "experimental_data.mat"
    with pytest.raises(FetchError) as info:
        fetch(UNREACHABLE, "ab" * 32, dest, timeout_s=5)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"cannot download {UNREACHABLE} (")
    assert message.endswith(f"put the file {UNREACHABLE} (sha256 {'ab' * 32}) at {dest} and run again")
    assert not dest.parent.exists() or list(dest.parent.iterdir()) == []


@pytest.mark.workflow
def test_the_workflow_stops_with_that_line_when_the_file_cannot_be_fetched(tmp_path):
    config = yaml.safe_load(EXAMPLE.read_text())
    config["subjects"]["RK1"]["recordings"]["position"]["url"] = UNREACHABLE
    (tmp_path / "config").mkdir()
    (tmp_path / "config" / "config.yaml").write_text(yaml.safe_dump(config))
    target = "resources/reklab_ankle_stationary/experimental_data.mat"
    result = snakemake(tmp_path, RECORD)
    assert result.returncode != 0
    lines = [line for line in result.stderr.splitlines() if line.startswith("ERROR: FetchError: ")]
    assert lines == [f"ERROR: FetchError: cannot download {UNREACHABLE} (Connection refused): put the file "
                     f"{UNREACHABLE} (sha256 {config['subjects']['RK1']['recordings']['position']['sha256']}) at "
                     f"{target} and run again"], result.stderr[-3000:]
    assert not (tmp_path / target).exists() and not (tmp_path / RECORD).exists()


@pytest.mark.workflow
def test_a_file_put_there_by_hand_is_never_deleted_by_the_workflow(tmp_path):
    """The offline message asks for the file in raw_dir; one copied there with its original date (older than the
    workflow's scripts, which makes Snakemake re-run a script job whose output it is) must be checked and kept,
    also when the record is older than the script, without network."""
    if not (ORIGINAL / "experimental_data.mat").is_file():
        pytest.skip("the shared real recordings are not beside the repository")
    config = yaml.safe_load(EXAMPLE.read_text())
    spec = config["subjects"]["RK1"]["recordings"]["position"]
    spec["url"] = UNREACHABLE
    (tmp_path / "config").mkdir()
    (tmp_path / "config" / "config.yaml").write_text(yaml.safe_dump(config))
    raw = tmp_path / config["subjects"]["RK1"]["raw_dir"] / spec["file"]
    raw.parent.mkdir(parents=True)
    raw.write_bytes((ORIGINAL / spec["file"]).read_bytes())
    old = (REPO / "workflow" / "scripts" / "fetch_raw.py").stat().st_mtime - 86400 * 365
    os.utime(raw, (old, old))
    for run in ("first", "record older than the script"):
        result = snakemake(tmp_path, RECORD)
        assert result.returncode == 0, (run, result.stderr[-3000:])
        assert raw.is_file() and sha256_of(raw) == spec["sha256"], run
        record = json.loads((tmp_path / RECORD).read_text())
        assert record == {"path": str(raw.resolve()), "url": UNREACHABLE, "sha256": spec["sha256"]}, run
        os.utime(tmp_path / RECORD, (old, old))
