"""The NLID reader: one NLID toolbox ``nldat`` object of a ``.mat`` file, read by ``mat-io`` (docs/data-formats.md,
"NLID toolbox files").

A subject names the file and its objects in trial order under
``recordings``; each object gives one trial: the channels of its ``dataSet``
by ``chanNames``, time from ``domainStart`` and ``domainIncr`` (or
``domainValues`` where the toolbox stored sample times).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..errors import RawDataError
from .checks import Table, optional_columns, read_bytes, select_columns
from .contract import renamed
from .matfile import load_matio

__all__ = ["NldatTable", "read_nldat"]


def _text(value) -> str:
    """A MATLAB char array or a cell holding one, as a Python string."""
    while isinstance(value, np.ndarray) and value.dtype == object and value.size == 1:
        value = value.item()
    if isinstance(value, np.ndarray):
        return "".join(str(v) for v in value.ravel())
    return str(value)


def _scalar(props: Mapping, key: str, path: str, record: str) -> float:
    value = np.asarray(props.get(key, np.nan), dtype=float).ravel()
    if value.size != 1 or not np.isfinite(value[0]):
        raise RawDataError(path, f"nldat object {record}: {key} must be one finite number, got {value.tolist()}",
                           column=key)
    return float(value[0])


class NldatTable(Table):
    """The channels of one NLID ``nldat`` object; samples are pointed at by number within it."""

    def __init__(self, path: str, theta: str, target: str | None, record: str) -> None:
        super().__init__(path, theta, target)
        self.record = record

    def where(self, row: int) -> str:
        return f"sample {row + 1} of object {self.record}"


def read_nldat(path: str, task: str, channels: Mapping[str, str] | None = None, *, record: str) -> Table:
    """One NLID toolbox ``nldat`` object (MATLAB classdef): channels of ``dataSet`` by ``chanNames``.

    Time is ``domainStart + i * domainIncr`` (or ``domainValues`` where the
    toolbox stored explicit sample times); ``channels`` maps the contract's
    names to the object's channel names (``{"theta_rad": "pos1", "torque_nm": "tq1"}``).
    """
    read_bytes(path)  # a missing or empty file is refused as by every reader
    channels = dict(channels or {})
    contents = load_matio(path)
    if record not in contents:
        held = ", ".join(sorted(k for k in contents if not k.startswith("__"))) or "none"
        raise RawDataError(path, f"no object {record!r} in the file (it holds: {held})")
    obj = contents[record]
    classname = getattr(obj, "classname", None)
    props = getattr(obj, "properties", None)
    if classname != "nldat" or not isinstance(props, Mapping):
        kind = classname or type(obj).__name__
        raise RawDataError(path, f"object {record} is a {kind}, not an NLID nldat object")
    data = np.asarray(props.get("dataSet"))
    if data.dtype.kind not in "iuf" or data.ndim != 2:
        raise RawDataError(path, f"nldat object {record}: dataSet must be a real samples x channels matrix, "
                           f"got {data.dtype} of shape {data.shape}", column="dataSet")
    names_cell = np.asarray(props.get("chanNames", np.empty((1, 0), dtype=object)), dtype=object).ravel()
    chan_names = [_text(v) for v in names_cell]
    if len(chan_names) != data.shape[1]:
        raise RawDataError(path, f"nldat object {record}: {len(chan_names)} chanNames for {data.shape[1]} "
                           "columns of dataSet", column="chanNames")
    names = renamed(chan_names, channels, path, what="channel")
    names_with_time = ["time_s", *names] if "time_s" not in names else names
    table = NldatTable(path, *select_columns(names_with_time, task, path), record)
    table.optional = optional_columns(names, task)
    table.sources = {name: f"{record}.{source}" for name, source in channels.items()}
    for name in table.used:
        if name in names:
            table.columns[name] = data[:, names.index(name)].astype(np.float64)
    if "time_s" not in names:
        n = data.shape[0]
        values = np.asarray(props.get("domainValues", np.nan), dtype=float).ravel()
        if values.size == n and np.all(np.isfinite(values)):
            table.columns["time_s"] = values
        else:
            start = _scalar(props, "domainStart", path, record)
            incr = _scalar(props, "domainIncr", path, record)
            table.columns["time_s"] = start + np.arange(n) * incr
    return table

