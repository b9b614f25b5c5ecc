"""Reading and validating raw trials: every rule of docs/data-formats.md."""

from __future__ import annotations

import dataclasses
import io

import numpy as np
import pytest
import scipy.io

from humanjoint.io import RawDataError, RawTrial, ValidationLimits, read_raw_trial

# ---------------------------------------------------------------------------
# Files that are accepted
# ---------------------------------------------------------------------------


def test_valid_step_csv(write_csv, make_lines):
    path = write_csv(make_lines(rate_hz=100.0, duration_s=2.0, t0=3.0))
    raw = read_raw_trial(path, "step")
    assert isinstance(raw, RawTrial)
    assert raw.path == str(path) and raw.task == "step"
    assert raw.n_samples == 200
    assert raw.rate_hz == pytest.approx(100.0)
    assert raw.duration_s == pytest.approx(2.0)
    assert raw.time_s[0] == pytest.approx(3.0)  # times are kept as recorded
    assert raw.target_rad.max() == pytest.approx(0.3)
    assert raw.theta_rad.dtype == np.float64
    assert not raw.time_s.flags.writeable


def test_extra_columns_are_ignored(write_csv, make_lines):
    lines = make_lines(columns=("emg_mv", "time_s", "theta_rad", "torque_nm", "target_rad"))
    lines = [lines[0] + ",note"] + [line + ",text with words" for line in lines[1:]]
    raw = read_raw_trial(write_csv(lines), "step")
    assert raw.n_samples == 200


def test_disturbance_without_target_has_zero_target(write_csv, make_lines):
    path = write_csv(make_lines(rate_hz=50.0, duration_s=25.0, columns=("time_s", "theta_rad", "torque_nm")))
    raw = read_raw_trial(path, "disturbance")
    assert raw.n_samples == 1250
    assert np.all(raw.target_rad == 0.0)


