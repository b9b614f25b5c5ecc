"""Atomic result files: a writer killed outright leaves a temporary, which the next write of that file removes."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pandas as pd

from humanjoint.workflow.atomic import remove_stale_temporaries, write_csv

SCRIPT = """
import sys, time
from humanjoint.workflow.atomic import replacing

with replacing(sys.argv[1]) as tmp:
    tmp.write_text("half of a result")
    time.sleep(60)
"""


def test_the_next_write_removes_what_a_killed_writer_left(tmp_path):
    out = tmp_path / "summary.csv"
    proc = subprocess.Popen([sys.executable, "-c", SCRIPT, str(out)])
    deadline = time.time() + 60
    while not list(tmp_path.glob(".summary.csv.*")) and time.time() < deadline:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    (left,) = tmp_path.glob(".summary.csv.*")  # nobody could remove it
    other = tmp_path / ".other.csv.1.0123abcd.tmp"  # another file's temporary is not touched
    other.write_text("x")
    write_csv(pd.DataFrame({"a": [1]}), out)
    assert sorted(p.name for p in tmp_path.iterdir()) == [other.name, "summary.csv"]
    assert not left.exists()


def test_a_live_writers_temporary_is_kept(tmp_path):
    out = tmp_path / "t.csv"
    live = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        mine = tmp_path / f".t.csv.{live.pid}.0123abcd.tmp"
        mine.write_text("in progress")
        assert remove_stale_temporaries(out) == []
        assert mine.exists()
    finally:
        live.kill()
        live.wait()
    assert remove_stale_temporaries(out) == [mine]
