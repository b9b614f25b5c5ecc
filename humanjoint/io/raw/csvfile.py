"""The CSV reader: comma-separated text with a header line (docs/data-formats.md, "CSV files").

The numbers are parsed by pyarrow's CSV reader; the file's lines are scanned
beside it, so that a value that is not a number, a truncated line or a stray
separator is reported at its line of the file (the header is line 1), as is
every rule :func:`~.checks.validate` applies afterwards.
"""

from __future__ import annotations

import csv
import io
import re
from collections.abc import Mapping

import numpy as np

from ..errors import RawDataError
from .checks import Table, optional_columns, read_bytes, select_columns
from .contract import CONTRACT_COLUMNS, renamed

__all__ = ["CsvTable", "read_csv"]


class CsvTable(Table):
    """CSV columns plus the byte offsets needed to quote the file on errors."""

    def __init__(
        self,
        path: str,
        theta: str,
        target: str | None,
        data: bytes,
        starts: np.ndarray,
        ends: np.ndarray,
        names: list[str],
        line_index: np.ndarray | None,
    ) -> None:
        super().__init__(path, theta, target)
        self.data = data
        self.starts = starts
        self.ends = ends
        self.names = names
        # 0-based physical line index of every data row, or None if pandas and
        # the line scan disagree (then rows are reported by number).
        self.line_index = line_index

    def line(self, row: int) -> int | None:
        return None if self.line_index is None else int(self.line_index[row]) + 1

    def where(self, row: int) -> str:
        line = self.line(row)
        return f"data row {row + 1}" if line is None else f"line {line}"

    def cell(self, row: int, name: str) -> str:
        if self.line_index is None:
            return super().cell(row, name)
        index = self.line_index[row]
        fields = _split_line(self.data[self.starts[index] : self.ends[index]])
        position = self.names.index(name)
        text = fields[position] if position < len(fields) else ""
        return text if len(text) <= 40 else text[:37] + "..."


def _split_line(raw: bytes) -> list[str]:
    """Fields of one CSV line, as the csv module reads them."""
    text = raw.decode("utf-8", errors="replace").rstrip("\r")
    try:
        return next(csv.reader([text]), [])
    except csv.Error:
        return text.split(",")


def _is_blank(raw: bytes) -> bool:
    """Whether pandas skips this line as blank (only spaces, tabs and CR)."""
    return not raw.strip(b" \t\r")


def _line_bounds(data: bytes) -> tuple[np.ndarray, np.ndarray]:
    """Start and end byte offsets of every physical line (ends exclude the break)."""
    buf = np.frombuffer(data, dtype=np.uint8)
    # Like pandas, a CR not followed by LF also ends a line (classic Mac files).
    newline = buf == ord("\n")
    if b"\r" in data:
        lone_cr = buf == ord("\r")
        lone_cr[:-1] &= ~newline[1:]
        newline |= lone_cr
    breaks = np.flatnonzero(newline)
    starts = np.concatenate(([0], breaks + 1))
    ends = np.concatenate((breaks, [buf.size]))
    if starts[-1] >= buf.size:  # the file ends with a line break
        starts, ends = starts[:-1], ends[:-1]
    return starts, ends


