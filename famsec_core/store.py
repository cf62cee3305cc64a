"""The project's one result store: finished work kept on disk as (gzipped) JSON.

Entries live under ``<root>/<namespace>/<key[:2]>/<key>.json.gz`` (or ``.json`` when
written uncompressed). A key is normally :func:`~famsec_core.keys.make_key` of the full
description of the work (configuration, seed, sizes, code versions), so any change to any
of them is a different entry; the key is of the work, not of the encoding. The simulation
engine keeps reward distributions in the ``distributions`` namespace; other parts of
famsec (surrogate datasets, resumable experiments) keep their own JSON payloads in
namespaces of their own.

Each entry is one JSON document, an envelope around the payload, closed by a sha256 of the
payload's bytes (:mod:`famsec_core.entry_checksum`)::

    {"format": "famsec-store", "format_version": 3, "namespace": ..., "key": ...,
     "written": "2026-01-01T00:00:00Z", "payload": ..., "checksum": "sha256:..."}

Entries are streamed both ways. Writing, the payload is encoded a piece at a time
(:func:`~famsec_core.json_arrays.iter_json`; a numeric numpy array as
``{"dtype": "<f8", "n": N, "base64": "..."}``, the base64 of its little-endian bytes, a
chunk at a time), each piece going into the checksum and the gzip stream of the entry's
temporary file, the checksum last. Reading, the file is decompressed a piece at a time
into the checksum and an :class:`~famsec_core.json_arrays.ArraySplitter`, which decodes
each base64 text as it comes; arrays come back as read-only numpy arrays over their bytes,
bit for bit, without a Python object per value. Entries of format 2 (checksum before the
payload, arrays as JSON lists) are read too.

Writes are atomic (:func:`~famsec_core.atomic_files.atomic_writer`): the bytes go to a
temporary file in the entry's folder, are flushed and fsynced, and the file is renamed
over the entry (``os.replace``), so readers see the old entry or the new one, never a
mixture; a write that fails removes its temporary file, and a killed writer leaves at most
a stray one (removed by :meth:`ResultStore.clear`). An entry that cannot be read
(truncated by a disk fault, edited by hand so its payload fails the checksum, an array
object that is malformed, written by an earlier famsec without a checksum or by a newer
one) is a miss, and so is a reward distribution whose contents disagree with themselves
(samples, episode records, outcome totals and the episode count of its provenance): it is
reported with one :class:`StoreWarning` and listed in :attr:`ResultStore.problems`, and
the next write replaces it. Nothing is ever pickled. A distribution keeps every column of
its episode table (a partially observed run's observations and beliefs too); entries from
before those columns read as before.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import gzip
import json
import os
import re
import sys
import warnings
import zlib
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import attrs

from .atomic_files import atomic_writer, is_temporary_file
from .entry_checksum import EntryWriter, read_entry
from .errors import StoreError
from .json_arrays import ArraySplitter, batched, iter_json, loads
from .keys import canonical_json
from .values import FrozenMapping, RewardDistribution, to_jsonable

__all__ = [
    "STORE_ENV",
    "FORMAT",
    "FORMAT_VERSION",
    "DISTRIBUTIONS",
    "StoreWarning",
    "StoreInfo",
    "ResultStore",
    "default_root",
    "entry_folders",
]

#: Environment variable naming the store's root folder.
STORE_ENV = "FAMSEC_STORE"
#: The ``format`` recorded in each entry of the store.
FORMAT = "famsec-store"
#: 3: the checksum follows the payload, so entries are written as they are encoded, and
#: numeric arrays are base64 of their bytes (:mod:`famsec_core.json_arrays`); entries of
#: version 2 (checksum before the payload, arrays as JSON lists) are read as well; those of
#: version 1 have no checksum and are misses.
FORMAT_VERSION = 3
#: Namespace of the simulation engine's reward distributions.
DISTRIBUTIONS = "distributions"

_NAMESPACE_RE = re.compile(r"^[a-z0-9][a-z0-9_.-]{0,63}$")


def entry_folders(root: str | os.PathLike[str]) -> set[str]:
    """The names of the folders directly under a store's ``root`` that are the store's:
    the engine's namespace (:data:`DISTRIBUTIONS`), whether it exists yet or not, and every
    namespace folder that holds an entry. Other folders there (a user's) are not."""
    names = {DISTRIBUTIONS}
    with contextlib.suppress(OSError):
        for p in Path(root).iterdir():
            if p.is_dir() and _NAMESPACE_RE.match(p.name) and _holds_entries(p):
                names.add(p.name)
    return names


def _holds_entries(folder: Path) -> bool:
    """Whether ``folder`` holds a store entry in one of its subfolders (``xx/KEY.json.gz``)."""
    try:
        return any(q.name.endswith(_SUFFIXES) for sub in folder.iterdir() if sub.is_dir()
                   for q in sub.iterdir())
    except OSError:
        return False
_KEY_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,127}$")
_SUFFIXES = (".json.gz", ".json")
_READ_ERRORS = (OSError, EOFError, zlib.error, UnicodeDecodeError, ValueError, KeyError,
                TypeError)


