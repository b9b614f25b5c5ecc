"""Structural check of MATLAB v5 (-v6/-v7) files before :func:`scipy.io.loadmat` reads them.

Why: scipy's compiled v5 reader looks the data type code of every element up
in a fixed table without a bounds check, so one corrupted byte (an element
type, a class or complex flag) can crash the interpreter with a segmentation
fault instead of raising an exception (found by the fuzz test of
``tests/io``). This pure-Python walk mirrors the reader's traversal, lists the
variables and checks that a variable about to be loaded is a plain real
numeric array whose data element is well formed. It does not read the data.

Format: a 128-byte header (bytes 126-127 ``IM`` little- or ``MI``
big-endian), then top-level elements, each an 8-byte tag (type, byte count)
and its payload: ``miMATRIX`` (14), or ``miCOMPRESSED`` (15) holding one
zlib-compressed ``miMATRIX``. A matrix holds sub-elements: array flags,
dimensions, name, then the real (and imaginary) data. An element whose size
is at most 4 bytes may be stored as a "small data element", type and size
sharing the first 4 bytes of the tag.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass

__all__ = ["MatFormatError", "MatVariable", "check_numeric", "list_variables"]

MI_MATRIX = 14
MI_COMPRESSED = 15
#: Element types a numeric array's data may be stored as, with item sizes [bytes].
NUMERIC_ELEMENT_SIZE = {1: 1, 2: 1, 3: 2, 4: 2, 5: 4, 6: 4, 7: 4, 9: 8, 12: 8, 13: 8}
#: MATLAB classes of real numeric arrays: double, single, (u)int8 ... (u)int64.
NUMERIC_CLASSES = frozenset(range(6, 16))
CLASS_NAMES = {1: "cell", 2: "struct", 3: "object", 4: "char", 5: "sparse", 16: "function", 17: "opaque"}
_OPAQUE_CLASS = 17
_MAX_DIMS_BYTES = 128  # scipy reads at most 32 int32 dimensions
# Enough decompressed bytes for any matrix header: tag, flags, dims and name.
_HEADER_BYTES = 64 * 1024


class MatFormatError(ValueError):
    """The file is not a well-formed MATLAB v5 file."""


@dataclass(frozen=True)
class MatVariable:
    """Header of one top-level variable.

    Parameters
    ----------
    name : str
        Variable name.
    mclass : int
        MATLAB array class code (6 = double; see ``CLASS_NAMES``).
    is_complex, is_logical : bool
        Array flags.
    dims : tuple of int
        Array dimensions (empty for opaque objects).
    offset, size : int
        Byte offset and size of the top-level element's payload in the file.
    compressed : bool
        Whether the payload is an ``miCOMPRESSED`` element.
    """

    name: str
    mclass: int
    is_complex: bool
    is_logical: bool
    dims: tuple[int, ...]
    offset: int
    size: int
    compressed: bool

    @property
    def class_name(self) -> str:
        """Human-readable class."""
        return "numeric" if self.mclass in NUMERIC_CLASSES else CLASS_NAMES.get(self.mclass, f"class {self.mclass}")


def _order(data: bytes) -> str:
    if len(data) < 128:
        raise MatFormatError("file is shorter than the 128-byte MATLAB header")
    marker = data[126:128]
    if marker == b"IM":
        return "<"
    if marker == b"MI":
        return ">"
    raise MatFormatError("bad endian marker in the MATLAB header")


def _element(buf: bytes, pos: int, end: int, order: str) -> tuple[int, bytes, int]:
    """Type, payload and position after the data element at ``pos`` (bounded by ``end``)."""
    if pos + 8 > end:
        raise MatFormatError("truncated element tag")
    first, second = struct.unpack_from(order + "II", buf, pos)
    small_size = first >> 16
    if small_size:  # small data element: payload inside the tag
        if small_size > 4:
            raise MatFormatError("bad small data element")
        return first & 0xFFFF, buf[pos + 4 : pos + 4 + small_size], pos + 8
    start = pos + 8
    if start + second > end:
        raise MatFormatError("element runs past the end of its container")
    return first, buf[start : start + second], start + second + (-second % 8)


def _matrix(payload: bytes, order: str) -> tuple[int, bool, bool, tuple[int, ...], str, int]:
    """Class, flags, dims, name and data position of an ``miMATRIX`` payload."""
    end = len(payload)
    if end < 16:
        raise MatFormatError("truncated array flags")
    flags_class, _nzmax = struct.unpack_from(order + "II", payload, 8)  # the flags' own tag is not checked by scipy
    mclass = flags_class & 0xFF
    is_logical = bool(flags_class >> 9 & 1)
    is_complex = bool(flags_class >> 11 & 1)
    pos = 16
    dims: tuple[int, ...] = ()
    if mclass != _OPAQUE_CLASS:
        kind, raw_dims, pos = _element(payload, pos, end, order)
        if kind not in (5, 6) or len(raw_dims) > _MAX_DIMS_BYTES or len(raw_dims) % 4:
            raise MatFormatError("bad array dimensions")
        dims = struct.unpack(order + "i" * (len(raw_dims) // 4), raw_dims)
        if any(d < 0 for d in dims):
            raise MatFormatError("negative array dimension")
    kind, raw_name, pos = _element(payload, pos, end, order)
    if kind not in (1, 16):
        raise MatFormatError("bad variable name element")
    return mclass, is_complex, is_logical, dims, raw_name.decode("latin1"), pos


def _top_level(data: bytes, offset: int, size: int, compressed: bool, order: str, limit: int | None) -> bytes:
    """The ``miMATRIX`` payload of a top-level element (at most ``limit`` bytes of it)."""
    payload = data[offset : offset + size]
    if compressed:
        try:
            inflater = zlib.decompressobj()
            payload = inflater.decompress(payload, 0 if limit is None else limit + 8)
        except zlib.error as exc:
            raise MatFormatError(f"corrupt compressed variable ({exc})") from exc
        if len(payload) < 8:
            raise MatFormatError("truncated compressed variable")
        kind, inner = struct.unpack_from(order + "II", payload, 0)
        if kind != MI_MATRIX:
            raise MatFormatError(f"expected a matrix inside a compressed element, got type {kind}")
        payload = payload[8 : 8 + inner]
    return payload if limit is None else payload[:limit]


def list_variables(data: bytes) -> dict[str, MatVariable]:
    """Headers of the top-level variables of a v5 file (first one of each name).

    Raises
    ------
    MatFormatError
        If any top-level element is malformed.
    """
    order = _order(data)
    variables: dict[str, MatVariable] = {}
    pos = 128
    while pos < len(data):
        if pos + 8 > len(data):
            raise MatFormatError("truncated variable tag at the end of the file")
        kind, size = struct.unpack_from(order + "II", data, pos)
        offset = pos + 8
        if size == 0 or offset + size > len(data):
            raise MatFormatError("variable element is empty or runs past the end of the file")
        if kind not in (MI_MATRIX, MI_COMPRESSED):
            raise MatFormatError(f"expected a matrix or compressed element, got type {kind}")
        compressed = kind == MI_COMPRESSED
        header = _top_level(data, offset, size, compressed, order, _HEADER_BYTES)
        mclass, is_complex, is_logical, dims, name, _ = _matrix(header, order)
        variables.setdefault(name, MatVariable(name, mclass, is_complex, is_logical, dims, offset, size, compressed))
        pos = offset + size
    return variables


def check_numeric(data: bytes, var: MatVariable, *, logical: bool = False) -> None:
    """Check that ``var`` is a real, non-logical (``logical=True``: or logical) numeric array with a well-formed data element.

    Raises
    ------
    MatFormatError
        Naming what is wrong.
    """
    if var.mclass not in NUMERIC_CLASSES:
        raise MatFormatError(f"is a {var.class_name} array, not a numeric one")
    if var.is_complex:
        raise MatFormatError("is complex; values must be real")
    if var.is_logical and not logical:
        raise MatFormatError("is logical, not numeric")
    order = _order(data)
    payload = _top_level(data, var.offset, var.size, var.compressed, order, None)
    *_, pos = _matrix(payload, order)
    kind, values, _ = _element(payload, pos, len(payload), order)
    itemsize = NUMERIC_ELEMENT_SIZE.get(kind)
    if itemsize is None:
        raise MatFormatError(f"has data of unknown element type {kind}")
    count = 1
    for d in var.dims:
        count *= d
    if len(values) != count * itemsize:
        raise MatFormatError(f"holds {len(values)} data bytes, not the {count} values its dimensions declare")
