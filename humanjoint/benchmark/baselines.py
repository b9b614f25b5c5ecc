"""What a user would write instead of each position stage, on the same problem (``humanjoint benchmark position``).

Each baseline solves what the stage solves, with the general-purpose tool a
user reaches for first, so that the ratio of the two times says what the
stage's own numerics buy:

- ingest: a plain pandas pipeline -- ``pandas.read_csv``, ``scipy.signal``'s
  Butterworth ``sosfiltfilt`` at the same cut-off, ``numpy.gradient`` twice,
  ``numpy.interp`` onto the 200 Hz grid, ``DataFrame.to_parquet`` (no checks);
- constant fit: ``scipy.optimize.least_squares`` of K, B, I, T0 on the
  torque residual (finite-difference Jacobian, its default);
- whole-trial profile: the same penalized least squares as one window solve of
  the ``full`` method at the λ it chose (k per sample, B per interval), as one
  sparse stacked system ``[diag(p) Ω_B; √λ L 0]`` solved by
  ``scipy.sparse.linalg.lsmr``, beside the stage's banded Cholesky with the
  damping eliminated (:func:`humanjoint.paradigms.impedance.banded.solve_window`);
- cycle analysis: the phase model's bootstrap refitted by ``scipy.linalg.lstsq``
  on the resampled cycles' samples each time, where the stage sums the
  cycles' normal equations once (:func:`humanjoint.paradigms.impedance.cycles.phase_model`).
"""

from __future__ import annotations

import numpy as np
import pandas as pd


def pandas_ingest(raw_csv, out_parquet, rate_hz: float = 200.0, cutoff_hz: float = 40.0, order: int = 4) -> int:
    """The pandas pipeline of a raw position CSV to its 200 Hz grid; returns the rows written."""
    from scipy.signal import butter, sosfiltfilt

    raw = pd.read_csv(raw_csv)
    t = raw["time_s"].to_numpy() - raw["time_s"].iloc[0]
    fs = 1.0 / np.median(np.diff(t))
    sos = butter(order, cutoff_hz, fs=fs, output="sos")
    grid = np.arange(int(np.floor(t[-1] * rate_hz)) + 1) / rate_hz
    out = {"t": grid}
    for name, column in (("theta", "theta_rad"), ("D", "torque_nm")):
        x = sosfiltfilt(sos, raw[column].to_numpy())
        dx = np.gradient(x, 1.0 / fs)
        out[name] = np.interp(grid, t, x)
        out["omega" if name == "theta" else "dD"] = np.interp(grid, t, dx)
        out["alpha" if name == "theta" else "ddD"] = np.interp(grid, t, np.gradient(dx, 1.0 / fs))
    out["target"] = np.interp(grid, t, raw["target_rad"].to_numpy()) if "target_rad" in raw else 0.0
    frame = pd.DataFrame(out)
    frame.to_parquet(out_parquet)
    return len(frame)


def scipy_constants(trial) -> np.ndarray:
    """K, B, I, T0 by ``scipy.optimize.least_squares`` on the torque residual (N m/rad, N m s/rad, kg m^2, N m)."""
    from scipy.optimize import least_squares

    p = np.asarray(trial.theta) - np.asarray(trial.target)
    omega, alpha, D = np.asarray(trial.omega), np.asarray(trial.alpha), np.asarray(trial.D)
    result = least_squares(lambda x: x[0] * p + x[1] * omega + x[2] * alpha + x[3] - D, np.zeros(4))
    return result.x


def sparse_profile(p: np.ndarray, omega: np.ndarray, y: np.ndarray, lam: float, groups: np.ndarray | None,
                   max_iter: int = 20000) -> tuple[np.ndarray, int]:
    """The whole-trial penalized least squares by ``scipy.sparse.linalg.lsmr``: (k [N m/rad], iterations)."""
    from scipy import sparse
    from scipy.sparse.linalg import lsmr

    n = p.size
    data = sparse.diags(p)
    if groups is not None:
        m = int(groups.max()) + 1
        data = sparse.hstack([data, sparse.csr_matrix((omega, (np.arange(n), groups)), shape=(n, m))])
    else:
        m = 0
    L = sparse.diags([-np.ones(n - 1), np.ones(n - 1)], [0, 1], shape=(n - 1, n))
    penalty = sparse.hstack([np.sqrt(lam) * L, sparse.csr_matrix((n - 1, m))]) if m else np.sqrt(lam) * L
    A = sparse.vstack([data, penalty]).tocsr()
    b = np.concatenate([y, np.zeros(n - 1)])
    x, _, iterations, *_ = lsmr(A, b, atol=1e-12, btol=1e-12, maxiter=max_iter)
    return x[:n], int(iterations)


def lstsq_bootstrap(X: np.ndarray, y: np.ndarray, cycles: np.ndarray, n_boot: int = 200, seed: int = 0) -> np.ndarray:
    """The phase model's bootstrap the plain way: each resample of cycles refitted on its samples (coefficients)."""
    from scipy.linalg import lstsq

    ids = np.unique(cycles)
    rows_of = [np.flatnonzero(cycles == c) for c in ids]
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n_boot):
        rows = np.concatenate([rows_of[j] for j in rng.integers(0, ids.size, ids.size)])
        out.append(lstsq(X[rows], y[rows])[0])
    return np.array(out)