class StoreWarning(UserWarning):
    """A store entry could not be read and was treated as a miss."""


def default_root() -> Path:
    """``$FAMSEC_STORE`` if set, else the per-user cache folder's ``famsec/store``.

    The cache folder is ``$XDG_CACHE_HOME`` or ``~/.cache`` on Linux and other POSIX
    systems, ``~/Library/Caches`` on macOS and ``%LOCALAPPDATA%`` on Windows.
    """
    env = os.environ.get(STORE_ENV)
    if env:
        return Path(env).expanduser()
    if sys.platform == "win32":
        base = Path(os.environ.get("LOCALAPPDATA") or Path.home() / "AppData" / "Local")
    elif sys.platform == "darwin":
        base = Path.home() / "Library" / "Caches"
    else:
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "famsec" / "store"


class _PayloadReader:
    """Takes an entry's payload bytes as they are read: a format-3 payload through an
    :class:`ArraySplitter` (its arrays decoded as they come), a format-2 one as text."""

    def __init__(self) -> None:
        self._splitter: ArraySplitter | None = None
        self._text = bytearray()

    def consumer(self, header: Mapping[str, Any]) -> Callable[[bytes], None]:
        if header.get("format_version") == FORMAT_VERSION:
            self._splitter = ArraySplitter()
            return self._splitter.feed
        return self._text.extend

    def value(self) -> Any:
        if self._splitter is None:
            return json.loads(self._text)
        return loads(*self._splitter.finish())


def _check_consistent(dist: RewardDistribution, payload: Any) -> None:
    """ValueError unless a stored distribution agrees with itself: its samples with the
    episode count of its provenance, its outcome totals with its episode table, its mean
    with its samples (the table's size against the samples is checked by
    :class:`RewardDistribution` itself)."""
    n = dist.n
    stated = dist.provenance.get("episodes")
    if isinstance(stated, int) and stated != n:
        raise ValueError(f"it holds {n} samples for a run of {stated} episodes")
    if dist.table is not None:
        outcomes = payload.get("outcomes") if isinstance(payload, Mapping) else None
        if outcomes is not None and outcomes != dist.outcome_counts():
            raise ValueError(f"its outcome totals {outcomes} disagree with its episode "
                             f"records {dist.outcome_counts()}")
    mean = payload.get("mean") if isinstance(payload, Mapping) else None
    if dist.samples is not None and isinstance(mean, int | float) and not \
            abs(mean - dist.mean) <= 1e-9 * max(1.0, abs(dist.mean)):
        raise ValueError(f"its mean {mean!r} is not the mean of its samples ({dist.mean!r})")


def _check_provenance(dist: RewardDistribution, expect: Mapping[str, Any]) -> None:
    """ValueError naming the first provenance entry of ``dist`` that is not as expected."""
    for name, wanted in expect.items():
        found = dist.provenance.get(name)
        if canonical_json(found) != canonical_json(wanted):
            brief = "" if isinstance(wanted, Mapping | list) or \
                isinstance(found, Mapping | list) else f": {found!r}, not {wanted!r}"
            raise ValueError(f"its provenance records another run than its key "
                             f"({name}{brief})")


@attrs.frozen
class StoreInfo:
    """What a store holds: entries and bytes per namespace, stray temporary files."""

    root: str
    namespaces: Mapping[str, int] = attrs.field(converter=FrozenMapping)
    entries: int
    bytes: int
    temp_files: int

    def to_json(self) -> dict[str, Any]:
        return {"root": self.root, "namespaces": dict(self.namespaces),
                "entries": self.entries, "bytes": self.bytes, "temp_files": self.temp_files}


