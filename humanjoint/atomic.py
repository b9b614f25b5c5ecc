"""Writing result files so that a reader never sees half of one.

Each writer puts the data in a hidden temporary file beside the target and
renames it into place (``os.replace`` is atomic on one file system); on any
error the temporary file is removed and the target is left as it was.
"""

from __future__ import annotations

import contextlib
import json
import os
import secrets
from pathlib import Path


@contextlib.contextmanager
def replacing(path, suffix: str = ".tmp"):
    """Yield a temporary path beside ``path``; rename it onto ``path`` on success."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # dot-prefixed, so that globs such as trial*.parquet never see it
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}{suffix}")
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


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
