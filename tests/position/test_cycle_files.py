"""Movement cycles as laboratories publish them: samples x cycles matrices without time, and cycle-start markers.

Known answers: a .mat file written by scipy.io.savemat from known cycles is read back as the cycles end to end
with time from the configured rate and the cycle boundaries where the columns meet; a marker column gives the
marked times; cycles of unequal length, through ingest and the stage, recover the phase model's k(φ), and the
whole-trial k(t) folded over them matches its known shape.
"""

from __future__ import annotations

import logging

import numpy as np
import pandas as pd
import pytest
import scipy.io
from test_cycles import varying_k

from humanjoint.io.errors import RawDataError
from humanjoint.io.raw import read_raw_trial
from humanjoint.io.trials import read_trial
from humanjoint.paradigms.impedance.cycles import cycle_phase, fold
from humanjoint.workflow.atomic import write_table
from humanjoint.workflow.config import raw_options
from humanjoint.workflow.stages.ingest import ingest_trial
from humanjoint.workflow.stages.position_phase import PHASE_TABLE_COLUMNS, write_position_phase

RATE_HZ = 1000.0


def cyclic_signals(lengths, seed: int = 3, noise_nm: float = 0.2):
    """Raw 1 kHz signals of consecutive cycles of the given sample counts: k varies with each cycle's own phase."""
    rng = np.random.default_rng(seed)
    n = int(np.sum(lengths))
    spectrum = np.fft.rfft(rng.normal(size=n))
    spectrum[np.fft.rfftfreq(n, 1.0 / RATE_HZ) > 15.0] = 0.0
    perturbation = np.fft.irfft(spectrum, n)
    perturbation *= 0.03 / perturbation.std()
    target = np.full(n, 0.2)
    theta = target + perturbation
    omega = np.gradient(theta, 1.0 / RATE_HZ)
    alpha = np.gradient(omega, 1.0 / RATE_HZ)
    phase = np.concatenate([np.arange(m) / m for m in lengths])
    k = varying_k(phase)
    torque = 0.02 * alpha + 0.5 * omega + k * perturbation + 1.0 + rng.normal(0.0, noise_nm, n)
    return {"theta_rad": theta, "torque_nm": torque, "target_rad": target}, k


def as_matrices(signals: dict, lengths) -> dict:
    """Each signal as a samples x cycles matrix, the shorter cycles padded with NaN at their end."""
    rows, edges = max(lengths), np.concatenate([[0], np.cumsum(lengths)])
    out = {}
    for name, values in signals.items():
        matrix = np.full((rows, len(lengths)), np.nan)
        for j, m in enumerate(lengths):
            matrix[:m, j] = values[edges[j]:edges[j + 1]]
        out[name] = matrix
    return out


def test_a_mat_file_of_equal_cycles_reads_as_the_cycles_end_to_end(tmp_path):
    cycles = np.arange(12.0).reshape(4, 3)  # 4 samples x 3 cycles, as MATLAB stores a column per cycle
    theta = 0.1 + 0.001 * cycles
    torque = 2.0 * cycles
    path = tmp_path / "trial01.mat"
    scipy.io.savemat(path, {"theta_rad": theta, "torque_nm": torque})
    limits_free = {"min_samples": 2, "min_duration_s": {"position": 0.0}}
    from humanjoint.io.raw import ValidationLimits

    raw = read_raw_trial(path, "position", ValidationLimits(**limits_free), rate_hz=RATE_HZ)
    assert raw.time_s == pytest.approx(np.arange(12) / RATE_HZ)
    assert raw.torque_nm == pytest.approx(2.0 * np.array([0, 3, 6, 9, 1, 4, 7, 10, 2, 5, 8, 11]))
    assert raw.theta_rad[4] == pytest.approx(0.1 + 0.001 * 1)  # the first sample of the second cycle
    assert raw.cycle_bounds_s == pytest.approx((0.0, 0.004, 0.008, 0.012))
    assert raw.cycle_source == "matrix" and raw.rate_hz == pytest.approx(RATE_HZ)


def test_unequal_cycles_padded_with_nan_keep_their_own_lengths(tmp_path):
    lengths = [1300, 1700, 1500, 1400, 1600]
    signals, _ = cyclic_signals(lengths)
    path = tmp_path / "trial01.mat"
    scipy.io.savemat(path, as_matrices(signals, lengths))
    raw = read_raw_trial(path, "position", rate_hz=RATE_HZ)
    assert raw.n_samples == sum(lengths)
    assert raw.cycle_bounds_s == pytest.approx(tuple(np.concatenate([[0], np.cumsum(lengths)]) / RATE_HZ))
    assert raw.torque_nm == pytest.approx(signals["torque_nm"])