class ResultStore:
    """A folder of JSON entries, each under a namespace and a key.

    ``ResultStore()`` uses :func:`default_root`. ``compress`` writes gzipped JSON
    (``.json.gz``); reading accepts both forms.
    """

    def __init__(self, root: str | os.PathLike[str] | None = None, *,
                 compress: bool = True) -> None:
        self.root = Path(root).expanduser() if root is not None else default_root()
        if self.root.exists() and not self.root.is_dir():
            raise StoreError(f"result store root {str(self.root)!r} is a file; "
                             "expected a folder (or a path where one can be created)")
        self.compress = compress
        #: ``(path, reason)`` of every unreadable entry met so far.
        self.problems: list[tuple[str, str]] = []

    def __repr__(self) -> str:
        return f"ResultStore({str(self.root)!r})"

    # -- paths ---------------------------------------------------------------------------
    @staticmethod
    def _check(namespace: str, key: str) -> None:
        if not isinstance(namespace, str) or not _NAMESPACE_RE.match(namespace):
            raise StoreError(f"store namespace {namespace!r} must be 1-64 characters of "
                             "a-z, 0-9, '_', '.', '-', starting with a letter or digit")
        if not isinstance(key, str) or not _KEY_RE.match(key):
            raise StoreError(f"store key {key!r} must be 1-128 characters of A-Z, a-z, "
                             "0-9, '_', '.', '-', starting with a letter or digit")

    def _folder(self, namespace: str, key: str) -> Path:
        self._check(namespace, key)
        return self.root / namespace / key[:2]

    def path_for(self, namespace: str, key: str) -> Path:
        """Where the entry is (or would be) written."""
        return self._folder(namespace, key) / (key + _SUFFIXES[0 if self.compress else 1])

    def _existing(self, namespace: str, key: str) -> list[Path]:
        folder = self._folder(namespace, key)
        return [folder / (key + s) for s in _SUFFIXES if (folder / (key + s)).is_file()]

    def ensure_writable(self) -> None:
        """Create the root if needed and check it can be written; else StoreError."""
        try:
            self.root.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise StoreError(f"cannot create result store folder {str(self.root)!r}: "
                             f"{exc.strerror or exc}") from None
        if not os.access(self.root, os.W_OK | os.X_OK):
            raise StoreError(f"result store folder {str(self.root)!r} is not writable")

    # -- generic JSON payloads -----------------------------------------------------------
    def put(self, namespace: str, key: str, payload: Any) -> Path:
        """Store a JSON-able ``payload`` under ``(namespace, key)``, replacing any entry.

        Numeric numpy arrays (of finite values) are written as the base64 of their bytes
        and :meth:`get` gives them back as read-only arrays of their dtype and shape; other
        numpy values, tuples and mappings are converted (:func:`to_jsonable`). A mapping
        key ``"base64"`` is reserved (StoreError).
        """
        return self._write(namespace, key, to_jsonable(payload, arrays=True))

    def _write(self, namespace: str, key: str, payload: Any) -> Path:
        target = self.path_for(namespace, key)
        header: dict[str, str | int] = {
            "format": FORMAT, "format_version": FORMAT_VERSION, "namespace": namespace,
            "key": key, "written": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")}
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            with atomic_writer(target) as fh:
                out: Any = (gzip.GzipFile(filename="", mode="wb", fileobj=fh, compresslevel=6,
                                          mtime=0) if self.compress
                            else contextlib.nullcontext(fh))
                with out as sink:
                    entry = EntryWriter(sink, header)
                    for piece in batched(iter_json(payload, ensure_ascii=False,
                                                    arrays="base64")):
                        entry.write(piece)
                    entry.close()
        except (TypeError, ValueError) as exc:
            raise StoreError(f"payload for store key {key!r} is not JSON-able: {exc}") from None
        except OSError as exc:
            raise StoreError(f"cannot write result store entry {str(target)!r}: "
                             f"{exc.strerror or exc}") from None
        for other in self._existing(namespace, key):
            if other != target:
                with contextlib.suppress(OSError):
                    other.unlink()
        return target

    def get(self, namespace: str, key: str, default: Any = None) -> Any:
        """The payload stored under ``(namespace, key)``, or ``default`` on a miss; its
        arrays as read-only numpy arrays.

        An unreadable entry is a miss, reported with a :class:`StoreWarning`.
        """
        for path in self._existing(namespace, key):
            doc = self._read(path, namespace, key)
            if doc is not None:
                return doc["payload"]
        return default

    def contains(self, namespace: str, key: str) -> bool:
        """Whether a readable entry exists (reads it, so a corrupt one is reported)."""
        sentinel = object()
        return self.get(namespace, key, sentinel) is not sentinel

    def delete(self, namespace: str, key: str) -> bool:
        """Remove an entry; True if there was one."""
        found = False
        for path in self._existing(namespace, key):
            path.unlink(missing_ok=True)
            found = True
        return found

    def keys(self, namespace: str) -> list[str]:
        """Keys of the entries in ``namespace`` (not checked for readability)."""
        self._check(namespace, "x")
        folder = self.root / namespace
        out = set()
        for suffix in _SUFFIXES:
            for path in folder.glob(f"*/*{suffix}"):
                name = path.name[: -len(suffix)]
                if not name.startswith("."):
                    out.add(name)
        return sorted(out)

    def _read(self, path: Path, namespace: str, key: str) -> dict[str, Any] | None:
        try:
            with path.open("rb") as fh:
                stream: Any = gzip.GzipFile(fileobj=fh, mode="rb") \
                    if path.name.endswith(".gz") else fh
                payload = _PayloadReader()
                header = read_entry(stream, payload.consumer)
            if header.get("format") != FORMAT:
                raise ValueError("not a famsec store entry")
            version = header.get("format_version")
            if not isinstance(version, int) or version > FORMAT_VERSION:
                raise ValueError(f"format version {version!r} is newer than this famsec "
                                 f"reads ({FORMAT_VERSION})")
            if header.get("namespace") != namespace or header.get("key") != key:
                raise ValueError(f"it holds {header.get('namespace')!r}/"
                                 f"{header.get('key')!r}")
            doc = {**header, "payload": payload.value()}
        except FileNotFoundError:
            return None
        except _READ_ERRORS as exc:
            self._problem(path, f"{type(exc).__name__}: {exc}")
            return None
        return doc

    def _problem(self, path: Path, reason: str) -> None:
        self.problems.append((str(path), reason))
        warnings.warn(f"result store entry {str(path)!r} is unreadable ({reason}); "
                      "treating it as a miss: it will be recomputed", StoreWarning,
                      stacklevel=4)

    # -- reward distributions ------------------------------------------------------------
    def put_distribution(self, key: str, distribution: RewardDistribution) -> Path:
        """Store a distribution with its samples, provenance and episode table.

        The payload is ``distribution.to_json(episodes=True, arrays=True)``: the episodes
        as columns (``episode_table``), the samples and numeric columns written as the
        base64 of their bytes, a chunk at a time.
        """
        return self._write(DISTRIBUTIONS, key, distribution.to_json(episodes=True,
                                                                     arrays=True))

    def get_distribution(self, key: str, expect: Mapping[str, Any] | None = None
                         ) -> RewardDistribution | None:
        """The distribution stored under ``key``, or None (a corrupt entry is a miss).

        Entries of formats 3 and 2 are read; those written before store format 2 (no
        checksum; their episodes a list of records) are misses, recomputed once; any entry
        that cannot be read is reported in one warning line as a miss to be recomputed.
        ``expect``: provenance entries the run must record (the simulation's spec, a key
        that must be absent as None); an entry whose provenance differs in any (another
        run's entry filed under this key, or its episode count edited) is such a miss.
        """
        for path in self._existing(DISTRIBUTIONS, key):
            doc = self._read(path, DISTRIBUTIONS, key)
            if doc is None:
                continue
            try:
                dist = RewardDistribution.from_json(doc["payload"])
                _check_consistent(dist, doc["payload"])
                if expect is not None:
                    _check_provenance(dist, expect)
                return dist
            except _READ_ERRORS as exc:
                self._problem(path, f"not a reward distribution: {type(exc).__name__}: {exc}")
        return None

    # -- housekeeping --------------------------------------------------------------------
    def clear(self, namespace: str | None = None) -> int:
        """Delete every entry (of ``namespace``, or of all) and stray temp files.

        Returns the number of entries removed. Files that are not the store's are left.
        """
        if namespace is not None:
            self._check(namespace, "x")
        folders = ([self.root / namespace] if namespace is not None
                   else list(self._namespace_dirs()))
        removed = 0
        for folder in folders:
            for path in folder.glob("*/*"):
                if not path.is_file():
                    continue
                if is_temporary_file(path.name):
                    path.unlink(missing_ok=True)
                elif path.name.endswith(_SUFFIXES):
                    path.unlink(missing_ok=True)
                    removed += 1
            for sub in folder.glob("*"):
                if sub.is_dir():
                    with contextlib.suppress(OSError):
                        sub.rmdir()
            with contextlib.suppress(OSError):
                folder.rmdir()
        return removed

    def _namespace_dirs(self) -> list[Path]:
        if not self.root.is_dir():
            return []
        return sorted(p for p in self.root.iterdir()
                      if p.is_dir() and _NAMESPACE_RE.match(p.name))

    def info(self) -> StoreInfo:
        """Entries and bytes per namespace, and how many stray temp files there are."""
        counts: dict[str, int] = {}
        total_bytes = temps = 0
        for folder in self._namespace_dirs():
            n = 0
            for path in folder.glob("*/*"):
                if not path.is_file():
                    continue
                if is_temporary_file(path.name):
                    temps += 1
                elif path.name.endswith(_SUFFIXES):
                    n += 1
                    total_bytes += path.stat().st_size
            counts[folder.name] = n
        return StoreInfo(str(self.root), counts, sum(counts.values()), total_bytes, temps)
