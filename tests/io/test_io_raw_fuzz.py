"""Property: a malformed file yields a RawTrial or a RawDataError, never another exception."""

from __future__ import annotations

import io

import numpy as np
import pytest
import scipy.io
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from humanjoint.io import RawDataError, RawTrial, ValidationLimits, read_raw_trial

# 60 rows at 50 Hz: 1.2 s, a valid step trial under the default limits.
_T = np.arange(60) / 50.0
VALID_CSV = "time_s,theta_rad,torque_nm,target_rad,emg_mv\n" + "".join(
    f"{t:.2f},{0.2 * np.sin(t):.6f},{0.1 * np.cos(t):.6f},{0.3 if t >= 0.5 else 0.0},{t * 3:.3f}\n" for t in _T
)
TOKENS = ["NaN", "nan", "inf", "-inf", "", "NA", "null", "1e999", "0x1F", "1,5", '"', "\r", "\n", "\x00", "é", " "]

fraction = st.floats(min_value=0.0, max_value=1.0)
garbage = st.text(alphabet=st.sampled_from(list(',.-+eE0123456789naiNf "\r\n\t;xé\x00')), max_size=8)
mutation = st.one_of(
    st.tuples(st.just("delete"), fraction, st.integers(1, 12)),
    st.tuples(st.just("insert"), fraction, garbage),
    st.tuples(st.just("swap"), fraction, fraction),
    st.tuples(st.just("duplicate"), fraction),
    st.tuples(st.just("truncate"), fraction),
    st.tuples(st.just("token"), fraction, st.integers(0, 4), st.sampled_from(TOKENS)),
)


def _mutate(text: str, op: tuple) -> str:
    kind = op[0]
    if kind == "delete":
        at = int(op[1] * len(text))
        return text[:at] + text[at + op[2] :]
    if kind == "insert":
        at = int(op[1] * len(text))
        return text[:at] + op[2] + text[at:]
    if kind == "truncate":
        return text[: int(op[1] * len(text))]
    lines = text.split("\n")
    i = min(int(op[1] * len(lines)), len(lines) - 1)
    if kind == "swap":
        j = min(int(op[2] * len(lines)), len(lines) - 1)
        lines[i], lines[j] = lines[j], lines[i]
    elif kind == "duplicate":
        lines.insert(i, lines[i])
    else:  # replace one field by a token
        fields = lines[i].split(",")
        fields[min(op[2], len(fields) - 1)] = op[3]
        lines[i] = ",".join(fields)
    return "\n".join(lines)


def _check_outcome(path, task: str, limits: ValidationLimits) -> None:
    try:
        raw = read_raw_trial(path, task, limits)
    except RawDataError as err:
        message = str(err)
        assert message.startswith(f"{path}: ") and "\n" not in message
        return
    assert isinstance(raw, RawTrial)
    for values in (raw.time_s, raw.theta_rad, raw.torque_nm, raw.target_rad):
        assert values.size == raw.n_samples and np.all(np.isfinite(values))
    assert np.all(np.diff(raw.time_s) > 0)
    assert raw.n_samples >= limits.min_samples
    assert np.all(np.abs(raw.theta_rad) <= limits.max_abs_theta_rad)


def test_the_unmutated_file_is_valid(tmp_path):
    path = tmp_path / "trial01.csv"
    path.write_text(VALID_CSV)
    assert read_raw_trial(path, "step").n_samples == 60


@pytest.fixture(scope="module")
def fuzz_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz")


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(ops=st.lists(mutation, min_size=1, max_size=4), task=st.sampled_from(["step", "disturbance"]))
def test_mutated_csv_text_never_raises_anything_else(fuzz_dir, ops, task):
    text = VALID_CSV
    for op in ops:
        text = _mutate(text, op)
    path = fuzz_dir / "trial01.csv"
    path.write_text(text, encoding="utf-8", newline="")
    _check_outcome(path, task, ValidationLimits(min_duration_s={"disturbance": 1.0}))


@settings(max_examples=100, deadline=None)
@given(data=st.binary(max_size=200), where=fraction, cut=st.booleans())
def test_mutated_csv_bytes_never_raise_anything_else(fuzz_dir, data, where, cut):
    raw = VALID_CSV.encode()
    at = int(where * len(raw))
    raw = raw[:at] + data + (b"" if cut else raw[at:])
    path = fuzz_dir / "trial02.csv"
    path.write_bytes(raw)
    _check_outcome(path, "step", ValidationLimits())


def _valid_mat() -> bytes:
    buffer = io.BytesIO()
    scipy.io.savemat(
        buffer,
        {"time_s": _T, "theta_rad": 0.2 * np.sin(_T), "torque_nm": 0.1 * np.cos(_T), "target_rad": np.zeros_like(_T)},
    )
    return buffer.getvalue()


VALID_MAT = _valid_mat()


@settings(max_examples=100, deadline=None)
@given(
    flips=st.lists(st.tuples(fraction, st.integers(0, 255)), min_size=1, max_size=6),
    keep=st.floats(min_value=0.0, max_value=1.0) | st.just(1.0),
)
def test_corrupted_mat_never_raises_anything_else(fuzz_dir, flips, keep):
    data = bytearray(VALID_MAT)
    for where, value in flips:
        data[min(int(where * len(data)), len(data) - 1)] = value
    path = fuzz_dir / "trial03.mat"
    path.write_bytes(bytes(data[: int(keep * len(data))]))
    _check_outcome(path, "step", ValidationLimits())
