"""The checksum around a result-store entry: whatever the payload's encoding, the bytes
read back are the bytes written, or the entry is refused.

An entry is one JSON object whose last member is the payload, preceded by a sha256 of the
payload's exact bytes::

    {"format": ..., "key": ..., "checksum": "sha256:<64 hex>", "payload": <payload bytes>}

:func:`seal` writes that layout from a header and the payload's bytes (any JSON value:
the store's encoding of the payload is not this module's business); :func:`unseal` finds
the payload's bytes again, checks them against the checksum and returns the header and
the bytes. Any change to the payload (a sample edited, samples cut short, a truncated
file) fails the check; a header member that is not a plain string or integer, or a
missing checksum, fails too.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from typing import Any

__all__ = ["ChecksumError", "CHECKSUM_KEY", "seal", "unseal", "payload_checksum"]

#: The member holding the checksum.
CHECKSUM_KEY = "checksum"
_PAYLOAD_MARK = b',"payload":'
_PREFIX = "sha256:"


class ChecksumError(ValueError):
    """An entry's payload does not match its checksum, or it has none."""


def payload_checksum(payload: bytes) -> str:
    """``sha256:<hex>`` of the payload's bytes."""
    return _PREFIX + hashlib.sha256(payload).hexdigest()


def seal(header: Mapping[str, str | int], payload: bytes) -> bytes:
    """The entry's bytes: ``header``'s members (strings and integers only), the checksum,
    then ``payload`` (the payload's JSON bytes) as the last member."""
    for name, value in header.items():
        if not isinstance(value, str | int) or name in (CHECKSUM_KEY, "payload"):
            raise TypeError(f"entry header member {name!r} = {value!r}: expected a string "
                            "or an integer, not 'checksum' or 'payload'")
    head = json.dumps({**header, CHECKSUM_KEY: payload_checksum(payload)},
                      ensure_ascii=True, separators=(",", ":"))
    return head[:-1].encode("ascii") + _PAYLOAD_MARK + payload + b"}"


def unseal(raw: bytes) -> tuple[dict[str, Any], bytes]:
    """``(header, payload bytes)`` of an entry, or :class:`ChecksumError` (a
    ``ValueError``) when its payload fails the checksum or the layout is not
    :func:`seal`'s."""
    at = raw.find(_PAYLOAD_MARK)
    if at < 0 or not raw.endswith(b"}"):
        raise ChecksumError("not a checksummed entry (no payload member last)")
    try:
        header = json.loads(raw[:at].decode("ascii") + "}")
    except (UnicodeDecodeError, ValueError):
        raise ChecksumError("its header is not a JSON object of strings and "
                            "integers") from None
    if not isinstance(header, dict):
        raise ChecksumError("its header is not a JSON object")
    payload = raw[at + len(_PAYLOAD_MARK):-1]
    stated = header.get(CHECKSUM_KEY)
    if not isinstance(stated, str):
        raise ChecksumError("it has no checksum (written by an earlier famsec?)")
    actual = payload_checksum(payload)
    if stated != actual:
        raise ChecksumError(f"its payload fails its checksum (stated {stated[:15]}..., "
                            f"computed {actual[:15]}...): edited or damaged")
    return header, payload