@pytest.mark.parametrize("case, variable, rule", [
    ("shape", "torque_nm", r"torque_nm.*is 100x4 but theta_rad is 100x5.*samples x cycles matrix"),
    ("3d", "theta_rad", r"theta_rad.*is a 100x5x2 array.*samples x cycles"),
    ("inner_nan", "theta_rad", r"theta_rad.*cycle 3 \(column 3\) has a NaN or inf at sample 41"),
    ("padding", "torque_nm", r"torque_nm.*cycle 2 has 90 samples before its NaN padding but 100"),
])
def test_a_wrong_cycle_matrix_names_the_file_the_variable_and_the_rule(tmp_path, case, variable, rule):
    good = np.random.default_rng(0).normal(0.0, 0.01, (100, 5))
    data = {"theta_rad": good.copy(), "torque_nm": good.copy(), "target_rad": np.zeros((100, 5))}
    if case == "shape":
        data["torque_nm"] = good[:, :4]
    elif case == "3d":
        data["theta_rad"] = np.stack([good, good], axis=2)
    elif case == "inner_nan":
        data["theta_rad"][40, 2] = np.nan
    else:
        data["torque_nm"][90:, 1] = np.nan
    path = tmp_path / "trial01.mat"
    scipy.io.savemat(path, data)
    with pytest.raises(RawDataError, match=rule) as err:
        read_raw_trial(path, "position", rate_hz=RATE_HZ)
    assert str(path) in str(err.value) and variable in str(err.value)


def test_a_file_without_time_and_without_a_rate_says_how_to_read_it(tmp_path):
    path = tmp_path / "trial01.mat"
    scipy.io.savemat(path, {"theta_rad": np.zeros((10, 2)), "torque_nm": np.zeros((10, 2))})
    with pytest.raises(RawDataError, match=r"time_s is missing.*rate_hz"):
        read_raw_trial(path, "position")


def test_a_rate_for_a_file_with_its_own_time_or_for_a_csv_is_refused(tmp_path):
    t = np.arange(6000) / RATE_HZ
    mat = tmp_path / "trial01.mat"
    scipy.io.savemat(mat, {"time_s": t, "theta_rad": 0.01 * np.sin(40 * t), "torque_nm": np.sin(40 * t)})
    with pytest.raises(RawDataError, match=r"time vector and the configuration gives rate_hz 1000"):
        read_raw_trial(mat, "position", rate_hz=RATE_HZ)
    csv = tmp_path / "trial02.csv"
    pd.DataFrame({"time_s": t, "theta_rad": 0.01 * np.sin(40 * t), "torque_nm": np.sin(40 * t)}).to_csv(csv, index=False)
    with pytest.raises(RawDataError, match=r"the csv reader reads only files with their own time_s"):
        read_raw_trial(csv, "position", rate_hz=RATE_HZ)


def test_the_rate_comes_from_the_subject_or_the_trial():
    entry = {"rate_hz": 1000, "trial_rate_hz": {"2": 2000}}
    assert raw_options(entry, "position", 1)["rate_hz"] == 1000.0
    assert raw_options(entry, "position", 2)["rate_hz"] == 2000.0
    assert "rate_hz" not in raw_options(entry, "disturbance", 1)


def marked_csv(path, lengths, marks=None):
    signals, k = cyclic_signals(lengths)
    n = sum(lengths)
    frame = pd.DataFrame({"time_s": 5.0 + np.arange(n) / RATE_HZ, **signals})
    starts = np.zeros(n)
    starts[np.concatenate([[0], np.cumsum(lengths)[:-1]])] = 1
    frame["cycle_start"] = starts if marks is None else marks
    frame.to_csv(path, index=False, float_format="%.9g")
    return frame, k


def test_a_cycle_start_column_gives_the_marked_times(tmp_path):
    lengths = [1300, 1700, 1500, 1500]
    marked_csv(tmp_path / "trial01.csv", lengths)
    raw = read_raw_trial(tmp_path / "trial01.csv", "position")
    # times since the first sample (the file starts at 5 s); every mark is a boundary
    assert raw.cycle_bounds_s == pytest.approx((0.0, 1.3, 3.0, 4.5))
    assert raw.cycle_source == "cycle_start"


