"""The MATLAB reader: ``.mat`` files of one vector per column, v4 to v7.3 (docs/data-formats.md, "``.mat`` files").

v4 and v5-v7.2 files are read by SciPy, a v5 file only after its structure
was checked in Python (:mod:`._matv5`: SciPy's compiled reader can crash the
process on a corrupted element); v7.3 files (HDF5) by the ``mat-io``
package. Every variable used must be a real numeric vector as long as
``time_s``. A file of NLID ``nldat`` objects is read by :mod:`.nldat`. A file
without ``time_s`` whose rate the configuration gives (``rate_hz``) holds one
samples x cycles matrix per signal, unfolded by :mod:`.cyclematrix`.
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence

import numpy as np

from ..errors import RawDataError
from . import _matv5
from .checks import Table, optional_columns, read_bytes, select_columns
from .contract import renamed
from .cyclematrix import unfold_cycles

__all__ = ["load_matio", "read_mat"]

_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


def read_mat(path: str, task: str, channels: Mapping[str, str] | None = None, *,
             rate_hz: float | None = None) -> Table:
    """The used variables of a MATLAB file, under the contract's names (``channels``: contract name -> the file's).

    ``rate_hz``: the sample rate [Hz] of a file without ``time_s`` whose
    signals are samples x cycles matrices (:func:`~.cyclematrix.unfold_cycles`);
    None for a file of vectors with its own ``time_s``.
    """
    data = read_bytes(path)
    channels = dict(channels or {})
    hdf5 = data.startswith(_HDF5_SIGNATURE) or data[512:520] == _HDF5_SIGNATURE
    if hdf5:
        return _read_mat73(path, task, channels, rate_hz)
    from scipy.io import matlab  # only .mat files pay for importing it

    try:
        major, _minor = matlab.matfile_version(io.BytesIO(data))
    except Exception as exc:  # scipy raises several types on foreign files
        raise RawDataError(path, f"not a MATLAB .mat file ({exc})") from exc
    if major == 2:
        return _read_mat73(path, task, channels, rate_hz)

    back = {source: name for name, source in channels.items()}
    if major == 1:
        # v5 (-v6, -v7): check the structure in Python first, since scipy's
        # compiled reader can crash the process on a corrupted element.
        try:
            variables = _matv5.list_variables(data)
        except _matv5.MatFormatError as exc:
            raise RawDataError(path, f"corrupt MATLAB file: {exc}") from exc
        names = renamed(sorted(v for v in variables if v), channels, path, what="variable")
        _hint_nldat(path, data, names, variables)
        table = _table(path, names, task, rate_hz)
        for name in table.used:
            if name == "time_s" and name not in names:
                continue  # built from the rate
            try:
                # a cycle_start marker may be MATLAB's logical type (true at each cycle's first sample)
                _matv5.check_numeric(data, variables[channels.get(name, name)], logical=name in table.optional)
            except _matv5.MatFormatError as exc:
                raise RawDataError(
                    path, f"variable {exc}; every variable must be a real numeric vector", column=name
                ) from exc
        contents = _loadmat(path, data, [channels.get(name, name) for name in table.used
                                         if name != "time_s" or name in names])
    else:  # v4, whose reader is pure Python
        contents = _loadmat(path, data, None)
        names = renamed(sorted(key for key in contents if not key.startswith("__")), channels, path,
                         what="variable")
        table = _table(path, names, task, rate_hz)
    contents = {back.get(key, key): value for key, value in contents.items()}
    table.sources = {name: source for name, source in channels.items() if name != source}
    if rate_hz is not None:
        return unfold_cycles(path, table, contents, rate_hz)
    return _vectors(path, table, contents)


def _table(path: str, names: Sequence[str], task: str, rate_hz: float | None) -> Table:
    """The table of the file's variables ``names``: with ``rate_hz``, cycle matrices whose time the rate gives."""
    if rate_hz is not None:
        if "time_s" in names:
            raise RawDataError(path, f"the file has a time vector and the configuration gives rate_hz {rate_hz:g} for "
                               "it; rate_hz is for a file of samples x cycles matrices without time_s: keep one",
                               column="time_s")
        names = ["time_s", *names]
    elif "time_s" not in names and "torque_nm" in names:
        raise RawDataError(path, "required column time_s is missing; a file of samples x cycles matrices without a "
                           "time vector is read by giving its rate in the configuration (subjects.<name>.rate_hz, or "
                           "trial_rate_hz per trial)", column="time_s")
    table = Table(path, *select_columns(names, task, path))
    table.optional = optional_columns(names, task)
    return table


