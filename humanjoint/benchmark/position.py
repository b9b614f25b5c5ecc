"""One long imposed-position trial through ingest, the constant fit, both profile methods and the cycle analysis
(``humanjoint benchmark position``; docs/performance.md).

In-process, no Snakemake start-up. A synthetic 1 kHz trial of repeated
movement cycles (default 150 s: cycles of 1.35-1.65 s, each a ±0.15 rad
movement of the operating angle with a band-limited random perturbation of
0.02 rad RMS on top, k changing within the cycle, a ``cycle_start`` marker
column) is written as CSV, then timed stage by stage -- ingest (read,
validate, anti-alias low-pass, grid to 200 Hz, write Parquet), the constant
K-B-I-T0 fit, the ``interval`` and ``full`` profiles with the discrepancy
principle and bands, and separately the cycle analysis (the phase model with
its 200-resample bootstrap and the ``full`` k(t) folded over the cycles) --
each beside the baseline a user would write instead (:mod:`.baselines`).
Each stage runs once to warm up (imports, first calls), then ``repeats``
times; the medians are reported.
"""

from __future__ import annotations

import os
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

#: Nominal cycle [s] of the benchmark trial and the spread of its cycles' lengths (uniform, ±) [s].
CYCLE_S, CYCLE_JITTER_S = 1.5, 0.15
#: The targets the stages are measured against [s] (docs/performance.md).
TARGET_POSITION_S, TARGET_CYCLES_S = 5.0, 1.0


def cyclic_k(phase: np.ndarray) -> np.ndarray:
    """The benchmark trial's true stiffness over the cycle phase: 40 to 140 N m/rad, a raised cosine."""
    return 40.0 + 100.0 * (0.5 - 0.5 * np.cos(2.0 * np.pi * phase))


def write_cyclic_trial(path, duration_s: float = 150.0, rate_hz: float = 1000.0, seed: int = 20140501) -> dict:
    """A raw position trial of repeated cycles as CSV with a ``cycle_start`` column; its sample and cycle counts.

    Torque ``D = I α + B ω + k(φ) (θ - θ_op) + T0`` with I = 0.02 kg m^2,
    B = 0.8 N m s/rad, T0 = 2 N m, k(φ) :func:`cyclic_k`, plus 0.3 N m of white
    sensor noise on the torque and 1e-4 rad on the angle.
    """
    rng = np.random.default_rng(seed)
    n = int(round(duration_s * rate_hz))
    lengths = []
    while sum(lengths) < n:
        lengths.append(int(round(rate_hz * rng.uniform(CYCLE_S - CYCLE_JITTER_S, CYCLE_S + CYCLE_JITTER_S))))
    phase = np.concatenate([np.arange(m) / m for m in lengths])[:n]
    starts = np.zeros(n)
    starts[np.cumsum([0] + lengths[:-1])] = 1.0
    t = np.arange(n) / rate_hz
    spectrum = np.fft.rfft(rng.normal(size=n))
    spectrum[np.fft.rfftfreq(n, 1.0 / rate_hz) > 15.0] = 0.0  # the perturbation's band, as a rig's pseudo-random one
    perturbation = np.fft.irfft(spectrum, n)
    perturbation *= 0.02 / perturbation.std()
    theta_op = 0.15 * np.sin(2.0 * np.pi * phase)
    theta = theta_op + perturbation
    omega = np.gradient(theta, 1.0 / rate_hz)
    alpha = np.gradient(omega, 1.0 / rate_hz)
    torque = 0.02 * alpha + 0.8 * omega + cyclic_k(phase) * perturbation + 2.0 + rng.normal(0.0, 0.3, n)
    frame = pd.DataFrame({"time_s": t, "theta_rad": theta + rng.normal(0.0, 1e-4, n), "torque_nm": torque,
                          "target_rad": theta_op, "cycle_start": starts})
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    frame.to_csv(path, index=False, float_format="%.9g")
    return {"samples": n, "cycles": int(starts.sum())}


