"""Writing result files so that a reader never sees half of one (every writer of ``results/``).

Each writer puts the data in a hidden temporary file beside the target and
renames it into place (``os.replace`` is atomic on one file system); on any
error the temporary file is removed and the target is left as it was.
"""

from __future__ import annotations

import contextlib
import glob
import json
import os
import re
import secrets
from collections.abc import Mapping
from pathlib import Path


@contextlib.contextmanager
def replacing(path, suffix: str = ".tmp"):
    """Yield a temporary path beside ``path``; rename it onto ``path`` on success.

    A process killed outright (SIGKILL, power loss) cannot remove its
    temporary file; the next write of the same ``path`` removes it.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(path)
    # dot-prefixed, so that globs such as trial*.parquet never see it
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}{suffix}")
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def remove_stale_temporaries(path) -> list[Path]:
    """Remove temporaries of ``path`` left by writers that are no longer running; return them.

    Only files named as :func:`replacing` names them whose process id is not a
    live process here are removed: two writers of one file at once are excluded
    by Snakemake's locks, so a temporary of a dead process is litter.
    """
    path = Path(path)
    pattern = re.compile(rf"^\.{re.escape(path.name)}\.(\d+)\.[0-9a-f]{{8}}\.\w+$")
    removed = []
    for candidate in path.parent.glob(f".{glob.escape(path.name)}.*"):
        match = pattern.match(candidate.name)
        if match and not _alive(int(match.group(1))):
            candidate.unlink(missing_ok=True)
            removed.append(candidate)
    return removed


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's live process
        return True
    return True


def write_csv(frame, path, float_format: str = "%.9g") -> None:
    """A DataFrame as CSV, atomically."""
    with replacing(path) as tmp:
        frame.to_csv(tmp, index=False, float_format=float_format)


def write_parquet(frame, path) -> None:
    """A DataFrame as Parquet, atomically."""
    with replacing(path) as tmp:
        frame.to_parquet(tmp, index=False)


def write_json(obj, path) -> None:
    """A JSON document, atomically."""
    with replacing(path) as tmp:
        tmp.write_text(json.dumps(obj, indent=2, default=_default) + "\n")


def _default(obj):
    if hasattr(obj, "tolist"):
        return obj.tolist()
    if hasattr(obj, "item"):
        return obj.item()
    raise TypeError(f"not JSON serializable: {type(obj).__name__}")


def write_text(text: str, path) -> None:
    """A text file (Markdown tables, summaries), atomically."""
    with replacing(path) as tmp:
        tmp.write_text(text)


def write_table(frame, path, metadata: Mapping[str, object], required=()) -> None:
    """A table as Parquet with JSON provenance under :data:`humanjoint.io.trials.METADATA_KEY`, atomically.

    Parameters
    ----------
    frame : pandas.DataFrame
        The table (an analysis trial, a profile, ...); the index is not stored.
    path : str or os.PathLike
        Output file; parent directories are created.
    metadata : mapping
        JSON-serialisable provenance (numpy scalars and arrays and paths are
        converted); read back by :func:`humanjoint.io.trials.read_table`.
    required : sequence of str
        Columns the table must have (ValueError otherwise, before anything is written).
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    from ..io.trials import METADATA_KEY

    missing = [name for name in required if name not in frame.columns]
    if missing:
        raise ValueError(f"table lacks the columns {missing}")
    if not isinstance(metadata, Mapping):
        raise TypeError(f"metadata must be a mapping, got {type(metadata).__name__}")
    encoded = json.dumps(dict(metadata), default=_metadata_default, sort_keys=True).encode("utf-8")
    table = pa.Table.from_pandas(frame, preserve_index=False)
    table = table.replace_schema_metadata({**(table.schema.metadata or {}), METADATA_KEY: encoded})
    with replacing(path) as tmp:
        pq.write_table(table, tmp)


def write_trial(frame, path, metadata: Mapping[str, object]) -> None:
    """An analysis trial (the columns of :data:`humanjoint.io.trials.TRIAL_COLUMNS`); see :func:`write_table`."""
    from ..io.trials import TRIAL_COLUMNS

    write_table(frame, path, metadata, required=TRIAL_COLUMNS)


def write_figure(fig, path, dpi: int = 150) -> None:
    """A matplotlib figure as PNG, atomically; the figure is closed."""
    import matplotlib.pyplot as plt

    try:
        with replacing(path, suffix=".png") as tmp:
            fig.savefig(tmp, dpi=dpi, format="png")
    finally:
        plt.close(fig)


def _metadata_default(value: object) -> object:
    """JSON encoding of the numpy and path values metadata tends to contain."""
    import numpy as np

    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    raise TypeError(f"metadata value {value!r} of type {type(value).__name__} is not JSON serialisable")
