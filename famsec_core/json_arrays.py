"""JSON with numpy arrays in it: written in pieces, and read back without building a Python
object per value.

:func:`iter_json` yields the JSON text of a value piece by piece, so a document holding
arrays of millions of numbers is never one string in memory. Its ``arrays`` argument says
how a numpy array is written:

* ``"list"``: as the JSON list ``json.dumps`` writes for ``array.tolist()`` (the same
  text, for any ``indent``), built a chunk of :data:`CHUNK` values at a time;
* ``"base64"``: a numeric array (one of :data:`ARRAY_DTYPES`) as the object
  ``{"dtype": "<f8", "n": N, "base64": "..."}`` (``"shape"`` too when it is not 1-D,
  before ``"base64"``): its ``N`` values' little-endian bytes in base64. The bytes are
  encoded a chunk of :data:`CHUNK` values at a time; a chunk's length in bytes is a
  multiple of 3, so the pieces concatenate to the base64 of the whole. Other arrays
  (objects, strings) are written as lists.

In ``"base64"`` mode a mapping key ``"base64"`` is reserved for those objects (a payload
mapping that has one is refused), so that :class:`ArraySplitter` can take every base64
text out of a document as it is read, and :func:`loads` decodes each into a read-only
array with ``np.frombuffer``: the values come back bit for bit (``-0.0``, subnormals,
NaN payloads), with their dtype, and no Python float or int is built for them.
"""

from __future__ import annotations

import binascii
import json
import math
import re
from collections.abc import Iterable, Iterator, Mapping
from typing import Any

import numpy as np

from .values import to_jsonable

__all__ = ["ARRAY_DTYPES", "CHUNK", "ARRAY_KEY", "iter_json", "batched", "ArraySplitter",
           "loads"]

#: The dtypes written as base64 (little-endian ``numpy`` dtype strings).
ARRAY_DTYPES = ("<f8", "<f4", "<i8", "<i4", "<i2", "|i1", "<u8", "<u4", "<u2", "|u1", "|b1")
#: Values per piece: a multiple of 3, so every chunk's bytes are too.
CHUNK = 3 * 2**16
#: The member of an array object holding its base64 text (a reserved key).
ARRAY_KEY = "base64"
_ARRAY_MEMBERS = (frozenset({"dtype", "n", ARRAY_KEY}),
                  frozenset({"dtype", "n", "shape", ARRAY_KEY}))
_MODES = ("list", "base64")


def _base64_dtype(arr: np.ndarray) -> np.dtype[Any] | None:
    """The little-endian dtype ``arr`` is written as in base64, or None (a list)."""
    if arr.dtype.kind not in "biuf":
        return None
    dtype = np.dtype(arr.dtype.str.replace(">", "<"))
    return dtype if dtype.str in ARRAY_DTYPES else None


