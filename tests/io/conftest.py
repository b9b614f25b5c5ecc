"""Fixtures for the raw-trial reader and the 50 Hz trial: small CSV builders."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from humanjoint.io import RawDataError, ValidationLimits, read_raw_trial

STEP_HEADER = ("time_s", "theta_rad", "torque_nm", "target_rad")
_UNCHECKED = object()


def trial_lines(
    rate_hz: float = 100.0,
    duration_s: float = 2.0,
    columns: tuple[str, ...] = STEP_HEADER,
    t0: float = 0.0,
) -> list[str]:
    """CSV lines (header first) of a plausible trial; ``lines[k - 1]`` is file line ``k``."""
    n = int(round(rate_hz * duration_s))
    t = t0 + np.arange(n) / rate_hz
    theta = 0.2 * np.sin(2 * np.pi * 0.5 * t)
    values = {
        "time_s": t,
        "theta_rad": theta,
        "theta_deg": np.rad2deg(theta),
        "torque_nm": 0.5 * np.sin(2 * np.pi * 0.3 * t),
        "target_rad": np.where(t - t0 >= 0.5, 0.3, 0.0),
        "target_deg": np.where(t - t0 >= 0.5, np.rad2deg(0.3), 0.0),
        "emg_mv": np.cos(t),
    }
    body = np.column_stack([values[c] for c in columns])
    row = ",".join(["%.9g"] * len(columns))  # one format per line: the ten-minute trial has 600,000
    return [",".join(columns)] + [row % tuple(r) for r in body.tolist()]


@pytest.fixture
def make_lines():
    """The :func:`trial_lines` builder."""
    return trial_lines


@pytest.fixture
def write_csv(tmp_path):
    """Write CSV text, bytes or a list of lines to ``tmp_path / name``; return the path."""

    def write(content: str | bytes | list[str], name: str = "trial01.csv") -> Path:
        if isinstance(content, list):
            content = "\n".join(content) + "\n"
        if isinstance(content, str):
            content = content.encode("utf-8")
        path = tmp_path / name
        path.write_bytes(content)
        return path

    return write


@pytest.fixture
def expect_raw_error():
    """Assert that reading a file raises RawDataError and check what the message names."""

    def check(
        path: Path,
        task: str = "step",
        *,
        rule: tuple[str, ...] | str = (),
        line: object = _UNCHECKED,
        column: object = _UNCHECKED,
        limits: ValidationLimits | None = None,
    ) -> RawDataError:
        with pytest.raises(RawDataError) as info:
            read_raw_trial(path, task, limits or ValidationLimits())
        err = info.value
        message = str(err)
        assert err.path == str(path)
        assert message.startswith(f"{path}: "), message
        assert "\n" not in message
        for fragment in (rule,) if isinstance(rule, str) else rule:
            assert fragment.lower() in err.rule.lower(), message
        if line is not _UNCHECKED:
            assert err.line == line, message
            if line is not None:
                assert f"line {line}" in message
        if column is not _UNCHECKED:
            assert err.column == column, message
            if column is not None:
                assert f"column {column}" in message
        return err

    return check
