"""The checksum around a result-store entry: whatever the payload's encoding, the bytes
read back are the bytes written, or the entry is refused.

An entry is one JSON object: a header of strings and integers, the payload as the member
``payload``, and last a fixed-length trailer holding the sha256 of the payload's exact
bytes::

    {"format": ..., "key": ..., "payload": <payload bytes>,"checksum":"sha256:<64 hex>"}

With the checksum after the payload, :class:`EntryWriter` writes an entry as its payload
comes, piece by piece, feeding each piece to the checksum and to the file, so the payload
never has to be in memory whole; :func:`read_entry` reads it back as a stream the same
way. Entries written before (store format 2) hold the checksum in the header, before the
payload (``{..., "checksum": "sha256:...", "payload": <payload bytes>}``); they are read
too. :func:`seal` and :func:`unseal` do the same for a payload held in memory.

Any change to the payload (a value edited, values cut short, a truncated file) fails the
check; a header member that is not a plain string or integer, or a missing checksum,
fails too.
"""

from __future__ import annotations

import hashlib
import io
import json
import re
from collections.abc import Callable, Mapping
from typing import Any, BinaryIO

__all__ = ["ChecksumError", "CHECKSUM_KEY", "TRAILER_BYTES", "EntryWriter", "read_entry",
           "seal", "unseal", "payload_checksum"]

#: The member holding the checksum.
CHECKSUM_KEY = "checksum"
_PAYLOAD_MARK = b',"payload":'
_PREFIX = "sha256:"
_TRAILER_RE = re.compile(rb',"checksum":"sha256:([0-9a-f]{64})"\}')
#: Length of the trailer ``,"checksum":"sha256:<64 hex>"}``.
TRAILER_BYTES = len(b',"checksum":"sha256:"}') + 64
_HEADER_LIMIT = 1 << 16  # a header is a few hundred bytes
_READ_CHUNK = 1 << 20


class ChecksumError(ValueError):
    """An entry's payload does not match its checksum, or it has none."""


def payload_checksum(payload: bytes) -> str:
    """``sha256:<hex>`` of the payload's bytes."""
    return _PREFIX + hashlib.sha256(payload).hexdigest()


def _header_bytes(header: Mapping[str, str | int]) -> bytes:
    for name, value in header.items():
        if not isinstance(value, str | int) or name in (CHECKSUM_KEY, "payload"):
            raise TypeError(f"entry header member {name!r} = {value!r}: expected a string "
                            "or an integer, not 'checksum' or 'payload'")
    head = json.dumps(dict(header), ensure_ascii=True, separators=(",", ":"))
    return head[:-1].encode("ascii") + _PAYLOAD_MARK


class EntryWriter:
    """Writes an entry to ``sink`` as its payload comes: the header now, each
    :meth:`write` of payload bytes as it is given (and into the checksum), the trailer
    with the checksum on :meth:`close`."""

    def __init__(self, sink: BinaryIO, header: Mapping[str, str | int]) -> None:
        self._sink = sink
        self._hash = hashlib.sha256()
        sink.write(_header_bytes(header))

    def write(self, piece: bytes) -> None:
        """Append payload bytes."""
        self._hash.update(piece)
        self._sink.write(piece)

    def close(self) -> str:
        """Write the trailer; returns the checksum (``sha256:<hex>``)."""
        digest = self._hash.hexdigest()
        self._sink.write(f',"{CHECKSUM_KEY}":"{_PREFIX}{digest}"}}'.encode("ascii"))
        return _PREFIX + digest


def seal(header: Mapping[str, str | int], payload: bytes) -> bytes:
    """The entry's bytes: ``header``'s members (strings and integers only), ``payload``
    (the payload's JSON bytes), then the checksum."""
    out = io.BytesIO()
    writer = EntryWriter(out, header)
    writer.write(payload)
    writer.close()
    return out.getvalue()


def read_entry(stream: BinaryIO,
               consumer: Callable[[dict[str, Any]], Callable[[bytes], None]]
               ) -> dict[str, Any]:
    """Read an entry from ``stream``: its header is returned, its payload bytes go a
    piece at a time as they are read to ``consumer(header)`` (a function of the bytes,
    chosen once the header is read), and :class:`ChecksumError` (a ``ValueError``) is
    raised at the end when they fail the checksum or the layout is neither this one's nor
    format 2's. The consumer sees the bytes before they are checked: what it builds may
    be used only once this returns."""
    buf = b""
    while (at := buf.find(_PAYLOAD_MARK)) < 0:
        chunk = stream.read(_READ_CHUNK)
        if not chunk or len(buf) > _HEADER_LIMIT:
            raise ChecksumError("not a checksummed entry (no payload member)")
        buf += chunk
    try:
        header = json.loads(buf[:at].decode("ascii") + "}")
    except (UnicodeDecodeError, ValueError):
        raise ChecksumError("its header is not a JSON object of strings and "
                            "integers") from None
    if not isinstance(header, dict):
        raise ChecksumError("its header is not a JSON object")
    stated = header.get(CHECKSUM_KEY)  # format 2: the checksum before the payload
    if stated is not None and not isinstance(stated, str):
        raise ChecksumError("its checksum is not text")
    consume = consumer(header)
    digest = hashlib.sha256()
    hold = buf[at + len(_PAYLOAD_MARK):]
    while chunk := stream.read(_READ_CHUNK):
        hold += chunk
        if len(hold) > 2 * TRAILER_BYTES:
            piece, hold = hold[:-TRAILER_BYTES], hold[-TRAILER_BYTES:]
            digest.update(piece)
            consume(piece)
    if stated is None:
        m = _TRAILER_RE.fullmatch(hold, max(0, len(hold) - TRAILER_BYTES))
        if m is None:
            raise ChecksumError("it has no checksum at its end (truncated, or written by "
                                "an earlier famsec?)")
        stated, tail = _PREFIX + m.group(1).decode("ascii"), hold[:m.start()]
    elif hold.endswith(b"}"):
        tail = hold[:-1]
    else:
        raise ChecksumError("not a checksummed entry (no payload member last)")
    digest.update(tail)
    consume(tail)
    actual = _PREFIX + digest.hexdigest()
    if stated != actual:
        raise ChecksumError(f"its payload fails its checksum (stated {stated[:15]}..., "
                            f"computed {actual[:15]}...): edited or damaged")
    return header


def unseal(raw: bytes) -> tuple[dict[str, Any], bytes]:
    """``(header, payload bytes)`` of an entry held in memory (this layout or format 2's),
    or :class:`ChecksumError` as :func:`read_entry`."""
    pieces: list[bytes] = []
    header = read_entry(io.BytesIO(raw), lambda _header: pieces.append)
    return header, b"".join(pieces)