class _Writer:
    def __init__(self, indent: int | None, ensure_ascii: bool, arrays: str) -> None:
        if arrays not in _MODES:
            raise ValueError(f"arrays={arrays!r}: expected one of {', '.join(_MODES)}")
        self.indent = indent
        self.ensure_ascii = ensure_ascii
        self.base64 = arrays == "base64"
        self.item_sep, self.key_sep = (",", ":") if indent is None else (",", ": ")

    def _newline(self, level: int) -> str:
        return "" if self.indent is None else "\n" + " " * (self.indent * level)

    def _scalar(self, value: Any) -> str:
        return json.dumps(value, ensure_ascii=self.ensure_ascii, allow_nan=False)

    def plain(self, value: Any, level: int) -> str | None:
        """``value``'s text by ``json.dumps`` when it holds no array, no famsec value and
        (in base64 mode) no key ``"base64"``; else None."""
        try:
            text = json.dumps(value, indent=self.indent, ensure_ascii=self.ensure_ascii,
                              separators=(self.item_sep, self.key_sep), allow_nan=False,
                              default=_not_plain)
        except _NotPlainError:
            return None
        if self.base64 and f'"{ARRAY_KEY}"' in text:
            return None  # walked, to refuse the key (or to find it is a string's value)
        return text.replace("\n", self._newline(level)) if self.indent and level else text

    def value(self, value: Any, level: int) -> Iterator[str]:
        if isinstance(value, dict | list | tuple) and \
                (text := self.plain(value, level)) is not None:
            yield text
        elif isinstance(value, np.ndarray):
            yield from self.array(value, level)
        elif isinstance(value, Mapping):
            yield from self.mapping(value, level)
        elif isinstance(value, list | tuple):
            yield from self.sequence(value, level)
        elif value is None or isinstance(value, str | bool | int | float):
            yield self._scalar(value)
        else:
            converted = to_jsonable(value)
            if converted is value:  # not something famsec knows how to write
                raise TypeError(f"Object of type {type(value).__name__} is not JSON "
                                "serializable")
            yield from self.value(converted, level)

    def mapping(self, value: Mapping[Any, Any], level: int) -> Iterator[str]:
        if not value:
            yield "{}"
            return
        inner = self._newline(level + 1)
        yield "{"
        for i, (key, item) in enumerate(value.items()):
            if not isinstance(key, str):
                raise TypeError(f"mapping key {key!r} is not a string")
            if self.base64 and key == ARRAY_KEY:
                raise ValueError(f"the mapping key {ARRAY_KEY!r} is reserved for arrays")
            yield (self.item_sep if i else "") + inner + self._scalar(key) + self.key_sep
            yield from self.value(item, level + 1)
        yield self._newline(level) + "}"

    def sequence(self, value: Any, level: int) -> Iterator[str]:
        if not len(value):
            yield "[]"
            return
        inner = self._newline(level + 1)
        yield "["
        for i, item in enumerate(value):
            yield (self.item_sep if i else "") + inner
            yield from self.value(item, level + 1)
        yield self._newline(level) + "]"

    def array(self, arr: np.ndarray, level: int) -> Iterator[str]:
        dtype = _base64_dtype(arr) if self.base64 else None
        if dtype is not None:
            yield from self.array_object(arr, dtype)
        elif arr.dtype.kind not in "biuf" or arr.ndim != 1:
            if arr.ndim == 0:
                yield from self.value(arr.item(), level)
            else:  # rows (or objects) one chunk at a time
                yield from self.sequence(_Rows(arr), level)
        elif not arr.size:
            yield "[]"
        else:
            sep = self.item_sep + self._newline(level + 1)
            yield "[" + self._newline(level + 1)
            for start in range(0, arr.size, CHUNK):
                chunk = arr[start:start + CHUNK]
                if chunk.dtype.kind == "f" and not np.isfinite(chunk).all():
                    raise ValueError("Out of range float values are not JSON compliant")
                values = chunk.tolist()
                yield (sep if start else "") + sep.join(
                    map(float.__repr__ if chunk.dtype.kind == "f" else _int_text, values))
            yield self._newline(level) + "]"

    def array_object(self, arr: np.ndarray, dtype: np.dtype[Any]) -> Iterator[str]:
        flat = arr.reshape(-1)
        head = f'{{"dtype":"{dtype.str}","n":{flat.size},'
        if arr.ndim != 1:
            head += f'"shape":[{",".join(str(int(s)) for s in arr.shape)}],'
        yield head + f'"{ARRAY_KEY}":"'
        for start in range(0, flat.size, CHUNK):
            chunk = np.ascontiguousarray(flat[start:start + CHUNK], dtype=dtype)
            yield binascii.b2a_base64(chunk.data.cast("B"), newline=False).decode("ascii")
        yield '"}'


class _NotPlainError(Exception):
    """A value ``json.dumps`` cannot write as it is (an array, a famsec value)."""


def _not_plain(_value: Any) -> Any:
    raise _NotPlainError


def _int_text(value: Any) -> str:
    return "true" if value is True else "false" if value is False else str(value)


class _Rows:
    """The first-axis entries of an array, ``tolist`` of a chunk at a time."""

    def __init__(self, arr: np.ndarray) -> None:
        self.arr = arr

    def __len__(self) -> int:
        return int(self.arr.shape[0])

    def __iter__(self) -> Iterator[Any]:
        for start in range(0, len(self), CHUNK):
            yield from self.arr[start:start + CHUNK].tolist()


def iter_json(value: Any, *, indent: int | None = None, ensure_ascii: bool = True,
              arrays: str = "list") -> Iterator[str]:
    """The JSON text of ``value`` in pieces: mappings with string keys, lists, tuples,
    numpy arrays and scalars, strings, numbers, None, and famsec values (``to_json``).

    Without arrays the text is ``json.dumps(value, indent=indent,
    ensure_ascii=ensure_ascii, allow_nan=False)``'s, except that with ``indent=None`` the
    separators are compact (``,`` and ``:``). NaN and infinities are refused
    (``ValueError``) except inside base64 arrays, which hold any value exactly.
    """
    return _Writer(indent, ensure_ascii, arrays).value(value, 0)


def batched(pieces: Iterable[str], size: int = 1 << 20) -> Iterator[bytes]:
    """``pieces`` (e.g. :func:`iter_json`'s) joined into UTF-8 blocks of about ``size``
    characters, to write with few calls."""
    block: list[str] = []
    length = 0
    for piece in pieces:
        block.append(piece)
        length += len(piece)
        if length >= size:
            yield "".join(block).encode("utf-8")
            block, length = [], 0
    if block:
        yield "".join(block).encode("utf-8")


# -- reading ----------------------------------------------------------------------------

