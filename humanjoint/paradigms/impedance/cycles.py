"""Stiffness over a movement cycle: the ensemble phase model of an imposed-position trial (docs/methods/position.md).

When a trial repeats one movement with period ``cycle_s``, stiffness that
changes within the cycle is a function of the cycle phase
``φ = (t mod cycle_s) / cycle_s`` rather than of time. Cycles of unequal
length are given by their boundaries ``b_0 < b_1 < ...`` instead (a marker
column, cycle matrices, or a list in the configuration); then
``φ = (t - b_j) / (b_{j+1} - b_j)`` within cycle ``j``, each cycle stretched
linearly onto one phase axis (:func:`cycle_phase`). The phase model is the
imposed-position model of docs/model.md with K, B and T0 periodic in φ::

    D(t) = I α(t) + B(φ) ω(t) + K(φ) (θ(t) - θ_op(t)) + T0(φ)

each of K, B, T0 a combination of ``n_bases`` periodic cubic B-splines on
equally spaced knots (local bases, so a sharp change in one part of the cycle
does not ring through the rest as a truncated Fourier series would), I one
constant. The model is linear in its ``3 n_bases + 1`` coefficients and is
fitted by ordinary least squares over every sample of the whole cycles at
once (the ensemble over cycles). The band is the 2.5-97.5 % spread of a
bootstrap over whole cycles: cycles resampled with replacement, the fit
repeated from the cycles' own normal equations, so the band reflects the
cycle-to-cycle variation and not only the sample noise.

Signals, θ_op and the torque sign are those of the constant fit
(:mod:`.constants`): θ_op is the ``target`` column, D the torque the actuator
applies. Its VAF is reported beside the constant fit's on the same samples.
:func:`fold` lays any signal of the trial (the whole-trial ``full`` k(t)) over
the same phases, one row per cycle, to compare with the phase model's k(φ).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .constants import vaf

#: Signals the phase model reads, as Trial attributes or mapping keys.
SIGNALS = ("t", "theta", "target", "omega", "alpha", "D")
#: Columns of the phase table.
PHASE_COLUMNS = ("phase", "k", "k_lo", "k_hi", "B", "B_lo", "B_hi", "T0", "T0_lo", "T0_hi")


@dataclass
class PhaseModel:
    """The phase model of one trial.

    Attributes
    ----------
    table : DataFrame        :data:`PHASE_COLUMNS` over the phase grid (k [N m/rad], B [N m s/rad], T0 [N m])
    inertia : float          I [kg m^2]
    cycle_s : float          cycle period [s] (with boundaries: the mean cycle length)
    n_cycles : int           whole cycles fitted
    cycle_sd_s : float       standard deviation of the cycle lengths [s] (0 for a fixed period)
    vaf_phase : float        torque VAF of the phase model [%]
    vaf_const : float        torque VAF of the constant K, B, I, T0 fit on the same samples [%]
    K_const : float          the constant fit's K [N m/rad]
    """

    table: pd.DataFrame
    inertia: float
    cycle_s: float
    n_cycles: int
    vaf_phase: float
    vaf_const: float
    K_const: float
    cycle_sd_s: float = 0.0


def periodic_bsplines(phase: np.ndarray, n_bases: int) -> np.ndarray:
    """Periodic cubic B-splines on ``n_bases`` equally spaced knots, shape (len(phase), n_bases).

    They sum to one at every phase, so a constant is represented exactly.
    """
    if n_bases < 4:
        raise ValueError(f"n_bases must be at least 4 for periodic cubic B-splines, got {n_bases}")
    u = np.asarray(phase, dtype=float)[:, None] * n_bases - np.arange(n_bases)[None, :]
    d = np.abs((u + n_bases / 2.0) % n_bases - n_bases / 2.0)  # distance to each knot, in knot spacings
    return np.where(d < 1.0, 2.0 / 3.0 - d ** 2 + d ** 3 / 2.0, np.where(d < 2.0, (2.0 - d) ** 3 / 6.0, 0.0))


def _signals(trial_or_arrays) -> dict:
    get = trial_or_arrays.get if isinstance(trial_or_arrays, Mapping) else (
        lambda name: getattr(trial_or_arrays, name, None))
    out = {}
    for name in SIGNALS:
        value = get(name)
        if value is None:
            raise ValueError(f"phase_model: signal {name!r} is missing (needs {', '.join(SIGNALS)})")
        out[name] = np.asarray(value, dtype=float).ravel()
    n = out["t"].size
    bad = [name for name, v in out.items() if v.size != n]
    if bad:
        raise ValueError(f"phase_model: signals {bad} do not have the {n} samples of t")
    return out


def _design(s: dict, phase: np.ndarray, n_bases: int) -> np.ndarray:
    """Columns ``α, ω·b_j, p·b_j, b_j`` for (I, B_j, K_j, T0_j)."""
    basis = periodic_bsplines(phase, n_bases)
    p = s["theta"] - s["target"]
    return np.column_stack([s["alpha"], s["omega"][:, None] * basis, p[:, None] * basis, basis])


def cycle_phase(t: np.ndarray, cycle_s: float | None = None,
                bounds_s=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The whole cycle each sample lies in and its phase in it.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Sample times [s] (the analysis trial's, from 0).
    cycle_s : float, optional
        A fixed period [s]: cycle ``floor(t / cycle_s)``, phase ``(t mod cycle_s) / cycle_s``.
    bounds_s : sequence of float, optional
        Cycle boundaries [s], increasing: cycle ``j`` spans ``[b_j, b_{j+1})``,
        phase ``(t - b_j) / (b_{j+1} - b_j)``. Exactly one of the two.

    Returns
    -------
    index : ndarray of int, shape (n,)
        The cycle of each sample (0, 1, ...), -1 outside every whole cycle (before
        the first boundary, in a trailing partial cycle, after the last boundary).
    phase : ndarray, shape (n,)
        Phase in [0, 1) of each sample (NaN where ``index`` is -1).
    lengths : ndarray, shape (n_cycles,)
        Length of each whole cycle [s].
    """
    t = np.asarray(t, dtype=float)
    if (cycle_s is None) == (bounds_s is None):
        raise ValueError("cycle_phase: give exactly one of cycle_s (a period) and bounds_s (cycle boundaries)")
    dt = float(np.median(np.diff(t))) if t.size > 1 else np.inf
    end = t[-1] + dt  # the last sample covers one step
    if cycle_s is not None:
        if not np.isfinite(cycle_s) or cycle_s <= 0:
            raise ValueError(f"phase_model: cycle_s must be a positive number of seconds, got {cycle_s!r}")
        n_whole = int(np.floor(end / cycle_s + 1e-9))
        bounds = np.arange(n_whole + 1) * float(cycle_s)
    else:
        bounds = np.asarray(bounds_s, dtype=float).ravel()
        if bounds.size < 2 or not np.all(np.isfinite(bounds)) or np.any(np.diff(bounds) <= 0):
            raise ValueError(f"phase_model: cycle boundaries must be at least two increasing times [s], got "
                             f"{bounds[:6].tolist()}{' ...' if bounds.size > 6 else ''}")
        # A boundary past the trial's end closes no cycle; up to one step past it still does: the analysis grid
        # stops at the last whole step of the recording, so a cycle ending with the file ends within a step of it.
        bounds = bounds[bounds <= end + dt * (1 + 1e-9)]
    # A small tolerance so that a sample at exactly a boundary is not pushed into the previous cycle by rounding.
    tol = 1e-9 * max(float(bounds[-1]) if bounds.size else 1.0, 1.0)
    index = np.searchsorted(bounds, t + tol, side="right") - 1
    index[(index < 0) | (index >= bounds.size - 1)] = -1
    phase = np.full(t.size, np.nan)
    inside = index >= 0
    lengths = np.diff(bounds)
    phase[inside] = np.clip((t[inside] - bounds[index[inside]]) / lengths[index[inside]], 0.0, 1.0 - 1e-12)
    return index, phase, lengths