def _vectors(path: str, table: Table, contents: Mapping) -> Table:
    """The used variables of ``contents`` as float64 vectors of one length in ``table``."""
    n = None
    for name in table.used:
        value = contents.get(name)
        shown = table.sources.get(name, name)
        if not isinstance(value, np.ndarray) or value.dtype.kind not in "iuf":
            kind = (
                "complex" if isinstance(value, np.ndarray) and value.dtype.kind == "c" else "not a real numeric array"
            )
            raise RawDataError(path, f"variable is {kind}; every variable must be a real numeric vector", column=shown)
        if value.ndim > 2 or (value.ndim == 2 and min(value.shape) > 1):
            shape = "x".join(map(str, value.shape))
            raise RawDataError(path, f"variable must be a vector, got a {shape} array", column=shown)
        values = value.astype(np.float64).ravel()
        if n is None:
            n = values.size
            if n == 0:
                raise RawDataError(path, "file has no data samples (time_s is empty)", column=shown)
        elif values.size != n:
            raise RawDataError(path, f"variable has {values.size} samples but time_s has {n}", column=shown)
        table.columns[name] = values
    return table


def _hint_nldat(path: str, data: bytes, names: Sequence[str], variables: Mapping) -> None:
    """A file of MATLAB objects (no ``time_s``) gets a message that says how to read them."""
    if "time_s" in names:
        return
    objects = [name for name, info in variables.items() if name and info.mclass in (3, 17)]
    if objects:
        held = f" (it holds {', '.join(sorted(objects))})"
        raise RawDataError(path, f"required column time_s is missing{held}; a file of NLID nldat objects is read "
                           "by naming them under the subject's recordings: {task: {file, objects: [...]}}",
                           column="time_s")


def load_matio(path: str, names: Sequence[str] | None = None) -> dict:
    """Variables of a .mat file by the mat-io package (MATLAB classdef objects, v7.3/HDF5 files)."""
    import warnings

    with warnings.catch_warnings():  # mat-io sets a pandas option on import that pandas 3 calls deprecated
        warnings.simplefilter("ignore")
        import matio  # only NLID and v7.3 files pay for importing it

    try:
        return matio.load_from_mat(path, variable_names=list(names) if names else None)
    except Exception as exc:  # a foreign or corrupt file raises anything from KeyError to OSError
        raise RawDataError(path, f"cannot be read as a MATLAB file by mat-io ({type(exc).__name__}: {exc})") from exc


def _read_mat73(path: str, task: str, channels: Mapping[str, str], rate_hz: float | None) -> Table:
    """A MATLAB v7.3 (HDF5) file of one vector (or, with ``rate_hz``, one cycle matrix) per column, read with mat-io."""
    contents = {key: value for key, value in load_matio(path).items() if not key.startswith("__")}
    back = {source: name for name, source in channels.items()}
    names = renamed(sorted(contents), channels, path, what="variable")
    table = _table(path, names, task, rate_hz)
    table.sources = {name: source for name, source in channels.items() if name != source}
    contents = {back.get(key, key): np.asarray(value) if isinstance(value, np.ndarray) else value
                for key, value in contents.items()}
    if rate_hz is not None:
        return unfold_cycles(path, table, contents, rate_hz)
    return _vectors(path, table, contents)



def _loadmat(path: str, data: bytes, names: list[str] | None) -> dict:
    import scipy.io

    try:
        return scipy.io.loadmat(io.BytesIO(data), variable_names=names, squeeze_me=False, struct_as_record=True)
    except Exception as exc:  # corrupt files raise anything from ValueError to zlib.error
        raise RawDataError(path, f"cannot be read as a MATLAB v5-v7.2 file ({type(exc).__name__}: {exc})") from exc

