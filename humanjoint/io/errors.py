"""Exceptions raised when input data or configuration break the project's contract."""

from __future__ import annotations

import os

from ..errors import ConfigError  # noqa: F401  (re-exported)

__all__ = ["ConfigError", "RawDataError"]


class RawDataError(ValueError):
    """A raw trial file breaks a rule of the raw data format (docs/data-formats.md).

    Parameters
    ----------
    path : str or os.PathLike
        The offending file.
    rule : str
        The rule broken, human readable (one line; newlines are folded).
    line : int, optional
        1-based line number in the file (the header is line 1); None for
        ``.mat`` files or when the problem concerns no particular line.
    column : str, optional
        Column (CSV) or variable (``.mat``) name the problem concerns.

    Notes
    -----
    ``str(err)`` is a single line, ``"{path}: line {line}, column {column}: {rule}"``,
    with the parts that are None left out.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        rule: str,
        line: int | None = None,
        column: str | None = None,
    ) -> None:
        self.path = os.fspath(path)
        # One line per error keeps logs and Snakemake's error summary readable.
        self.rule = " ".join(str(rule).split())
        self.line = None if line is None else int(line)
        self.column = None if column is None else str(column)
        super().__init__(self._message())

    def _message(self) -> str:
        where = []
        if self.line is not None:
            where.append(f"line {self.line}")
        if self.column is not None:
            where.append(f"column {self.column}")
        prefix = f"{self.path}: " + (", ".join(where) + ": " if where else "")
        return prefix + self.rule

    def __str__(self) -> str:
        return self._message()

    def __reduce__(self):
        # Keep the attributes across pickling (multiprocessing, Snakemake workers).
        return (type(self), (self.path, self.rule, self.line, self.column))
