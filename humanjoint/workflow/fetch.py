"""A published raw file fetched by the workflow itself, pinned by its SHA-256 (docs/data-formats.md, "Real data").

A subject's recording may name where its file is published (``url``) and the
file's SHA-256 (``sha256``): rule ``fetch_raw`` then downloads it to
``{raw_dir}/{file}`` when it is not there. The download goes to a temporary
file beside the target and becomes the target only once its checksum
matches, so a cut-off or altered download never passes for the file. Without
network the job stops with one line: which file to put where.
"""

from __future__ import annotations

import hashlib
import urllib.error
import urllib.request
from pathlib import Path

__all__ = ["FetchError", "fetch", "sha256_of", "write_record"]

_CHUNK = 1 << 20


class FetchError(RuntimeError):
    """A published file that could not be fetched or is not the file pinned; the message is one line."""


def sha256_of(path) -> str:
    """Hex SHA-256 of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as stream:
        for chunk in iter(lambda: stream.read(_CHUNK), b""):
            digest.update(chunk)
    return digest.hexdigest()


def _put_by_hand(dest: Path, url: str, sha256: str) -> str:
    return f"put the file {url} (sha256 {sha256}) at {dest} and run again"


def fetch(url: str, sha256: str, dest, *, timeout_s: float = 60.0) -> Path:
    """Download ``url`` to ``dest`` unless ``dest`` already holds the file whose SHA-256 is ``sha256``.

    Parameters
    ----------
    url : str
        Where the file is published (``http``, ``https`` or ``file`` URL).
    sha256 : str
        The file's SHA-256, hex: the download must match it.
    dest : path-like
        Where the file goes (``{raw_dir}/{file}`` of the recording).
    timeout_s : float
        Seconds without an answer from the server before the download is given up [s].

    Raises
    ------
    FetchError
        One line: the server cannot be reached or answers with an error (what
        to put where instead), or the file it sends is not the one pinned.
    """
    dest = Path(dest)
    sha256 = sha256.lower()
    if dest.is_file():
        found = sha256_of(dest)
        if found == sha256:
            return dest
        raise FetchError(f"{dest} is there but its sha256 is {found}, not {sha256}: remove it, or "
                         + _put_by_hand(dest, url, sha256))
    from .atomic import replacing

    digest = hashlib.sha256()
    # the project's atomic writer: a download cut off or refused leaves no file at dest, and a stale one is removed
    with replacing(dest, ".part") as partial:
        try:
            with urllib.request.urlopen(url, timeout=timeout_s) as answer, open(partial, "wb") as out:
                for chunk in iter(lambda: answer.read(_CHUNK), b""):
                    digest.update(chunk)
                    out.write(chunk)
        except (urllib.error.URLError, OSError, ValueError) as exc:
            reason = getattr(exc, "reason", None) or exc
            reason = getattr(reason, "strerror", None) or reason  # "Connection refused", not "[Errno 111] ..."
            raise FetchError(f"cannot download {url} ({reason}): " + _put_by_hand(dest, url, sha256)) from None
        if digest.hexdigest() != sha256:
            raise FetchError(f"{url} sent a file whose sha256 is {digest.hexdigest()}, not the pinned {sha256}: "
                             + _put_by_hand(dest, url, sha256))
    return dest


def write_record(record, path, url: str, sha256: str) -> Path:
    """Write rule ``fetch_raw``'s output: a JSON record of the file that is now at ``path`` (its absolute path,
    URL and SHA-256), atomically (:func:`humanjoint.workflow.atomic.write_json`: a cut-off job leaves no record)."""
    from .atomic import write_json

    write_json({"path": str(Path(path).resolve()), "url": url, "sha256": sha256}, record)
    return Path(record)