def _blank_lines(data: bytes, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """Which lines hold only spaces, tabs and CR (pandas and this reader skip them), vectorised."""
    buf = np.frombuffer(data, dtype=np.uint8)
    ink = np.concatenate(([0], np.cumsum((buf != ord(" ")) & (buf != ord("\t")) & (buf != ord("\r")))))
    return ink[ends] - ink[starts] == 0


_ROW = re.compile(r"column #(\d+): Row #(\d+): CSV conversion error to \w+: invalid value '(.*)'$", re.S)


def _read_body(body: bytes, unique: list[str], table: CsvTable, rows: np.ndarray, n_fields: int, path: str):
    """The used columns as float64 by pyarrow's CSV reader; its bad rows become errors naming the file's line.

    ``rows`` maps pyarrow's row numbers (1-based, over the lines after the
    header that are not empty) to 0-based file lines. A line with the wrong
    number of fields is reported before a value that is not a number, as the
    field count is checked while the lines are split and the values after.
    """
    import pyarrow as pa
    from pyarrow import csv as pacsv

    invalid = []

    def on_invalid(row):
        if row.text.strip(" \t\r"):  # a line of spaces is blank, as pandas reads it
            invalid.append(row)
        return "skip"

    def line_of(number: int) -> int:
        return int(rows[number - 1]) + 1

    arrow = None
    try:
        arrow = pacsv.read_csv(
            io.BytesIO(body),
            # Latin-1 maps every byte, so a stray byte in an extra column (or a bad row's text) decodes;
            # the numbers are ASCII either way
            read_options=pacsv.ReadOptions(column_names=unique, use_threads=False, encoding="latin-1"),
            parse_options=pacsv.ParseOptions(invalid_row_handler=on_invalid),
            convert_options=pacsv.ConvertOptions(include_columns=table.used,
                                                 column_types={n: pa.float64() for n in table.used},
                                                 null_values=[""], strings_can_be_null=False))
    except pa.ArrowInvalid as exc:
        match = _ROW.search(str(exc))
        if not invalid and match:
            column, number = unique[int(match.group(1))], int(match.group(2))
            index = rows[number - 1]
            fields = _split_line(table.data[table.starts[index]:table.ends[index]])
            position = unique.index(column)
            text = fields[position] if position < len(fields) else match.group(3)
            text = text if len(text) <= 40 else text[:37] + "..."
            raise RawDataError(path, f"value {text!r} is not a number", line=line_of(number), column=column) from None
        if not invalid:
            raise RawDataError(path, f"cannot be parsed as CSV: {exc}") from None
    if invalid:
        row = invalid[0]
        count = row.actual_columns
        hint = "truncated or incomplete line" if count < n_fields else "a stray separator or a decimal comma?"
        raise RawDataError(path, f"line has {count} field(s) but the header has {n_fields} ({hint})",
                           line=line_of(row.number))
    return arrow


def read_csv(path: str, task: str, channels: Mapping[str, str] | None = None) -> CsvTable:
    """The used columns of a CSV file, under the contract's names (``channels``: contract name -> the file's)."""
    data = read_bytes(path)

    starts, ends = _line_bounds(data)
    header = next((i for i in range(starts.size) if not _is_blank(data[starts[i] : ends[i]])), None)
    if header is None:
        raise RawDataError(path, "file is empty (no header line, only blank lines)")
    header_line = header + 1
    try:
        # Lenient decoding, as for the data: a stray Latin-1 byte in an extra
        # column's name must not reject the file; required names stay ASCII.
        header_text = data[starts[header] : ends[header]].decode("utf-8-sig", errors="replace").rstrip("\r")
        names = [name.strip() for name in next(csv.reader([header_text]))]
    except csv.Error as exc:
        raise RawDataError(path, f"the header is not readable CSV text ({exc})", line=header_line) from exc
    file_names = list(names)
    if channels:
        names = renamed(names, channels, path, header_line)

    candidates = set(CONTRACT_COLUMNS)
    seen: set[str] = set()
    for name in names:
        if name in seen and name in candidates:
            raise RawDataError(path, "column name appears more than once in the header", header_line, name)
        seen.add(name)
    theta, target = select_columns(names, task, path, header_line)

    # pyarrow numbers the lines after the header that are not empty; the table's rows skip blank ones too
    lines = np.arange(header + 1, starts.size)
    buf = np.frombuffer(data, dtype=np.uint8)
    length = ends[lines] - starts[lines]
    length -= (length > 0) & (buf[np.maximum(ends[lines] - 1, 0)] == ord("\r"))  # CR of a CRLF line ending
    rows = lines[length > 0]
    line_index = rows[~_blank_lines(data, starts[rows], ends[rows])]
    if line_index.size == 0:
        raise RawDataError(path, "file has a header but no data rows")

    # pyarrow needs unique names; unused blank or repeated ones get placeholders.
    unique, taken = [], set()
    for i, name in enumerate(names):
        unique.append(name if name and name not in taken else f"\x00column{i}")
        taken.add(name)
    table = CsvTable(path, theta, target, data, starts, ends, names, line_index)
    table.optional = optional_columns(names, task)
    table.sources = {new: old for new, old in zip(names, file_names) if new != old}
    arrow = _read_body(data[starts[header + 1]:], unique, table, rows, len(names), path)
    if arrow.num_rows != line_index.size:
        table.line_index = None
    for name in table.used:
        table.columns[name] = arrow.column(name).to_numpy(zero_copy_only=False).astype(np.float64, copy=False)
    return table

