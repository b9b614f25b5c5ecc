"""The one-line error message of RawDataError."""

from __future__ import annotations

import pickle

import pytest

from humanjoint.io import ConfigError, RawDataError


@pytest.mark.parametrize(
    "line,column,expected",
    [
        (7, "theta_rad", "data/t.csv: line 7, column theta_rad: bad value"),
        (None, "theta_rad", "data/t.csv: column theta_rad: bad value"),
        (3, None, "data/t.csv: line 3: bad value"),
        (None, None, "data/t.csv: bad value"),
    ],
)
def test_message_leaves_out_missing_parts(line, column, expected):
    err = RawDataError("data/t.csv", "bad value", line=line, column=column)
    assert str(err) == expected
    assert (err.path, err.rule, err.line, err.column) == ("data/t.csv", "bad value", line, column)


def test_message_is_one_line_and_error_is_a_value_error():
    err = RawDataError("t.csv", "first\nsecond")
    assert str(err) == "t.csv: first second"
    assert isinstance(err, ValueError)
    assert issubclass(ConfigError, ValueError)


def test_error_survives_pickling():
    err = pickle.loads(pickle.dumps(RawDataError("t.csv", "rule", 4, "time_s")))
    assert (err.path, err.rule, err.line, err.column) == ("t.csv", "rule", 4, "time_s")
    assert str(err) == "t.csv: line 4, column time_s: rule"
