"""Plumbing for the workflow's rule scripts: logging to the rule's log file."""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import sys
import time
import traceback
from pathlib import Path


@contextlib.contextmanager
def logged(log_path, name: str = "humanjoint"):
    """Send logging, stdout and stderr of a rule script to ``log_path``.

    A failure is written to the log, one line first (the error message, which
    names the file and rule broken) and the traceback after, then re-raised so
    that the job fails and Snakemake removes its outputs.

    SIGTERM (``scancel``, a killed Snakemake job) ends the script by an
    exception, like Ctrl-C does, so that writers still remove their temporary
    files (:mod:`humanjoint.workflow.atomic`) and the log says why the job stopped.
    """
    log_path = Path(log_path)
    log_path.parent.mkdir(parents=True, exist_ok=True)
    with open(log_path, "w") as stream:
        handler = logging.StreamHandler(stream)
        handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
        root = logging.getLogger()
        root.addHandler(handler)
        root.setLevel(logging.INFO)
        start = time.perf_counter()
        threads = {v: os.environ.get(v) for v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}
        logging.getLogger(name).info("thread settings %s", threads)
        with contextlib.redirect_stdout(stream), contextlib.redirect_stderr(stream), _terminate_as_exit():
            try:
                yield logging.getLogger(name)
            except BaseException as exc:
                stream.write(f"ERROR: {type(exc).__name__}: {exc}\n")
                traceback.print_exc(file=stream)
                stream.flush()
                # the one-line reason also goes to the terminal Snakemake shows
                print(f"ERROR: {type(exc).__name__}: {exc}", file=sys.__stderr__)
                raise
            finally:
                logging.getLogger(name).info("done in %.2f s", time.perf_counter() - start)
                root.removeHandler(handler)


@contextlib.contextmanager
def _terminate_as_exit():
    """Turn SIGTERM into SystemExit inside the block (main thread only; elsewhere a no-op)."""

    def stop(signum, frame):
        raise SystemExit(f"terminated by {signal.Signals(signum).name}")

    try:
        previous = signal.signal(signal.SIGTERM, stop)
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