def fold(t: np.ndarray, values: np.ndarray, n_grid: int = 100, *, cycle_s: float | None = None,
         bounds_s=None) -> np.ndarray:
    """A signal laid over the cycle phase: one row per whole cycle, on the phase grid ``arange(n_grid) / n_grid``.

    Each cycle's samples are linearly interpolated at the grid's phases (a cycle
    of any length gives ``n_grid`` values; the phase wraps, so the grid's first
    point needs no sample at exactly φ = 0). Shape (n_cycles, n_grid); units of
    ``values``.
    """
    values = np.asarray(values, dtype=float).ravel()
    index, phase, lengths = cycle_phase(t, cycle_s, bounds_s)
    if values.size != index.size:
        raise ValueError(f"fold: {values.size} values for {index.size} times")
    grid = np.arange(n_grid) / n_grid
    rows = []
    for j in range(lengths.size):
        rows_j = (index == j) & np.isfinite(values)
        if rows_j.sum() < 2:
            continue  # a cycle shorter than two samples of the signal says nothing about its shape
        rows.append(np.interp(grid, phase[rows_j], values[rows_j], period=1.0))
    return np.array(rows).reshape(len(rows), n_grid)


def phase_model(trial_or_arrays, cycle_s: float | None = None, n_bases: int = 12, *, n_grid: int = 100,
                n_boot: int = 200, seed: int = 0, bounds_s=None) -> PhaseModel:
    """Ensemble least-squares fit of K(φ), B(φ), T0(φ) and a constant I over the cycles of one trial.

    Parameters
    ----------
    trial_or_arrays : Trial or mapping
        ``t`` [s], ``theta``, ``target`` (θ_op) [rad], ``omega`` [rad/s], ``alpha`` [rad/s^2], ``D`` [N m].
    cycle_s : float, optional
        Cycle period [s]; the phase is ``(t mod cycle_s) / cycle_s``, cycles counted from ``t = 0``.
    n_bases : int
        Periodic cubic B-splines per parameter (at least 4).
    n_grid : int
        Points of the phase grid of the table, over [0, 1).
    n_boot, seed : int
        Bootstrap resamples over whole cycles for the band, and its seed (deterministic).
    bounds_s : sequence of float, optional
        Cycle boundaries [s] in place of ``cycle_s``, for cycles of unequal
        length (:func:`cycle_phase`).

    Returns
    -------
    PhaseModel
        Only samples of whole cycles are used; a trailing partial cycle is dropped.
    """
    s = _signals(trial_or_arrays)
    index, phase, lengths = cycle_phase(s["t"], cycle_s, bounds_s)
    keep = (index >= 0) & np.all(np.isfinite(np.column_stack(list(s.values()))), axis=1)
    if not keep.any():
        what = f"{cycle_s} s" if cycle_s is not None else "between its cycle boundaries"
        raise ValueError(f"phase_model: the trial ({s['t'][-1] - s['t'][0]:.3g} s) holds no whole cycle of {what}")
    s = {k: v[keep] for k, v in s.items()}
    cycles, phase = index[keep], phase[keep]
    X = _design(s, phase, n_bases)
    y = s["D"]

    ids, index = np.unique(cycles, return_inverse=True)
    n_par = X.shape[1]
    # Each cycle's normal equations, so a bootstrap fit is a weighted sum, not a new pass over the samples.
    xtx = np.zeros((ids.size, n_par, n_par))
    xty = np.zeros((ids.size, n_par))
    for j in range(ids.size):
        rows = index == j
        xtx[j] = X[rows].T @ X[rows]
        xty[j] = X[rows].T @ y[rows]
    coef = np.linalg.lstsq(X, y, rcond=None)[0]

    grid = np.arange(n_grid) / n_grid
    G = periodic_bsplines(grid, n_bases)

    def curves(c: np.ndarray) -> np.ndarray:
        return np.stack([G @ c[1 + n_bases: 1 + 2 * n_bases], G @ c[1: 1 + n_bases], G @ c[1 + 2 * n_bases:]])

    rng = np.random.default_rng(seed)
    boot = []
    for _ in range(n_boot):
        weights = np.bincount(rng.integers(0, ids.size, ids.size), minlength=ids.size).astype(float)
        A = np.tensordot(weights, xtx, axes=1)
        b = weights @ xty
        boot.append(curves(np.linalg.lstsq(A, b, rcond=None)[0]))
    best = curves(coef)
    lo, hi = (np.percentile(np.array(boot), q, axis=0) for q in (2.5, 97.5)) if boot else (best, best)

    table = pd.DataFrame({"phase": grid})
    for i, name in enumerate(("k", "B", "T0")):
        table[name], table[f"{name}_lo"], table[f"{name}_hi"] = best[i], lo[i], hi[i]

    const_X = np.column_stack([s["theta"] - s["target"], s["omega"], s["alpha"], np.ones(y.size)])
    const = np.linalg.lstsq(const_X, y, rcond=None)[0]
    used = lengths[ids]
    return PhaseModel(table=table[list(PHASE_COLUMNS)], inertia=float(coef[0]), cycle_s=float(np.mean(used)),
                      n_cycles=int(ids.size), vaf_phase=vaf(y, X @ coef), vaf_const=vaf(y, const_X @ const),
                      K_const=float(const[0]), cycle_sd_s=float(np.std(used)) if bounds_s is not None else 0.0)