def _median_time(fn, repeats: int) -> tuple[float, object]:
    """Median wall time [s] of ``repeats`` calls after a warm-up, and the last result; the median CPU time of
    this process [s] is kept in ``_median_time.cpu`` (on a shared machine the wall time carries other jobs' load)."""
    out = fn()  # warm-up: imports, first calls
    times, cpu = [], []
    for _ in range(max(int(repeats), 1)):
        start, start_cpu = time.perf_counter(), time.process_time()
        out = fn()
        times.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    _median_time.cpu = statistics.median(cpu)
    return statistics.median(times), out


def _verdict(wall: float, cpu: float, target: float) -> str:
    if wall < target:
        return "met"
    return "met on CPU time, not on wall time" if cpu < target else "NOT met"


def time_position(duration_s: float = 150.0, repeats: int = 3, workdir=None) -> pd.DataFrame:
    """Median wall time of each stage and of its baseline on one trial.

    Returns
    -------
    DataFrame
        One row per stage: ``stage seconds cpu_s baseline baseline_s baseline_cpu_s ratio detail`` (``seconds`` wall time,
        ``cpu_s`` this process's CPU time);
        ``ratio`` = baseline_cpu_s / cpu_s (above 1: the stage is faster than the
        baseline; CPU times, which other jobs on a shared machine disturb less than
        wall times), NaN where a stage has no baseline of its own. The rows
        ``position stages`` (ingest + constant + both profiles) and
        ``cycle analysis`` carry the totals the targets are about.
    """
    from ..io.trial import Trial
    from ..io.trials import read_trial
    from ..paradigms.base import PARADIGMS
    from ..paradigms.impedance.banded import solve_window
    from ..paradigms.impedance.constants import fit_constants, window_lstsq
    from ..paradigms.impedance.cycles import _design, cycle_phase, fold, phase_model
    from ..paradigms.impedance.problem import PositionProblem
    from ..paradigms.impedance.reflex import ReflexSpec
    from ..paradigms.impedance.reflex_decision import decide_reflex
    from ..workflow.stages.ingest import ingest_trial
    from . import baselines

    root = Path(workdir) if workdir else Path(tempfile.mkdtemp(prefix="hj-position-"))
    raw = root / "raw" / "position" / "trial01.csv"
    made = write_cyclic_trial(raw, duration_s)
    out = root / "trials" / "trial01.parquet"
    rows = []

    def row(stage, seconds, detail, baseline="", baseline_s=np.nan, cpu_s=None):
        own = cpu[stage] if cpu_s is None else cpu_s
        base_cpu = _median_time.cpu if baseline else np.nan  # the baseline is the call just before its row
        rows.append({"stage": stage, "seconds": seconds, "cpu_s": own, "baseline": baseline, "baseline_s": baseline_s,
                     "baseline_cpu_s": base_cpu, "ratio": base_cpu / own if baseline and own > 0 else np.nan,
                     "detail": detail})

    cpu = {}

    def timed(stage, fn, n=repeats):
        seconds, out = _median_time(fn, n)
        cpu[stage] = _median_time.cpu
        return seconds, out

    ingest_s, frame = timed("ingest", lambda: ingest_trial(raw, out, "position",
                                                        metadata={"subject": "B1", "trial": 1}))
    base_s, _ = _median_time(lambda: baselines.pandas_ingest(raw, root / "baseline.parquet"), repeats)
    row("ingest", ingest_s, f"{made['samples']} raw samples at 1 kHz -> {len(frame)} at 200 Hz (read, checks, "
        "anti-alias low-pass, grid, Parquet)", "pandas read_csv + scipy.signal sosfiltfilt + numpy.gradient/interp "
        "+ to_parquet, no checks", base_s)
    grid, meta = read_trial(out)
    trial = Trial.from_frame(grid, meta)

    def constants():  # the default constant stage: the reflex verdict by held-out torque, then the fit
        decision = decide_reflex([trial])
        return decision, fit_constants([trial], reflex=[ReflexSpec() if decision.on_trial(trial.number) else None])

    const_s, (decision, fit) = timed("constant", constants)
    values = fit.values[0]
    verdict = decision.trials[trial.number]
    base_s, _ = _median_time(lambda: baselines.scipy_constants(trial), repeats)
    row("constant", const_s, f"K {values['K']:.1f} N m/rad, B {values['B']:.3f}, I {values['I']:.4f}, "
        f"VAF {fit.vaf[0]:.1f} %; reflex pathway {verdict['verdict']} (held-out VAF gain {verdict['gain']:.2f} "
        f"+- {verdict['gain_se']:.2f} points)", "scipy.optimize.least_squares of K, B, I, T0 (no reflex verdict)",
        base_s)

    paradigm = PARADIGMS.create("impedance")
    profiles = {}
    for method in ("interval", "full"):
        seconds, profiles[method] = timed(f"profile {method}",
                                          lambda m=method: paradigm.fit_profile(values, trial, m, reflex=fit.reflex[0]))
        profile = profiles[method]
        row(f"profile {method}", seconds, f"{trial.n} k values, {profile.iterations} QP solves, status "
            f"{profile.status}, lambda {profile.lam:.3g}")
    steps = int(round(1.0 / trial.dt))
    base_s, windows = timed("baseline: windowed lstsq", lambda: window_lstsq(trial, steps))
    row("baseline: windowed lstsq", base_s, f"numpy.linalg.lstsq K-B-I-T0 on {len(windows)} windows of 1 s "
        "(the field's piecewise-constant alternative to a profile)")

    # One window solve of the full method (unconstrained, at the λ it chose) against the same problem in lsmr.
    problem = PositionProblem.from_trial(trial, values, fit.reflex[0])
    groups = problem.groups() if problem.c.optimize_damping else None
    y = problem.y if groups is not None else problem.y - problem.B0 * problem.omega
    lam = float(profiles["full"].lam)
    solve_s, solved = timed("full: one window solve", lambda: solve_window(problem.p, problem.omega, y, lam, groups))
    base_s, (k_lsmr, iterations) = _median_time(
        lambda: baselines.sparse_profile(problem.p, problem.omega, y, lam, groups), 1)
    spread = float(np.ptp(solved.k)) or 1.0
    row("full: one window solve", solve_s, f"banded Cholesky + Woodbury, {trial.n} k + "
        f"{0 if groups is None else int(groups.max()) + 1} B; lsmr {iterations} iterations, max |k difference| "
        f"{100 * np.max(np.abs(k_lsmr - solved.k)) / spread:.2g} % of k's range",
        "scipy.sparse.linalg.lsmr of the same penalized least squares", base_s)

    parts = ("ingest", "constant", "profile interval", "profile full")
    stages, stages_cpu = sum(r["seconds"] for r in rows if r["stage"] in parts), sum(cpu[p] for p in parts)
    row("position stages", stages, f"ingest + constant + both profiles of a {duration_s:g} s trial at 1 kHz; "
        f"target < {TARGET_POSITION_S:g} s: {_verdict(stages, stages_cpu, TARGET_POSITION_S)}", cpu_s=stages_cpu)

    bounds = meta["cycle_bounds_s"]
    k_full = profiles["full"].k

    def cycles():
        model = phase_model(trial, bounds_s=bounds)
        folded = fold(trial.t, k_full, len(model.table), bounds_s=bounds)
        return model, folded

    cycle_s, (model, folded) = timed("cycle analysis", cycles)
    index, phase, _ = cycle_phase(trial.t, bounds_s=bounds)
    keep = index >= 0
    s = {name: np.asarray(getattr(trial, name))[keep] for name in ("theta", "target", "omega", "alpha")}
    X, target_y = _design(s, phase[keep], 12), np.asarray(trial.D)[keep]
    base_s, _ = _median_time(lambda: baselines.lstsq_bootstrap(X, target_y, index[keep]), 1)
    truth = cyclic_k(model.table["phase"].to_numpy())
    r_full = float(np.corrcoef(folded.mean(axis=0), model.table["k"])[0, 1])
    row("cycle analysis", cycle_s, f"{model.n_cycles} cycles ({made['cycles']} marked), phase model VAF "
        f"{model.vaf_phase:.1f} % vs constant {model.vaf_const:.1f} %, r(k, truth) "
        f"{np.corrcoef(model.table['k'], truth)[0, 1]:.3f}, r(folded full k, k) {r_full:.3f}; "
        f"target < {TARGET_CYCLES_S:g} s: {_verdict(cycle_s, cpu['cycle analysis'], TARGET_CYCLES_S)}",
        "scipy.linalg.lstsq refit on each of 200 resamples' samples", base_s)
    table = pd.DataFrame(rows)
    table.attrs["load_average"] = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return table
