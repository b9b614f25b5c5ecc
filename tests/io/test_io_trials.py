"""The 50 Hz analysis trial: known answers, Parquet round trip, atomic ingest."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from humanjoint.io import (
    METADATA_KEY,
    TRIAL_COLUMNS,
    RawDataError,
    RawTrial,
    read_raw_trial,
    read_trial,
    to_analysis_grid,
)
from humanjoint.signals import FilterSpec
from humanjoint.workflow.atomic import write_trial
from humanjoint.workflow.stages.ingest import ingest_trial

AMPLITUDE_RAD = 0.3
FREQ_HZ = 1.0
TORQUE_NM = 1.2
TORQUE_FREQ_HZ = 0.5
RATE_HZ = 1000.0
DURATION_S = 25.0


def _sine_csv(path, unit: str) -> None:
    """A 1 kHz, 25 s trial: theta = A sin(2 pi f t), torque = D sin(2 pi f_D t)."""
    t = np.arange(int(RATE_HZ * DURATION_S)) / RATE_HZ
    theta = AMPLITUDE_RAD * np.sin(2 * np.pi * FREQ_HZ * t)
    frame = pd.DataFrame(
        {
            "time_s": t,
            f"theta_{unit}": theta if unit == "rad" else np.rad2deg(theta),
            "torque_nm": TORQUE_NM * np.sin(2 * np.pi * TORQUE_FREQ_HZ * t),
        }
    )
    frame.to_csv(path, index=False, float_format="%.12g")


@pytest.fixture(scope="module")
def sine_files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sine")
    paths = {unit: folder / f"sine_{unit}.csv" for unit in ("rad", "deg")}
    for unit, path in paths.items():
        _sine_csv(path, unit)
    return paths


@pytest.fixture(scope="module")
def sine_grid(sine_files):
    return to_analysis_grid(read_raw_trial(sine_files["rad"], "disturbance"))


def _amplitude(t: np.ndarray, x: np.ndarray, freq_hz: float) -> float:
    """Least-squares amplitude of the freq_hz sinusoid in x(t)."""
    w = 2 * np.pi * freq_hz
    basis = np.column_stack([np.sin(w * t), np.cos(w * t)])
    coef, *_ = np.linalg.lstsq(basis, x, rcond=None)
    return float(np.hypot(*coef))


def test_grid_columns_and_times(sine_grid):
    assert tuple(sine_grid.columns) == TRIAL_COLUMNS
    assert all(dtype == np.float64 for dtype in sine_grid.dtypes)
    assert len(sine_grid) == 1250  # floor(25 s / 0.02 s)
    np.testing.assert_allclose(sine_grid["t"], np.arange(1250) * 0.02, rtol=0, atol=1e-12)
    assert sine_grid.attrs["filter_cutoff_hz"] == 10.0
    assert sine_grid.attrs["filter_cutoff_lowered"] is False


@pytest.mark.parametrize(
    "column,freq_hz,expected",
    [
        ("theta", FREQ_HZ, AMPLITUDE_RAD),
        ("omega", FREQ_HZ, 2 * np.pi * FREQ_HZ * AMPLITUDE_RAD),
        ("alpha", FREQ_HZ, (2 * np.pi * FREQ_HZ) ** 2 * AMPLITUDE_RAD),
        ("D", TORQUE_FREQ_HZ, TORQUE_NM),
        ("dD", TORQUE_FREQ_HZ, 2 * np.pi * TORQUE_FREQ_HZ * TORQUE_NM),
        ("ddD", TORQUE_FREQ_HZ, (2 * np.pi * TORQUE_FREQ_HZ) ** 2 * TORQUE_NM),
    ],
)
def test_sine_amplitudes_match_within_half_a_percent(sine_grid, column, freq_hz, expected):
    inner = sine_grid[(sine_grid["t"] >= 2.0) & (sine_grid["t"] <= DURATION_S - 2.0)]
    assert _amplitude(inner["t"].to_numpy(), inner[column].to_numpy(), freq_hz) == pytest.approx(expected, rel=5e-3)


def test_sine_is_not_delayed(sine_grid):
    # Zero-phase filter: the filtered angle matches the true one sample by sample.
    inner = sine_grid[(sine_grid["t"] >= 2.0) & (sine_grid["t"] <= DURATION_S - 2.0)]
    truth = AMPLITUDE_RAD * np.sin(2 * np.pi * FREQ_HZ * inner["t"])
    assert np.max(np.abs(inner["theta"] - truth)) < 5e-3 * AMPLITUDE_RAD


def test_theta_deg_gives_the_same_trial_as_theta_rad(sine_files, sine_grid):
    from_deg = to_analysis_grid(read_raw_trial(sine_files["deg"], "disturbance"))
    pd.testing.assert_frame_equal(from_deg, sine_grid, check_exact=False, rtol=1e-7, atol=1e-9)


def test_err_is_target_minus_theta(sine_grid):
    np.testing.assert_array_equal(sine_grid["err"], sine_grid["target"] - sine_grid["theta"])


def _raw(t, theta, target=None, torque=None, rate_hz=1000.0, task="step") -> RawTrial:
    zeros = np.zeros_like(t)
    return RawTrial(
        path="memory.csv",
        task=task,
        time_s=t,
        theta_rad=theta,
        torque_nm=zeros if torque is None else torque,
        target_rad=zeros if target is None else target,
        rate_hz=rate_hz,
    )


def test_step_target_stays_a_clean_step():
    # Absolute times starting at 10 s; the step at 1.2345 s falls between grid points.
    t = 10.0 + np.arange(3000) / 1000.0
    target = np.where(t - 10.0 >= 1.2345, 0.4, 0.0)
    grid = to_analysis_grid(_raw(t, 0.5 * target, target))
    assert set(np.unique(grid["target"])) == {0.0, 0.4}
    first = int(np.argmax(grid["target"].to_numpy() == 0.4))
    assert grid["t"].iloc[first] == pytest.approx(1.24)
    assert np.all(grid["target"].iloc[:first] == 0.0) and np.all(grid["target"].iloc[first:] == 0.4)
    np.testing.assert_array_equal(grid["err"], grid["target"] - grid["theta"])


def test_grid_length_rounds_down():
    t = np.arange(2013) / 1000.0  # 2.013 s
    grid = to_analysis_grid(_raw(t, np.zeros_like(t)))
    assert len(grid) == 100
    assert grid["t"].iloc[-1] == pytest.approx(1.98)


def test_low_raw_rate_lowers_the_cutoff():
    t = np.arange(400) / 20.0  # 20 Hz < 2.5 x 10 Hz
    grid = to_analysis_grid(_raw(t, 0.1 * np.sin(t), rate_hz=20.0))
    assert grid.attrs["filter_cutoff_hz"] == pytest.approx(8.0)
    assert grid.attrs["filter_cutoff_lowered"] is True
    assert np.all(np.isfinite(grid.to_numpy()))


def test_custom_filter_is_used():
    t = np.arange(3000) / 1000.0
    grid = to_analysis_grid(_raw(t, 0.1 * np.sin(t)), spec=FilterSpec(cutoff_hz=5.0, order=2))
    assert (grid.attrs["filter_cutoff_hz"], grid.attrs["filter_order"]) == (5.0, 2)


@pytest.mark.parametrize("dt", [0.0, -0.02, float("nan"), 10.0])
def test_bad_dt_is_refused(dt):
    t = np.arange(3000) / 1000.0
    with pytest.raises(ValueError, match="dt|analysis steps"):
        to_analysis_grid(_raw(t, np.zeros_like(t)), dt=dt)


# ---------------------------------------------------------------------------
# Parquet
# ---------------------------------------------------------------------------


def test_write_read_round_trip(tmp_path, sine_grid):
    path = tmp_path / "results" / "trials" / "S1" / "disturbance" / "trial01.parquet"
    metadata = {"subject": "S1", "trial": np.int64(1), "rate": np.float64(1000.0), "tags": ["a", "b"]}
    write_trial(sine_grid, path, metadata)
    df, meta = read_trial(path)
    pd.testing.assert_frame_equal(df, sine_grid, check_exact=True)
    assert meta == {"subject": "S1", "trial": 1, "rate": 1000.0, "tags": ["a", "b"]}
    assert sorted(p.name for p in path.parent.iterdir()) == ["trial01.parquet"]  # no temporary left
    # Readable by plain pandas, as the contract promises.
    assert list(pd.read_parquet(path).columns) == list(TRIAL_COLUMNS)


def test_metadata_is_stored_under_the_humanjoint_key(tmp_path, sine_grid):
    import pyarrow.parquet as pq

    path = tmp_path / "trial.parquet"
    write_trial(sine_grid, path, {"subject": "S2"})
    assert METADATA_KEY == b"humanjoint"
    assert b'"subject": "S2"' in pq.read_schema(path).metadata[METADATA_KEY]


def test_failed_write_leaves_the_old_file_and_no_temporary(tmp_path, sine_grid, monkeypatch):
    path = tmp_path / "trial.parquet"
    write_trial(sine_grid, path, {"version": 1})

    def broken_write(table, where, **kwargs):
        with open(where, "wb") as fh:
            fh.write(b"PAR1 half a file")
        raise OSError("disk full")

    import pyarrow.parquet as pq

    monkeypatch.setattr(pq, "write_table", broken_write)
    with pytest.raises(OSError, match="disk full"):
        write_trial(sine_grid.iloc[:10], path, {"version": 2})
    assert read_trial(path)[1] == {"version": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["trial.parquet"]


def test_unserialisable_metadata_writes_nothing(tmp_path, sine_grid):
    path = tmp_path / "trial.parquet"
    with pytest.raises(TypeError, match="not JSON serialisable"):
        write_trial(sine_grid, path, {"bad": object()})
    assert not path.exists()


def test_write_refuses_a_table_without_the_trial_columns(tmp_path):
    with pytest.raises(ValueError, match="lacks the columns"):
        write_trial(pd.DataFrame({"t": [0.0]}), tmp_path / "x.parquet", {})


def test_read_refuses_a_foreign_parquet(tmp_path):
    path = tmp_path / "other.parquet"
    pd.DataFrame({"a": [1.0]}).to_parquet(path)
    with pytest.raises(ValueError, match="not an analysis trial"):
        read_trial(path)


# ---------------------------------------------------------------------------
# Ingest
# ---------------------------------------------------------------------------


def test_ingest_writes_the_trial_and_its_provenance(tmp_path, sine_files, sine_grid):
    out = tmp_path / "trials" / "S1" / "disturbance" / "trial01.parquet"
    df = ingest_trial(sine_files["rad"], out, "disturbance", metadata={"subject": "S1", "trial": 1})
    stored, meta = read_trial(out)
    pd.testing.assert_frame_equal(stored, df)
    pd.testing.assert_frame_equal(stored, sine_grid)
    assert meta["source"] == str(sine_files["rad"])
    assert (meta["subject"], meta["trial"], meta["task"]) == ("S1", 1, "disturbance")
    assert meta["raw_rate_hz"] == pytest.approx(1000.0)
    assert meta["raw_n_samples"] == 25000
    assert meta["filter_cutoff_hz"] == 10.0
    assert meta["units"]["alpha"] == "rad/s^2"


def test_failing_ingest_writes_nothing(tmp_path, write_csv, make_lines):
    lines = make_lines()
    lines[7] = lines[7].split(",")[0] + ",nan,0,0"
    bad = write_csv(lines)
    out_dir = tmp_path / "trials" / "S1" / "step"
    with pytest.raises(RawDataError, match="line 8, column theta_rad"):
        ingest_trial(bad, out_dir / "trial01.parquet", "step")
    assert not (out_dir / "trial01.parquet").exists()
    assert not out_dir.exists() or not any(out_dir.iterdir())
