"""Movement cycles stored as one matrix per signal, samples x cycles, without a time vector (docs/data-formats.md,
"Movement cycles in the file").

Laboratories often publish a cyclic trial cut into its cycles: one matrix per
signal, a column per cycle, and the sample rate in the text rather than in the
file. :func:`unfold_cycles` puts the columns end to end as one trial, builds
its time from the rate (``i / rate_hz`` from 0) and records where each cycle
starts, so the phase model (humanjoint/paradigms/impedance/cycles.py) knows the
cycles without a fixed period. Cycles of unequal length are stored padded with
NaN at the end of the shorter columns (MATLAB's habit); the padding is dropped
and must be the same in every signal.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..errors import RawDataError
from .checks import Table

__all__ = ["unfold_cycles"]

_LAYOUT = "every signal must be a samples x cycles matrix (one column per cycle) of the same shape"


def _shape(value: np.ndarray) -> str:
    return "x".join(map(str, value.shape))


def _lengths(path: str, name: str, shown: str, matrix: np.ndarray) -> np.ndarray:
    """Samples of each cycle (column): the rows before its NaN padding, which must reach the column's end."""
    finite = np.isfinite(matrix)
    lengths = np.where(finite.all(axis=0), matrix.shape[0], np.argmin(finite, axis=0))
    for j, n in enumerate(lengths):
        if n == 0:
            raise RawDataError(path, f"cycle {j + 1} (column {j + 1}) holds no finite sample; {_LAYOUT}, a shorter "
                               "cycle padded with NaN at its end", column=shown)
        tail = finite[n:, j]
        if tail.any():
            row = n + int(np.argmax(tail))
            raise RawDataError(path, f"cycle {j + 1} (column {j + 1}) has a NaN or inf at sample {n + 1} and a "
                               f"number again at sample {row + 1}; only a shorter cycle's padding at the end of "
                               "its column may be NaN", column=shown)
    return lengths


def unfold_cycles(path: str, table: Table, contents: Mapping, rate_hz: float) -> Table:
    """Fill ``table`` from samples x cycles matrices: the cycles end to end, time ``i / rate_hz``, cycle bounds.

    Parameters
    ----------
    path : str
        The file, for messages.
    table : Table
        The reader's table; its :attr:`~.checks.Table.used` names (``time_s``
        aside) are the variables read.
    contents : mapping
        Variable name (the contract's) -> array as the file holds it.
    rate_hz : float
        The sample rate the configuration declares [Hz].

    Returns
    -------
    Table
        ``columns`` hold one float64 vector per signal and ``time_s``;
        ``cycle_bounds_s`` the ``n_cycles + 1`` boundaries [s] (a vector is one
        cycle).

    Raises
    ------
    RawDataError
        Naming the file, the variable and the rule: a variable that is not real
        numeric, not two-dimensional, of another shape than the others, or with
        NaN inside a cycle rather than as its end's padding.
    """
    if not (isinstance(rate_hz, (int, float)) and np.isfinite(rate_hz) and rate_hz > 0):
        raise RawDataError(path, f"rate_hz must be a positive number of samples per second, got {rate_hz!r}")
    reference, lengths, shape = None, None, None
    signals = [name for name in table.used if name != "time_s"]
    for name in signals:
        value = contents.get(name)
        shown = table.sources.get(name, name)
        if not isinstance(value, np.ndarray) or value.dtype.kind not in "iuf":
            kind = "complex" if isinstance(value, np.ndarray) and value.dtype.kind == "c" else \
                "not a real numeric array"
            raise RawDataError(path, f"variable is {kind}; {_LAYOUT}", column=shown)
        if value.ndim != 2 or 0 in value.shape:
            raise RawDataError(path, f"variable is a {_shape(value)} array; {_LAYOUT}", column=shown)
        matrix = value.astype(np.float64)
        if matrix.shape[0] == 1:  # a row vector is one cycle, as a column vector is
            matrix = matrix.T
        if shape is None:
            reference, shape = shown, matrix.shape
        elif matrix.shape != shape:
            raise RawDataError(path, f"variable is {_shape(matrix)} but {reference} is {_shape(np.empty(shape))}; "
                               f"{_LAYOUT}", column=shown)
        own = _lengths(path, name, shown, matrix)
        if lengths is None:
            lengths = own
        elif np.any(own != lengths):
            j = int(np.argmax(own != lengths))
            raise RawDataError(path, f"cycle {j + 1} has {own[j]} samples before its NaN padding but {lengths[j]} in "
                               f"{reference}; every signal's cycle must be as long", column=shown)
        table.columns[name] = np.concatenate([matrix[:n, j] for j, n in enumerate(own)])
    total = int(lengths.sum())
    table.columns["time_s"] = np.arange(total) / float(rate_hz)
    table.cycle_bounds_s = tuple(float(b) for b in np.concatenate([[0], np.cumsum(lengths)]) / float(rate_hz))
    return table
