"""Rule-script plumbing: a job stopped by SIGTERM leaves no temporary file and says why in its log."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

SCRIPT = """
import sys, time
from humanjoint.workflow.atomic import replacing
from humanjoint.workflow.runner import logged

with logged(sys.argv[1]):
    with replacing(sys.argv[2]) as tmp:
        tmp.write_text("half of a result")
        print("writing", flush=True)
        time.sleep(60)
"""


def test_sigterm_mid_write_removes_the_temporary_and_logs_the_reason(tmp_path):
    log, out = tmp_path / "job.log", tmp_path / "out" / "result.csv"
    proc = subprocess.Popen([sys.executable, "-c", SCRIPT, str(log), str(out)])
    deadline = time.time() + 60
    while not (log.exists() and "writing" in log.read_text()) and time.time() < deadline:
        time.sleep(0.05)
    assert any(out.parent.iterdir()), "the temporary file should exist while the job writes"
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=30) == 1
    assert not any(out.parent.iterdir()), list(out.parent.iterdir())
    assert "ERROR: SystemExit: terminated by SIGTERM" in log.read_text()