@pytest.mark.parametrize("marks, rule", [
    ("two", r"line 3, column cycle_start: value '2' is neither 0 nor 1"),
    ("one", r"column cycle_start: cycle_start marks 1 sample\(s\); a whole cycle needs two marks"),
])
def test_a_bad_cycle_start_column_is_refused(tmp_path, marks, rule):
    lengths = [3000, 3000]
    values = np.zeros(6000)
    values[1 if marks == "two" else 0] = 2 if marks == "two" else 1
    marked_csv(tmp_path / "trial01.csv", lengths, marks=values)
    with pytest.raises(RawDataError, match=rule):
        read_raw_trial(tmp_path / "trial01.csv", "position")


def test_cycle_phase_stretches_each_cycle_onto_one_phase_axis():
    t = np.arange(0, 5.0, 0.5)
    index, phase, lengths = cycle_phase(t, bounds_s=[1.0, 2.0, 4.0])
    assert index.tolist() == [-1, -1, 0, 0, 1, 1, 1, 1, -1, -1]
    assert phase[2:8] == pytest.approx([0.0, 0.5, 0.0, 0.25, 0.5, 0.75])
    assert lengths == pytest.approx([1.0, 2.0])
    folded = fold(t, 10 * np.nan_to_num(phase), 4, bounds_s=[1.0, 2.0, 4.0])
    assert folded.shape == (2, 4) and folded[1] == pytest.approx([0.0, 2.5, 5.0, 7.5])


@pytest.mark.parametrize("layout", ["matrix", "cycle_start"])
def test_unequal_cycles_through_ingest_and_the_stage_recover_k_over_the_phase(tmp_path, layout):
    lengths = list(np.random.default_rng(5).integers(1200, 1800, 14))
    if layout == "matrix":
        signals, k_true = cyclic_signals(lengths)
        raw_path = tmp_path / "raw" / "trial01.mat"
        raw_path.parent.mkdir()
        scipy.io.savemat(raw_path, as_matrices(signals, lengths))
        rate = RATE_HZ
    else:  # the last mark closes the last cycle
        raw_path = tmp_path / "raw" / "trial01.csv"
        raw_path.parent.mkdir()
        frame, k_true = marked_csv(raw_path, lengths + [200])
        rate = None
    trial_file = tmp_path / "trial01.parquet"
    ingest_trial(raw_path, trial_file, "position", rate_hz=rate, metadata={"subject": "C2", "trial": 1})
    grid, meta = read_trial(trial_file)
    assert meta["cycle_source"] == layout and len(meta["cycle_bounds_s"]) == 15
    assert meta["cycle_bounds_s"] == pytest.approx(np.concatenate([[0], np.cumsum(lengths)]) / RATE_HZ)

    # the whole-trial profile as if the full method had found the truth: its fold must be the truth's shape
    index, phase, _ = cycle_phase(grid["t"].to_numpy(), bounds_s=meta["cycle_bounds_s"])
    k_full = np.where(index >= 0, varying_k(np.nan_to_num(phase)), 55.0)
    profile = tmp_path / "trial01.full.parquet"
    write_table(pd.DataFrame({"t": grid["t"], "k": k_full}), profile, {"trial": 1, "method": "full"})
    phase_csv, table_csv, figure = tmp_path / "p.csv", tmp_path / "t.csv", tmp_path / "f.png"
    table = write_position_phase(["C2"], [1], ["file"], [str(trial_file)], [str(phase_csv)], str(table_csv),
                                 logging.getLogger("t"), figure_files=[str(figure)], profile_files=[str(profile)])
    assert list(table.columns) == list(PHASE_TABLE_COLUMNS)
    row = table.iloc[0]
    assert row.n_cycles == 14 and row.cycle_source == layout
    assert row.cycle_s == pytest.approx(np.mean(lengths) / RATE_HZ) and row.cycle_sd_s > 0.1
    assert row.vaf_phase > row.vaf_const + 5.0
    curves = pd.read_csv(phase_csv)
    assert np.corrcoef(curves["k"], varying_k(curves["phase"]))[0, 1] >= 0.95
    assert curves["k_full"].to_numpy() == pytest.approx(varying_k(curves["phase"].to_numpy()), abs=1.0)
    assert row.k_full_r >= 0.95
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cycles_from_the_file_of_a_trial_that_marks_none_are_refused(tmp_path):
    signals, _ = cyclic_signals([6000])
    raw = tmp_path / "trial01.csv"
    pd.DataFrame({"time_s": np.arange(6000) / RATE_HZ, **signals}).to_csv(raw, index=False)
    trial_file = tmp_path / "trial01.parquet"
    ingest_trial(raw, trial_file, "position")
    with pytest.raises(ValueError, match=r"cycle_s: file.*the raw file marked none"):
        write_position_phase(["C3"], [1], ["file"], [str(trial_file)], [str(tmp_path / "p.csv")],
                             str(tmp_path / "t.csv"), logging.getLogger("t"))