#: The start of an array object's base64 text (a JSON key ``"base64"`` after ``{`` or
#: ``,``; in valid JSON only a key matches, never text inside a string).
_OPEN = re.compile(rb'[{,][ \t\n\r]{0,16}"base64"[ \t\n\r]{0,16}:[ \t\n\r]{0,16}"')
_HOLD = 64  # longer than any match of _OPEN
_PLACEHOLDER = "#"  # not a base64 character


class ArraySplitter:
    """Takes the base64 text of every array object out of a JSON document fed to it in
    pieces (:meth:`feed`), decoding it as it comes; :meth:`finish` gives the rest of the
    document (each base64 text replaced by ``#k``, its position) and the decoded bytes.
    """

    def __init__(self) -> None:
        self._skeleton = bytearray()
        self._pending = b""
        self._arrays: list[bytearray] = []
        self._inside = False
        self._padded = False

    def feed(self, data: bytes | memoryview) -> None:
        buf = self._pending + bytes(data) if self._pending else bytes(data)
        view = memoryview(buf)
        pos = 0
        while True:
            if not self._inside:
                m = _OPEN.search(buf, pos)
                if m is None:
                    cut = max(pos, len(buf) - _HOLD)
                    self._skeleton += view[pos:cut]
                    self._pending = buf[cut:]
                    return
                self._skeleton += view[pos:m.end()]
                self._skeleton += f"{_PLACEHOLDER}{len(self._arrays)}".encode("ascii")
                self._arrays.append(bytearray())
                self._inside, self._padded, pos = True, False, m.end()
                continue
            end = buf.find(b'"', pos)
            usable = end if end >= 0 else pos + (len(buf) - pos) // 4 * 4
            if usable > pos:
                if self._padded:
                    raise ValueError("base64 text goes on after its padding")
                self._arrays[-1] += binascii.a2b_base64(view[pos:usable], strict_mode=True)
                self._padded = buf[usable - 1] == ord("=")
            if end < 0:
                self._pending = buf[usable:]
                return
            self._inside, pos = False, end

    def finish(self) -> tuple[bytearray, list[bytearray]]:
        """The document without its base64 texts, and their bytes in order."""
        if self._inside:
            raise ValueError("the document ends inside a base64 text")
        self._skeleton += self._pending
        self._pending = b""
        return self._skeleton, self._arrays


def _decode_array(obj: dict[str, Any], data: bytes | bytearray) -> np.ndarray:
    dtype = obj["dtype"]
    if dtype not in ARRAY_DTYPES:
        raise ValueError(f"array dtype {dtype!r} is not one of {', '.join(ARRAY_DTYPES)}")
    n = obj["n"]
    if not isinstance(n, int) or isinstance(n, bool) or n < 0:
        raise ValueError(f"array length n={n!r} is not an integer >= 0")
    size = np.dtype(dtype).itemsize
    if len(data) != n * size:
        raise ValueError(f"an array of n={n} {dtype} holds {len(data)} bytes; expected "
                         f"{n * size}")
    arr = np.frombuffer(data, dtype=dtype)
    if "shape" in obj:
        shape = obj["shape"]
        if not isinstance(shape, list) or not all(isinstance(s, int) and s >= 0
                                                  for s in shape) or math.prod(shape) != n:
            raise ValueError(f"array shape {shape!r} does not hold n={n} values")
        arr = arr.reshape(shape)
    arr.setflags(write=False)
    return arr


def loads(skeleton: bytes | bytearray, arrays: list[bytearray] | None = None) -> Any:
    """The value of a JSON document, its array objects as read-only numpy arrays.

    ``skeleton`` and ``arrays`` are :meth:`ArraySplitter.finish`'s; a document whose
    base64 texts are still in it (``arrays`` None or empty) is read as well. ValueError
    when an array object is malformed: a dtype not in :data:`ARRAY_DTYPES`, bytes that are
    not ``n`` values, other members, or base64 texts out of place.
    """
    found = arrays or []
    used = 0

    def hook(obj: dict[str, Any]) -> Any:
        nonlocal used
        if ARRAY_KEY not in obj:
            return obj
        if frozenset(obj) not in _ARRAY_MEMBERS:
            raise ValueError(f"an array object has the members {sorted(obj)}; expected "
                             "dtype, n, base64 (and shape)")
        text = obj[ARRAY_KEY]
        if not isinstance(text, str):
            raise ValueError(f"an array's base64 is {type(text).__name__}; expected text")
        if text.startswith(_PLACEHOLDER):
            if text != f"{_PLACEHOLDER}{used}" or used >= len(found):
                raise ValueError("the document's base64 texts are out of place")
            data: bytes | bytearray = found[used]
            found[used] = bytearray()  # the array owns its bytes from now on
            used += 1
        else:
            data = binascii.a2b_base64(text.encode("ascii"), strict_mode=True)
        return _decode_array(obj, data)

    value = json.loads(skeleton, object_hook=hook)
    if used != len(found):
        raise ValueError(f"{len(found) - used} base64 text(s) outside an array object")
    return value
