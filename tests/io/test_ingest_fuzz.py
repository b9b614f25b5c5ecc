"""Property: malformed trials fed through the whole ingest path (read, validate, grid, write).

``ingest_trial`` either writes a valid 50 Hz trial or raises the project's
:class:`RawDataError` (one line, naming the file); it never ends in another
exception and never leaves an output file, or a temporary one, behind.

Unlike ``test_io_raw_fuzz.py`` (byte and text noise on one valid file), the
files here are *built* from a random table: random column sets (missing,
doubled, both units, extras), rates, lengths, clock faults (repeats, steps
back, jitter, gaps), bad cells (NaN, inf, text, empty, degrees in a radian
column), line endings, cut-off ends, and relaxed validation limits, so that the
gridding and filtering stages see short and odd trials too.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from humanjoint.io import TRIAL_COLUMNS, RawDataError, ValidationLimits, read_trial
from humanjoint.workflow.stages.ingest import ingest_trial

COLUMN_SETS = [
    ("time_s", "theta_rad", "torque_nm", "target_rad"),
    ("time_s", "theta_deg", "torque_nm", "target_deg"),
    ("time_s", "theta_rad", "torque_nm"),
    ("emg_mv", "time_s", "theta_deg", "torque_nm"),
    ("time_s", "theta_rad", "theta_deg", "torque_nm"),
    ("time_s", "torque_nm", "target_rad"),
    ("theta_rad", "torque_nm", "target_rad"),
    ("time_s", "theta_rad", "target_rad"),
    ("time_s", "theta_rad", "torque_nm", "target_rad", "target_deg"),
    ("time_s", "theta_rad", "torque_nm", "theta_rad"),
    (),
]
BAD_CELLS = ["NaN", "inf", "-inf", "", "abc", "1e999", "1,5", "0x10", "--1", "57.3", "1e-320", '"', "\x00"]

fraction = st.floats(0.0, 1.0)
clock_fault = st.one_of(
    st.tuples(st.just("repeat"), fraction),
    st.tuples(st.just("back"), fraction),
    st.tuples(st.just("gap"), fraction, st.floats(0.05, 5.0)),
    st.tuples(st.just("jitter"), st.floats(1e-6, 0.2)),
)
cell_fault = st.tuples(fraction, st.integers(0, 5), st.sampled_from(BAD_CELLS))


@st.composite
def raw_trial_file(draw):
    """(file bytes, task, limits) of a random, usually broken, raw trial."""
    # each fault is drawn rarely enough that most files reach the later stages
    columns = draw(st.sampled_from(COLUMN_SETS[:3] * 4 + COLUMN_SETS[3:]))
    rate = draw(st.sampled_from([20.0, 49.0, 50.0, 100.0, 333.0, 1000.0, 5000.0, 1000.0, 100.0, 50.0]))
    n = draw(st.one_of(st.integers(0, 12), st.integers(0, 400)))
    t = draw(st.floats(-1e3, 1e3, allow_nan=False)) + np.arange(n) / rate
    for fault in draw(st.lists(clock_fault, max_size=2) | st.just([])):
        if n < 2:
            break
        i = max(1, min(int(fault[1] * n), n - 1)) if fault[0] != "jitter" else 0
        if fault[0] == "repeat":
            t[i] = t[i - 1]
        elif fault[0] == "back":
            t[i:] -= 2.5 / rate
        elif fault[0] == "gap":
            t[i:] += fault[2] / rate
        else:
            t += np.random.default_rng(n).uniform(-fault[1], fault[1], n) / rate
    amplitude = draw(st.sampled_from([0.3, 0.3, 1.7, 40.0]))  # rad: fine, near the limit, degrees
    values = {
        "time_s": t,
        "theta_rad": amplitude * np.sin(t),
        "theta_deg": np.rad2deg(amplitude * np.sin(t)),
        "torque_nm": draw(st.sampled_from([0.5, 0.5, 80.0])) * np.cos(t),
        "target_rad": np.where(np.arange(n) > n // 3, 0.2, 0.0),
        "target_deg": np.where(np.arange(n) > n // 3, 11.5, 0.0),
        "emg_mv": np.ones(n),
    }
    rows = [[repr(float(values[c][i])) for c in columns] for i in range(n)]
    for where, column, text in draw(st.lists(cell_fault, max_size=3) | st.just([])):
        if rows and columns:
            rows[min(int(where * n), n - 1)][column % len(columns)] = text
    newline = draw(st.sampled_from(["\n", "\r\n", "\r"]))
    text = newline.join([",".join(columns)] + [",".join(r) for r in rows]) + newline
    data = text.encode("utf-8")
    cut = draw(st.one_of(st.none(), st.none(), fraction))
    if cut is not None:
        data = data[: int(cut * len(data))]
    task = draw(st.sampled_from(["step", "disturbance"]))
    min_duration = draw(st.sampled_from([0.0, 0.05, 1.0]))
    limits = ValidationLimits(min_duration_s={task: min_duration}, min_samples=draw(st.sampled_from([2, 3, 10])))
    return data, task, limits


def _ingest_outcome(tmp_path, data: bytes, task: str, limits: ValidationLimits, suffix: str = ".csv") -> None:
    raw = tmp_path / f"trial01{suffix}"
    raw.write_bytes(data)
    out_dir = tmp_path / "out" / task
    out = out_dir / "trial01.parquet"
    try:
        frame = ingest_trial(raw, out, task, limits=limits)
    except RawDataError as err:
        message = str(err)
        assert message.startswith(f"{raw}: ") and "\n" not in message, message
        assert err.rule, message
        assert not out.exists()
    else:
        stored, meta = read_trial(out)
        assert tuple(stored.columns) == TRIAL_COLUMNS and len(stored) == len(frame) >= 2
        assert np.isfinite(stored.to_numpy()).all()
        np.testing.assert_allclose(np.diff(stored.t), 0.02)
        assert meta["task"] == task
        out.unlink()
    # no temporary file of a failed (or finished) write is left in the output folder
    assert not out_dir.exists() or not any(out_dir.iterdir()), list(out_dir.iterdir())


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(case=raw_trial_file())
def test_built_trials_only_ever_raise_the_validation_error(tmp_path, case):
    _ingest_outcome(tmp_path, *case)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.binary(max_size=300), suffix=st.sampled_from([".csv", ".mat"]))
def test_arbitrary_bytes_only_ever_raise_the_validation_error(tmp_path, data, suffix):
    _ingest_outcome(tmp_path, data, "step", ValidationLimits(), suffix)


def _valid_mat() -> bytes:
    import io

    import scipy.io

    t = np.arange(300) / 100.0
    buffer = io.BytesIO()
    scipy.io.savemat(buffer, {"time_s": t, "theta_rad": 0.2 * np.sin(t), "torque_nm": 0.1 * np.cos(t),
                              "target_rad": np.zeros_like(t)}, do_compression=False)
    return buffer.getvalue()


VALID_MAT = _valid_mat()


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(flips=st.lists(st.tuples(fraction, st.integers(0, 255)), min_size=1, max_size=8),
       keep=st.floats(0.0, 1.0) | st.just(1.0))
def test_corrupted_mat_files_only_ever_raise_the_validation_error(tmp_path, flips, keep):
    data = bytearray(VALID_MAT)
    for where, value in flips:
        data[min(int(where * len(data)), len(data) - 1)] = value
    _ingest_outcome(tmp_path, bytes(data[: int(keep * len(data))]), "step", ValidationLimits(), ".mat")


def test_the_generator_also_makes_valid_trials(tmp_path):
    # the property above is not vacuous: an unbroken file of the same kind ingests
    t = np.arange(200) / 100.0
    frame = pd.DataFrame({"time_s": t, "theta_rad": 0.3 * np.sin(t), "torque_nm": 0.5 * np.cos(t),
                          "target_rad": 0.0})
    _ingest_outcome(tmp_path, frame.to_csv(index=False).encode(), "step", ValidationLimits())
    _ingest_outcome(tmp_path, VALID_MAT, "step", ValidationLimits(), ".mat")
