"""Bad raw inputs, each through the whole ingest path (``ingest_trial``).

Every case must end in one :class:`RawDataError` whose one-line message names
the file, the line and/or column, and the rule broken -- and leave no output
file (nor a temporary one) behind. ``test_io_raw.py`` checks the reader's rules
one by one; this is the catalogue a user's broken file runs into, end to end.
``python tests/io/test_bad_inputs.py DIR`` prints the message of every case.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
import scipy.io

from humanjoint.io import RawDataError, ValidationLimits
from humanjoint.workflow.stages.ingest import ingest_trial

DISTURBANCE_HEADER = ("time_s", "theta_rad", "torque_nm")


def csv_lines(rate_hz=100.0, duration_s=2.0, columns=("time_s", "theta_rad", "torque_nm", "target_rad"), scale=1.0):
    """Header and rows of a plausible trial; ``lines[k - 1]`` is file line ``k``."""
    t = np.arange(int(round(rate_hz * duration_s))) / rate_hz
    values = {"time_s": t, "t": t, "theta_rad": scale * 0.2 * np.sin(t), "theta_deg": np.rad2deg(0.2 * np.sin(t)),
              "torque_nm": 0.5 * np.cos(t), "target_rad": np.where(t >= 0.5, 0.3, 0.0)}
    return [",".join(columns)] + [",".join(f"{values[c][i]:.9g}" for c in columns) for i in range(t.size)]


def text(lines, end="\n") -> bytes:
    return (end.join(lines) + end).encode()


def with_cell(lines, line, column, value):
    lines = list(lines)
    fields = lines[line - 1].split(",")
    fields[column] = value
    lines[line - 1] = ",".join(fields)
    return lines


def mat_bytes(tmp_path, variables) -> bytes:
    path = tmp_path / "scratch.mat"
    scipy.io.savemat(path, variables)
    return path.read_bytes()


def mat_trial(degrees_as_radians=False, nan_at=None):
    t = np.arange(200) / 100.0
    theta = 0.2 * np.sin(t)
    variables = {"time_s": t, "theta_rad": np.rad2deg(theta) if degrees_as_radians else theta,
                 "torque_nm": np.zeros_like(t), "target_rad": np.zeros_like(t)}
    if nan_at is not None:
        variables["theta_rad"][nan_at] = np.nan
    return variables


@dataclass(frozen=True)
class Case:
    """One bad input: how to build it and what its message must name."""

    name: str
    build: Callable[[Path], bytes]
    rule: tuple[str, ...]
    line: int | None = None
    column: str | None = None
    task: str = "step"
    suffix: str = ".csv"
    limits: ValidationLimits = ValidationLimits()


CASES = [
    # values
    Case("nan", lambda d: text(with_cell(csv_lines(), 7, 1, "NaN")), ("'NaN'", "not a finite number"), 7, "theta_rad"),
    Case("infinite", lambda d: text(with_cell(csv_lines(), 12, 2, "inf")), ("'inf'", "not a finite number"),
         12, "torque_nm"),
    Case("empty cell", lambda d: text(with_cell(csv_lines(), 30, 3, "")), ("empty cell",), 30, "target_rad"),
    Case("text in a number", lambda d: text(with_cell(csv_lines(), 44, 0, "0.43s")), ("'0.43s'", "not a number"),
         44, "time_s"),
    Case("nan in .mat", lambda d: mat_bytes(d, mat_trial(nan_at=41)), ("not a finite number", "sample 42"),
         column="theta_rad", suffix=".mat"),
    # time base
    Case("time repeats", lambda d: text((lambda x: x[:20] + [x[19]] + x[21:])(csv_lines())),
         ("not strictly increasing",), 21, "time_s"),
    Case("time goes back", lambda d: text((lambda x: x[:50] + [x[51], x[50]] + x[52:])(csv_lines())),
         ("not strictly increasing",), 52, "time_s"),
    Case("time not uniform", lambda d: text(with_cell(csv_lines(), 61, 0, "0.5915")),
         ("not uniformly sampled", "tolerance 1 %"), 61, "time_s"),
    Case("rate under 50 Hz", lambda d: text(csv_lines(rate_hz=40.0)), ("40 Hz", "below the minimum of 50 Hz"),
         column="time_s"),
    # columns
    Case("no time_s", lambda d: text(csv_lines(columns=("t", "theta_rad", "torque_nm", "target_rad"))),
         ("required column time_s is missing", "found: t, theta_rad"), 1, "time_s"),
    Case("no torque_nm", lambda d: text(csv_lines(columns=("time_s", "theta_rad", "target_rad"))),
         ("required column torque_nm is missing",), 1, "torque_nm"),
    Case("no angle", lambda d: text(csv_lines(columns=("time_s", "torque_nm", "target_rad"))),
         ("no angle column", "theta_rad or theta_deg"), 1),
    Case("no target in a step trial", lambda d: text(csv_lines(columns=("time_s", "theta_rad", "torque_nm"))),
         ("step trial needs a target",), 1),
    Case("theta_rad and theta_deg", lambda d: text(csv_lines(columns=("time_s", "theta_rad", "theta_deg",
                                                                       "torque_nm", "target_rad"))),
         ("both theta_rad and theta_deg",), 1),
    # structure
    Case("half a line at the end", lambda d: text(csv_lines())[:-9], ("field(s) but the header has 4", "truncated"),
         201),
    Case("half a line inside", lambda d: text((lambda x: x[:80] + [x[80][:7]] + x[81:])(csv_lines())),
         ("2 field(s) but the header has 4", "truncated"), 81),
    Case("file cut at a line break", lambda d: text(csv_lines(duration_s=25.0, columns=DISTURBANCE_HEADER)[:1201]),
         ("disturbance trial lasts 12 s", "shorter than the 20 s required"), column="time_s", task="disturbance"),
    Case("empty file", lambda d: b"", ("file is empty (0 bytes)",)),
    Case("only blank lines", lambda d: b"\n \r\n\t\n", ("file is empty", "only blank lines")),
    Case("header only", lambda d: text(csv_lines()[:1]), ("header but no data rows",)),
    Case(".mat without the variables", lambda d: mat_bytes(d, {"t": np.arange(10.0), "angle": np.zeros(10)}),
         ("required column time_s is missing", "found: angle, t"), column="time_s", suffix=".mat"),
    Case(".mat with no variables at all", lambda d: mat_bytes(d, {}), ("required column time_s is missing",
                                                                       "found: none"), column="time_s", suffix=".mat"),
    Case("empty .mat", lambda d: b"", ("file is empty (0 bytes)",), suffix=".mat"),
    # plausibility
    Case("degrees labelled radians", lambda d: text(csv_lines(scale=57.3)),
         ("exceeds the plausible elbow range", "is this file in degrees but labelled theta_rad?"),
         column="theta_rad", line=None),
    Case("degrees labelled radians in .mat", lambda d: mat_bytes(d, mat_trial(degrees_as_radians=True)),
         ("exceeds the plausible elbow range", "in degrees but labelled theta_rad?"), column="theta_rad",
         suffix=".mat"),
    Case("torque in the wrong unit", lambda d: text(with_cell(csv_lines(), 5, 2, "500")),
         ("500 N m exceeds the plausible limit",), 5, "torque_nm"),
    # length
    Case("disturbance trial shorter than the analysis", lambda d: text(csv_lines(duration_s=19.0,
                                                                                 columns=DISTURBANCE_HEADER)),
         ("disturbance trial lasts 19 s", "shorter than the 20 s required"), column="time_s", task="disturbance"),
    Case("too short for the 50 Hz grid (lax limits)", lambda d: text(csv_lines(rate_hz=1000.0, duration_s=0.01)),
         ("lasts 0.01 s", "shorter than the two analysis steps of 0.02 s"), column="time_s",
         limits=ValidationLimits(min_duration_s={"step": 0.0})),
]


def _ingest(case: Case, folder: Path) -> tuple[Path, Path]:
    raw = folder / f"trial01{case.suffix}"
    raw.write_bytes(case.build(folder))
    (folder / "scratch.mat").unlink(missing_ok=True)
    return raw, folder / "out" / "trial01.parquet"


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_bad_input_gives_one_line_naming_file_place_and_rule(tmp_path, case):
    raw, out = _ingest(case, tmp_path)
    with pytest.raises(RawDataError) as info:
        ingest_trial(raw, out, case.task, limits=case.limits)
    err, message = info.value, str(info.value)
    assert message.startswith(f"{raw}: ") and "\n" not in message, message
    for fragment in case.rule:
        assert fragment in err.rule, message
    if case.line is not None:
        assert err.line == case.line and f"line {case.line}" in message, message
    if case.column is not None:
        assert err.column == case.column and f"column {case.column}" in message, message
    assert not out.parent.exists() or not any(out.parent.iterdir()), "ingest left a file behind"


def test_the_unbroken_files_of_the_catalogue_ingest(tmp_path):
    # the cases differ from a good file only by what they name
    (tmp_path / "a.csv").write_bytes(text(csv_lines()))
    ingest_trial(tmp_path / "a.csv", tmp_path / "a.parquet", "step")
    scipy.io.savemat(tmp_path / "b.mat", mat_trial())
    ingest_trial(tmp_path / "b.mat", tmp_path / "b.parquet", "step")
    (tmp_path / "c.csv").write_bytes(text(csv_lines(duration_s=25.0, columns=DISTURBANCE_HEADER)))
    ingest_trial(tmp_path / "c.csv", tmp_path / "c.parquet", "disturbance")


if __name__ == "__main__":  # print the catalogue: python tests/io/test_bad_inputs.py DIR
    root = Path(sys.argv[1])
    for i, case in enumerate(CASES):
        folder = root / f"case{i:02d}"
        folder.mkdir(parents=True, exist_ok=True)
        raw, out = _ingest(case, folder)
        try:
            ingest_trial(raw, out, case.task, limits=case.limits)
            print(f"{case.name}: ACCEPTED")
        except RawDataError as err:
            print(f"{case.name}: {str(err).replace(str(folder) + '/', '')}")