def test_degrees_are_converted_to_radians(write_csv, make_lines):
    rad = read_raw_trial(write_csv(make_lines(), "rad.csv"), "step")
    deg = read_raw_trial(
        write_csv(make_lines(columns=("time_s", "theta_deg", "torque_nm", "target_deg")), "deg.csv"), "step"
    )
    np.testing.assert_allclose(deg.theta_rad, rad.theta_rad, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(deg.target_rad, rad.target_rad, rtol=1e-8, atol=1e-12)


def test_blank_lines_are_skipped_without_shifting_line_numbers(write_csv, make_lines, expect_raw_error):
    lines = make_lines()
    lines.insert(3, "")  # now file line 4 is blank
    assert read_raw_trial(write_csv(lines, "ok.csv"), "step").n_samples == 200
    lines[9] = lines[9].split(",")[0] + ",NaN,0,0"  # file line 10
    expect_raw_error(write_csv(lines, "bad.csv"), line=10, column="theta_rad", rule="finite")


def test_classic_mac_line_endings_keep_line_numbers(write_csv, make_lines, expect_raw_error):
    lines = make_lines()
    assert read_raw_trial(write_csv("\r".join(lines) + "\r", "ok.csv"), "step").n_samples == 200
    lines[14] = lines[14].split(",")[0] + ",inf,0,0"
    expect_raw_error(write_csv("\r".join(lines), "bad.csv"), line=15, column="theta_rad", rule="'inf'")


def test_latin1_extra_column_name_and_utf8_bom_are_tolerated(write_csv, make_lines):
    lines = [line.encode() for line in make_lines()]
    lines[0] = b"\xef\xbb\xbf" + lines[0] + b",Kraft (N\xb7m)"  # BOM, and a Latin-1 byte
    lines[1:] = [line + b",1" for line in lines[1:]]
    assert read_raw_trial(write_csv(b"\n".join(lines)), "step").n_samples == 200


def test_crlf_line_endings_and_spaces_in_header(write_csv, make_lines):
    lines = make_lines()
    lines[0] = " time_s , theta_rad, torque_nm ,target_rad"
    raw = read_raw_trial(write_csv("\r\n".join(lines) + "\r\n"), "step")
    assert raw.n_samples == 200


# ---------------------------------------------------------------------------
# Values
# ---------------------------------------------------------------------------


def _set_cell(lines: list[str], line: int, column: int, text: str) -> list[str]:
    fields = lines[line - 1].split(",")
    fields[column] = text
    lines[line - 1] = ",".join(fields)
    return lines


def test_nan_value(write_csv, make_lines, expect_raw_error):
    path = write_csv(_set_cell(make_lines(), 7, 1, "NaN"))
    expect_raw_error(path, line=7, column="theta_rad", rule=("'NaN'", "not a finite number"))


def test_inf_value(write_csv, make_lines, expect_raw_error):
    path = write_csv(_set_cell(make_lines(), 12, 2, "-inf"))
    expect_raw_error(path, line=12, column="torque_nm", rule=("'-inf'", "not a finite number"))


def test_empty_cell(write_csv, make_lines, expect_raw_error):
    path = write_csv(_set_cell(make_lines(), 30, 3, ""))
    expect_raw_error(path, line=30, column="target_rad", rule="empty cell")


def test_garbage_text_in_numeric_cell(write_csv, make_lines, expect_raw_error):
    path = write_csv(_set_cell(make_lines(), 44, 0, "0.43s"))
    expect_raw_error(path, line=44, column="time_s", rule=("'0.43s'", "not a number"))


def test_degrees_file_labelled_radians(write_csv, make_lines, expect_raw_error):
    lines = make_lines()
    for k in range(1, len(lines)):
        lines[k] = _set_cell([lines[k]], 1, 1, "15.0")[0]
    err = expect_raw_error(write_csv(lines), line=2, column="theta_rad", rule="plausible")
    assert "is this file in degrees but labelled theta_rad?" in str(err)


def test_target_out_of_range(write_csv, make_lines, expect_raw_error):
    path = write_csv(_set_cell(make_lines(), 100, 3, "30"))
    expect_raw_error(path, line=100, column="target_rad", rule="labelled target_rad")


def test_torque_out_of_range(write_csv, make_lines, expect_raw_error):
    path = write_csv(_set_cell(make_lines(), 5, 2, "500"))
    expect_raw_error(path, line=5, column="torque_nm", rule=("500 N m", "plausible"))


# ---------------------------------------------------------------------------
# Time base
# ---------------------------------------------------------------------------


def test_time_not_strictly_increasing(write_csv, make_lines, expect_raw_error):
    lines = make_lines()
    lines[20] = lines[19]  # line 21 repeats line 20
    expect_raw_error(write_csv(lines), line=21, column="time_s", rule=("not strictly increasing", "line 20"))


def test_time_going_backwards(write_csv, make_lines, expect_raw_error):
    lines = make_lines()
    lines[50], lines[51] = lines[51], lines[50]  # lines 51 and 52 swapped
    expect_raw_error(write_csv(lines), line=52, column="time_s", rule="not strictly increasing")


def test_time_not_uniform(write_csv, make_lines, expect_raw_error):
    path = write_csv(_set_cell(make_lines(), 61, 0, "0.5915"))  # 0.59 expected: a 15 % longer step
    expect_raw_error(path, line=61, column="time_s", rule=("not uniformly sampled", "tolerance 1 %"))


def test_rate_under_50_hz(write_csv, make_lines, expect_raw_error):
    path = write_csv(make_lines(rate_hz=40.0, duration_s=2.0))
    expect_raw_error(path, line=None, column="time_s", rule=("40 Hz", "below the minimum of 50 Hz"))


def test_limits_hold_despite_decimal_round_off(write_csv, make_lines):
    # "0.02"-style time stamps give 1/median(dt) = 49.99999999999996 Hz and
    # 20000 samples at "0.001" give 19.999999999999996 s: both exactly at the limit.
    lines = ["time_s,theta_rad,torque_nm"] + [f"{i * 0.02:.2f},0,0" for i in range(1000)]
    assert read_raw_trial(write_csv(lines, "fifty.csv"), "disturbance").n_samples == 1000
    lines = ["time_s,theta_rad,torque_nm"] + [f"{1200 + i * 0.001:.3f},0,0" for i in range(20000)]
    assert read_raw_trial(write_csv(lines, "twenty.csv"), "disturbance").duration_s == pytest.approx(20.0)


def test_disturbance_shorter_than_20_s(write_csv, make_lines, expect_raw_error):
    path = write_csv(make_lines(rate_hz=100.0, duration_s=19.0, columns=("time_s", "theta_rad", "torque_nm")))
    expect_raw_error(path, "disturbance", column="time_s", rule=("19 s", "shorter than the 20 s required"))


def test_too_few_samples(write_csv, make_lines, expect_raw_error):
    limits = ValidationLimits(min_duration_s={"step": 0.0})
    expect_raw_error(write_csv(make_lines()[:6]), limits=limits, rule=("only 5 samples", "at least 10"))


# ---------------------------------------------------------------------------
# Columns
# ---------------------------------------------------------------------------


def test_missing_time_s(write_csv, make_lines, expect_raw_error):
    path = write_csv(make_lines(columns=("emg_mv", "theta_rad", "torque_nm", "target_rad")))
    expect_raw_error(path, line=1, column="time_s", rule="required column time_s is missing")


def test_missing_torque_nm(write_csv, make_lines, expect_raw_error):
    path = write_csv(make_lines(columns=("time_s", "theta_rad", "target_rad")))
    expect_raw_error(path, line=1, column="torque_nm", rule="required column torque_nm is missing")


def test_no_theta_column(write_csv, make_lines, expect_raw_error):
    path = write_csv(make_lines(columns=("time_s", "torque_nm", "target_rad")))
    expect_raw_error(path, line=1, rule=("theta_rad", "theta_deg", "exactly one"))


def test_both_theta_columns(write_csv, make_lines, expect_raw_error):
    path = write_csv(make_lines(columns=("time_s", "theta_rad", "theta_deg", "torque_nm", "target_rad")))
    expect_raw_error(path, line=1, rule="both theta_rad and theta_deg")


def test_both_target_columns(write_csv, make_lines, expect_raw_error):
    path = write_csv(make_lines(columns=("time_s", "theta_rad", "torque_nm", "target_rad", "target_deg")))
    expect_raw_error(path, line=1, rule="both target_rad and target_deg")


def test_missing_target_on_step_trial(write_csv, make_lines, expect_raw_error):
    path = write_csv(make_lines(columns=("time_s", "theta_rad", "torque_nm")))
    expect_raw_error(path, "step", line=1, rule=("step trial needs a target", "target_rad or target_deg"))


def test_repeated_column_name(write_csv, make_lines, expect_raw_error):
    path = write_csv(make_lines(columns=("time_s", "theta_rad", "torque_nm", "target_rad", "theta_rad")))
    expect_raw_error(path, line=1, column="theta_rad", rule="more than once")


# ---------------------------------------------------------------------------
# Structure
# ---------------------------------------------------------------------------


def test_empty_file(write_csv, expect_raw_error):
    expect_raw_error(write_csv(b""), line=None, column=None, rule="empty (0 bytes)")


def test_header_only(write_csv, make_lines, expect_raw_error):
    expect_raw_error(write_csv(make_lines()[:1]), rule="no data rows")


def test_truncated_last_line(write_csv, make_lines, expect_raw_error):
    text = "\n".join(make_lines())
    last = text.rfind("\n") + 1
    cut = text[: last + text[last:].index(",") + 3]  # "1.99,0." and nothing more
    expect_raw_error(write_csv(cut), line=201, rule=("2 field(s)", "header has 4", "truncated"))


def test_line_with_extra_field(write_csv, make_lines, expect_raw_error):
    lines = make_lines()
    lines[9] = lines[9].replace(".", ",", 1)  # a decimal comma
    expect_raw_error(write_csv(lines), line=10, rule=("5 field(s)", "header has 4"))


def test_unsupported_suffix(write_csv, make_lines, expect_raw_error):
    expect_raw_error(write_csv(make_lines(), "trial01.txt"), rule="unsupported file type '.txt'")


def test_missing_file(tmp_path, expect_raw_error):
    expect_raw_error(tmp_path / "nope.csv", rule="cannot be read")


def test_unknown_task_is_a_value_error(write_csv, make_lines):
    with pytest.raises(ValueError, match="task must be one of"):
        read_raw_trial(write_csv(make_lines()), "reach")


def test_non_utf8_bytes_name_the_line(write_csv, make_lines, expect_raw_error):
    lines = [line.encode() for line in make_lines()]
    lines[4] = lines[4].replace(b"0", b"\xff", 1)
    expect_raw_error(write_csv(b"\n".join(lines)), line=5, rule="not a number")


# ---------------------------------------------------------------------------
# MATLAB files
# ---------------------------------------------------------------------------


def _mat_variables(rate_hz: float = 100.0, duration_s: float = 2.0) -> dict[str, np.ndarray]:
    t = np.arange(int(rate_hz * duration_s)) / rate_hz
    return {
        "time_s": t[:, None],  # MATLAB column vectors
        "theta_deg": 10 * np.sin(t)[:, None],
        "torque_nm": np.zeros((t.size, 1)),
        "target_deg": np.where(t >= 1.0, 5.0, 0.0)[None, :],  # and a row vector
        "subject": np.array(["S1"]),
    }


def test_mat_round_trip(tmp_path):
    path = tmp_path / "trial01.mat"
    variables = _mat_variables()
    scipy.io.savemat(path, variables)
    raw = read_raw_trial(path, "step")
    assert raw.n_samples == 200
    assert raw.rate_hz == pytest.approx(100.0)
    np.testing.assert_allclose(raw.theta_rad, np.deg2rad(variables["theta_deg"].ravel()))
    np.testing.assert_allclose(raw.target_rad, np.deg2rad(variables["target_deg"].ravel()))


def test_compressed_mat_with_other_variables(tmp_path):
    # MATLAB's default -v7 compresses every variable; text and structs are ignored.
    path = tmp_path / "trial01.mat"
    variables = _mat_variables()
    variables["setup"] = {"robot": "KINARM", "gain": 2.0}
    variables["notes"] = np.array([["a", 1]], dtype=object)
    variables["torque_nm"] = variables["torque_nm"].astype(np.int16)
    scipy.io.savemat(path, variables, do_compression=True)
    raw = read_raw_trial(path, "step")
    assert raw.n_samples == 200
    assert raw.torque_nm.dtype == np.float64


def test_mat_text_variable(tmp_path, expect_raw_error):
    path = tmp_path / "trial01.mat"
    variables = _mat_variables()
    variables["torque_nm"] = np.array(["zero"])
    scipy.io.savemat(path, variables)
    expect_raw_error(path, column="torque_nm", rule="char array, not a numeric one")


def test_corrupted_mat_element_raises_instead_of_crashing(tmp_path, expect_raw_error):
    # scipy's compiled reader indexes a table with this type code unchecked and
    # segfaults; the structural check in humanjoint.io._matv5 must catch it first.
    buffer = io.BytesIO()
    scipy.io.savemat(buffer, _mat_variables())
    data = bytearray(buffer.getvalue())
    name = data.index(b"theta_deg")
    assert data[name + 16] == 9  # miDOUBLE tag of the data, after the 16-byte name element
    data[name + 16] = 21
    path = tmp_path / "trial01.mat"
    path.write_bytes(bytes(data))
    expect_raw_error(path, column="theta_deg", rule="unknown element type 21")


def test_mat_without_the_variables(tmp_path, expect_raw_error):
    path = tmp_path / "trial01.mat"
    scipy.io.savemat(path, {"t": np.arange(10.0), "angle": np.zeros(10)})
    expect_raw_error(path, line=None, column="time_s", rule=("required column time_s is missing", "angle, t"))


def test_mat_matrix_variable(tmp_path, expect_raw_error):
    path = tmp_path / "trial01.mat"
    variables = _mat_variables()
    variables["torque_nm"] = np.zeros((200, 2))
    scipy.io.savemat(path, variables)
    expect_raw_error(path, column="torque_nm", rule="must be a vector, got a 200x2 array")


def test_mat_length_mismatch(tmp_path, expect_raw_error):
    path = tmp_path / "trial01.mat"
    variables = _mat_variables()
    variables["torque_nm"] = np.zeros(150)
    scipy.io.savemat(path, variables)
    expect_raw_error(path, column="torque_nm", rule="150 samples but time_s has 200")


def test_mat_nan_names_the_sample(tmp_path, expect_raw_error):
    path = tmp_path / "trial01.mat"
    variables = _mat_variables()
    variables["theta_deg"][41, 0] = np.nan
    scipy.io.savemat(path, variables)
    expect_raw_error(path, line=None, column="theta_deg", rule=("not a finite number", "sample 42"))


def test_corrupt_mat_v73_is_refused_by_name(tmp_path, expect_raw_error):
    # The 128-byte header MATLAB writes in front of a v7.3 (HDF5) file, then no valid HDF5 body.
    header = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Mon Jan 01 00:00:00 2024 HDF5 schema 1.00 ."
    path = tmp_path / "trial01.mat"
    path.write_bytes(header.ljust(116) + b"\0" * 8 + b"\x00\x02IM" + b"\0" * 384 + b"\x89HDF\r\n\x1a\n" + b"\0" * 64)
    expect_raw_error(path, rule="cannot be read as a MATLAB file by mat-io")


def test_mat_v73_is_read(tmp_path):
    import matio

    t = np.arange(3000) / 1000.0
    path = tmp_path / "trial01.mat"
    matio.save_to_mat(str(path), {"time_s": t, "Angle": 0.1 * np.sin(t), "torque_nm": np.cos(t), "Tq": np.cos(t)},
                      version="v7.3")
    trial = read_raw_trial(path, "step", channels={"theta_rad": "Angle", "target_rad": "Tq"})
    assert trial.rate_hz == pytest.approx(1000.0)
    np.testing.assert_allclose(trial.theta_rad, 0.1 * np.sin(t))
    np.testing.assert_allclose(trial.torque_nm, np.cos(t))


def test_mat_garbage(tmp_path, expect_raw_error):
    path = tmp_path / "trial01.mat"
    path.write_bytes(b"time_s,theta_rad\n" * 20)
    expect_raw_error(path, rule="MATLAB")


def test_mat_empty(tmp_path, expect_raw_error):
    path = tmp_path / "trial01.mat"
    path.write_bytes(b"")
    expect_raw_error(path, rule="empty (0 bytes)")


# ---------------------------------------------------------------------------
# Limits
# ---------------------------------------------------------------------------


def test_limits_defaults_are_documented_values():
    limits = ValidationLimits()
    assert limits.min_rate_hz == 50.0
    assert limits.uniform_tolerance == 0.01
    assert limits.max_abs_theta_rad == 1.75
    assert limits.max_abs_torque_nm == 50.0
    assert dict(limits.min_duration_s) == {"disturbance": 20.0, "step": 1.0, "position": 5.0}
    assert limits.min_samples == 10


def test_limits_are_immutable_and_hashable():
    limits = ValidationLimits(min_duration_s={"step": 2.0})
    assert dict(limits.min_duration_s) == {"disturbance": 20.0, "step": 2.0, "position": 5.0}
    assert hash(limits) == hash(ValidationLimits(min_duration_s={"step": 2.0, "disturbance": 20.0}))
    with pytest.raises(TypeError):
        limits.min_duration_s["step"] = 0.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        limits.min_rate_hz = 1.0


@pytest.mark.parametrize(
    "field,value",
    [
        ("min_rate_hz", 0.0),
        ("min_rate_hz", float("nan")),
        ("uniform_tolerance", 0.0),
        ("uniform_tolerance", 1.5),
        ("max_abs_theta_rad", -1.0),
        ("max_abs_torque_nm", "50"),
        ("min_duration_s", {"reach": 1.0}),
        ("min_duration_s", {"step": -1.0}),
        ("min_samples", 1),
        ("min_samples", 2.5),
    ],
)
def test_limits_refuse_bad_values(field, value):
    with pytest.raises(ValueError, match=field):
        ValidationLimits(**{field: value})


def test_relaxed_limits_accept_a_slow_file(write_csv, make_lines):
    limits = ValidationLimits(min_rate_hz=20.0)
    raw = read_raw_trial(write_csv(make_lines(rate_hz=40.0)), "step", limits)
    assert raw.rate_hz == pytest.approx(40.0)


# ---------------------------------------------------------------------------
# Speed
# ---------------------------------------------------------------------------


def test_ten_minute_1khz_trial_reads_whole(write_csv, make_lines):
    # its speed and memory are measured by `humanjoint benchmark ingest`, not asserted here
    path = write_csv(make_lines(rate_hz=1000.0, duration_s=600.0, columns=("time_s", "theta_rad", "torque_nm")))
    raw = read_raw_trial(path, "disturbance")
    assert raw.n_samples == 600_000


def test_raw_data_error_is_value_error():
    assert issubclass(RawDataError, ValueError)
