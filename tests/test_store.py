"""The result store: round trips, atomic entries under kill, corrupt entries, housekeeping."""

from __future__ import annotations

import base64
import gzip
import json
import signal
import subprocess
import sys
import textwrap
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from famsec_core import store as store_mod
from famsec_core.entry_checksum import payload_checksum, seal
from famsec_core.errors import StoreError
from famsec_core.json_arrays import CHUNK
from famsec_core.store import (
    DISTRIBUTIONS,
    ResultStore,
    StoreWarning,
    default_root,
)
from famsec_core.testing.strategies import store_payloads
from famsec_core.values import EpisodeRecord, RewardDistribution
from famsec_core.versions import code_versions, component_fingerprint, package_fingerprint

json_values = store_payloads(max_text=20)


def _dist(n: int = 5, record: bool = False) -> RewardDistribution:
    rng = np.random.default_rng(n)
    eps = []
    for i in range(n):
        steps = int(rng.integers(1, 5))
        rewards = tuple(float(x) for x in rng.normal(size=steps))
        eps.append(EpisodeRecord(
            i, sum(rewards), 0.9 * sum(rewards), steps, "exit" if i % 2 else "caught",
            states=tuple((1, j) for j in range(steps + 1)) if record else None,
            actions=tuple(range(steps)) if record else None,
            rewards=rewards if record else None,
            decisions=tuple({"q": [0.5, 1.5]} for _ in range(steps)) if record else None))
    return RewardDistribution.from_samples([e.reward for e in eps],
                                           provenance={"seed": 3, "task": {"name": "t"}},
                                           episodes=eps)


@pytest.mark.parametrize("compress", [True, False])
def test_payload_round_trip(tmp_path, compress):
    s = ResultStore(tmp_path, compress=compress)
    payload = {"a": [1, 2.5, None], "b": {"c": "d"}, "e": np.arange(3)}
    path = s.put("datasets", "k1", payload)
    assert path.name == "k1.json.gz" if compress else "k1.json"
    assert path.parent == tmp_path / "datasets" / "k1"[:2]
    back = s.get("datasets", "k1")
    e = back.pop("e")  # a numpy array comes back as one, of its dtype (was: a list)
    assert back == {"a": [1, 2.5, None], "b": {"c": "d"}}
    assert e.dtype == np.arange(3).dtype and e.tolist() == [0, 1, 2] and not e.flags.writeable
    assert s.contains("datasets", "k1") and not s.contains("datasets", "k2")
    assert s.get("datasets", "missing", default="dflt") == "dflt"
    assert s.keys("datasets") == ["k1"]
    raw = path.read_bytes()
    if compress:
        assert raw[3] == 0  # gzip flags: no file name (not the temporary file's), mtime 0
    doc = json.loads(gzip.decompress(raw) if compress else raw)
    # Version 2 (was 1): entries carry a checksum of their payload (issue 19); version 3:
    # after the payload, which holds numeric arrays as base64 (still one JSON document).
    assert doc["format"] == "famsec-store" and doc["format_version"] == 3
    assert list(doc)[-2:] == ["payload", "checksum"]
    assert doc["payload"]["e"] == {"dtype": "<i8", "n": 3,
                                   "base64": "AAAAAAAAAAABAAAAAAAAAAIAAAAAAAAA"}
    assert doc["checksum"].startswith("sha256:")
    assert doc["namespace"] == "datasets" and doc["key"] == "k1"


@given(payload=json_values)
def test_any_json_payload_round_trips(tmp_path_factory, payload):
    s = ResultStore(tmp_path_factory.getbasetemp() / "any-json")
    s.put("ns", "key", payload)
    assert s.get("ns", "key") == payload


@pytest.mark.parametrize("record", [False, True])
def test_distribution_round_trip(tmp_path, record):
    s = ResultStore(tmp_path)
    d = _dist(7, record)
    s.put_distribution("abc", d)
    back = s.get_distribution("abc")
    assert back == d
    assert back.samples.tolist() == d.samples.tolist()  # exact floats
    assert [e.to_json() for e in back.episodes] == [e.to_json() for e in d.episodes]
    assert back.provenance == d.provenance
    if record:
        assert back.episodes[0].states[0] == (1, 0)


def test_switching_compression_replaces_the_other_form(tmp_path):
    ResultStore(tmp_path, compress=False).put("ns", "k", 1)
    ResultStore(tmp_path, compress=True).put("ns", "k", 2)
    files = sorted(p.name for p in (tmp_path / "ns").rglob("*") if p.is_file())
    assert files == ["k.json.gz"]
    assert ResultStore(tmp_path, compress=False).get("ns", "k") == 2


@pytest.mark.parametrize(("namespace", "key"), [
    ("Bad", "k"), ("", "k"), ("a/b", "k"), ("ns", ""), ("ns", "../x"), ("ns", ".hidden"),
    ("ns", "a" * 129), ("ns", "a b"),
])
def test_bad_namespace_or_key(tmp_path, namespace, key):
    with pytest.raises(StoreError):
        ResultStore(tmp_path).put(namespace, key, 1)


def test_root_that_is_a_file(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(StoreError, match="is a file"):
        ResultStore(f)


def test_not_json_able_payload(tmp_path):
    with pytest.raises(StoreError, match="not JSON-able"):
        ResultStore(tmp_path).put("ns", "k", {"x": object()})
    # the key of an array's base64 text is reserved: the payload is refused, not garbled
    with pytest.raises(StoreError, match="'base64' is reserved for arrays"):
        ResultStore(tmp_path).put("ns", "k", {"a": [np.arange(9), {"base64": "AAAA"}]})
    assert list(tmp_path.rglob("*.tmp")) == [] and not ResultStore(tmp_path).keys("ns")


def test_write_failing_midway_keeps_the_old_entry(tmp_path):
    s = ResultStore(tmp_path)
    s.put("ns", "k", {"old": np.arange(5)})
    big = np.arange(3 * CHUNK)  # written in pieces before the failing value is reached
    with pytest.raises(StoreError, match="not JSON-able"):
        s.put("ns", "k", {"a": big, "b": [object()]})
    assert s.get("ns", "k")["old"].tolist() == [0, 1, 2, 3, 4]
    assert [p.name for p in tmp_path.rglob("*") if p.is_file()] == ["k.json.gz"]


def test_default_root(monkeypatch, tmp_path):
    monkeypatch.setenv("FAMSEC_STORE", str(tmp_path / "here"))
    assert default_root() == tmp_path / "here"
    assert ResultStore().root == tmp_path / "here"
    monkeypatch.delenv("FAMSEC_STORE")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    if sys.platform.startswith("linux"):
        assert default_root() == tmp_path / "cache" / "famsec" / "store"


# -- corrupt entries -----------------------------------------------------------------------


@pytest.mark.parametrize("damage", [
    lambda b: b[: len(b) // 2],                      # truncated gzip
    lambda b: b"not gzip at all",                    # garbage
    lambda b: gzip.compress(b"{\"format\": \"famsec-store\""),  # truncated JSON
    lambda b: gzip.compress(json.dumps({"format": "other", "payload": 1}).encode()),
    lambda b: gzip.compress(json.dumps({"format": "famsec-store", "format_version": 99,
                                        "namespace": "ns", "key": "k", "payload": 1}).encode()),
    lambda b: gzip.compress(json.dumps({"format": "famsec-store", "format_version": 1,
                                        "namespace": "ns", "key": "other",
                                        "payload": 1}).encode()),
    lambda b: b"",
])
def test_corrupt_entry_is_a_reported_miss(tmp_path, damage):
    s = ResultStore(tmp_path)
    path = s.put("ns", "k", {"v": 1})
    path.write_bytes(damage(path.read_bytes()))
    with pytest.warns(StoreWarning, match="treating it as a miss"):
        assert s.get("ns", "k") is None
    assert s.problems and s.problems[-1][0] == str(path)
    s.put("ns", "k", {"v": 2})  # the next write replaces it
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert s.get("ns", "k") == {"v": 2}


def test_corrupt_distribution_is_a_miss(tmp_path):
    s = ResultStore(tmp_path)
    s.put(DISTRIBUTIONS, "d", {"samples": [1.0, "x"], "mean": 0, "std": 0})
    with pytest.warns(StoreWarning, match="not a reward distribution"):
        assert s.get_distribution("d") is None
    s.put(DISTRIBUTIONS, "e", {"samples": [1.0, float("inf")], "mean": 0, "std": 0})
    with pytest.warns(StoreWarning, match="not a reward distribution"):
        assert s.get_distribution("e") is None


# -- format 3: arrays as base64, the checksum after the payload -----------------------------


def _reseal(path: Path, edit, header_edit=None) -> None:
    """Rewrite an entry with ``edit`` applied to its payload's JSON (a dict) and a valid
    checksum over the result: what a deliberate edit would leave."""
    raw = gzip.decompress(path.read_bytes())
    at = raw.index(b',"payload":')
    header = json.loads(raw[:at] + b"}")
    payload = json.loads(raw[at + len(b',"payload":'):raw.rindex(b',"checksum":')])
    edit(payload)
    if header_edit is not None:
        header_edit(header)
    path.write_bytes(gzip.compress(seal(header, json.dumps(payload).encode())))


def _b64(values, dtype="<f8") -> dict:
    arr = np.asarray(values, dtype=dtype)
    return {"dtype": dtype, "n": arr.size, "base64": base64.b64encode(arr.tobytes()).decode()}


def _b64_values(obj: dict) -> np.ndarray:
    return np.frombuffer(base64.b64decode(obj["base64"]), dtype=obj["dtype"]).copy()


def test_distribution_entry_holds_base64_columns(tmp_path):
    s = ResultStore(tmp_path)
    d = _dist(6)
    path = s.put_distribution("k", d)
    doc = json.loads(gzip.decompress(path.read_bytes()))  # one JSON document
    assert doc["format_version"] == 3 and doc["checksum"].startswith("sha256:")
    payload = doc["payload"]
    assert payload["samples"]["dtype"] == "<f8" and payload["samples"]["n"] == 6
    assert _b64_values(payload["samples"]).tobytes() == d.samples.tobytes()
    table = payload["episode_table"]
    for name, dtype in (("index", "<i8"), ("reward", "<f8"), ("discounted_return", "<f8"),
                        ("steps", "<i8"), ("outcome", "<i8")):
        assert table[name]["dtype"] == dtype
        assert _b64_values(table[name]).tolist() == getattr(d.table, name).tolist()


def _edit_sample(p):
    v = _b64_values(p["samples"])
    v[2] += 1.0
    p["samples"] = _b64(v)


def _edit_outcome(p):
    v = _b64_values(p["episode_table"]["outcome"])
    v[0] = 1 - v[0]
    p["episode_table"]["outcome"] = _b64(v, "<i8")


def _edit_reward(p):
    v = _b64_values(p["episode_table"]["reward"])
    p["episode_table"]["reward"] = _b64(v[:-1])


def _cut_samples(p):
    p["samples"] = _b64(_b64_values(p["samples"])[:5])


@pytest.mark.parametrize(("edit", "reason"), [
    (_edit_sample, "its mean .* is not the mean of its samples"),
    (_edit_outcome, "its outcome totals .* disagree with its episode records"),
    (_edit_reward, "column index has shape \\(6,\\); expected \\(5,\\)"),
    (_cut_samples, "the episode table has 6 episodes for 5 samples"),
    (lambda p: p["samples"].update(n=7), "holds 48 bytes; expected 56"),
    (lambda p: p["samples"].update(dtype="<c16"), "dtype '<c16' is not one of"),
    (lambda p: p["samples"].update(dtype="<i8"), "reward samples have dtype int64"),
    (lambda p: p["episode_table"]["steps"].update(dtype="<f8"),
     "column steps has dtype float64; expected int64"),
    (lambda p: p["samples"].update(base64="not base64!"), "Error"),
])
def test_edited_base64_column_with_its_checksum_redone_is_a_miss(tmp_path, edit, reason):
    s = ResultStore(tmp_path)
    path = s.put_distribution("k", _dist(6))
    _reseal(path, edit)
    with pytest.warns(StoreWarning, match=reason):
        assert s.get_distribution("k") is None


def test_entry_of_another_key_or_a_newer_version_is_a_miss(tmp_path):
    s = ResultStore(tmp_path)
    path = s.put("ns", "k", {"v": np.arange(4)})
    _reseal(path, lambda p: None, lambda h: h.update(key="other"))
    with pytest.warns(StoreWarning, match="it holds 'ns'/'other'"):
        assert s.get("ns", "k") is None
    _reseal(path, lambda p: None, lambda h: h.update(key="k", format_version=4))
    with pytest.warns(StoreWarning, match="format version 4 is newer"):
        assert s.get("ns", "k") is None


def test_format_2_entries_are_still_read(tmp_path):
    s = ResultStore(tmp_path)
    d = _dist(5, record=True)
    body = json.dumps(d.to_json(episodes=True), separators=(",", ":")).encode()
    head = json.dumps({"format": "famsec-store", "format_version": 2,
                       "namespace": DISTRIBUTIONS, "key": "old",
                       "written": "2026-12-01T00:00:00Z",
                       "checksum": payload_checksum(body)}, separators=(",", ":"))
    path = s.path_for(DISTRIBUTIONS, "old")
    path.parent.mkdir(parents=True)
    raw = head[:-1].encode() + b',"payload":' + body + b"}"
    path.write_bytes(gzip.compress(raw))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        back = s.get_distribution("old")
    assert back == d and back.samples.tobytes() == d.samples.tobytes()
    assert [e.to_json() for e in back.episodes] == [e.to_json() for e in d.episodes]
    path.write_bytes(gzip.compress(raw.replace(b'"n":5', b'"n":6')))  # edited: caught
    with pytest.warns(StoreWarning, match="fails its checksum"):
        assert s.get_distribution("old") is None


@given(samples=st.lists(st.floats(-1e150, 1e150), min_size=1, max_size=30))
def test_distribution_samples_come_back_bit_for_bit(tmp_path_factory, samples):
    samples += [-0.0, 5e-324, -2.2250738585072014e-308]
    d = RewardDistribution.from_samples(samples, provenance={"episodes": len(samples)})
    s = ResultStore(tmp_path_factory.getbasetemp() / "bits")
    s.put_distribution("k", d)
    back = s.get_distribution("k")
    assert back.samples.tobytes() == d.samples.tobytes()
    assert back.mean == d.mean and back.std == d.std


@st.composite
def _finite_arrays(draw):
    dtype = np.dtype(draw(st.sampled_from([np.float64, np.int64, np.int32, np.bool_,
                                           np.uint8, np.float32])))
    elements = hnp.from_dtype(dtype, allow_nan=False, allow_infinity=False) \
        if dtype.kind == "f" else None
    return draw(hnp.arrays(dtype, hnp.array_shapes(min_dims=1, max_dims=2, min_side=0),
                           elements=elements))


@given(arrays=st.lists(_finite_arrays(), max_size=3))
def test_generic_payload_arrays_round_trip(tmp_path_factory, arrays):
    s = ResultStore(tmp_path_factory.getbasetemp() / "arrays")
    s.put("ns", "a", {"arrays": arrays, "note": "x"})
    back = s.get("ns", "a")
    assert back["note"] == "x" and len(back["arrays"]) == len(arrays)
    for a, b in zip(arrays, back["arrays"], strict=True):
        assert a.dtype == b.dtype and a.shape == b.shape
        assert a.tobytes() == b.tobytes()  # -0.0 and subnormals too


def test_recorded_distribution_keeps_its_numeric_columns_compact(tmp_path):
    s = ResultStore(tmp_path)
    d = _dist(9, record=True)
    path = s.put_distribution("r", d)
    table = json.loads(gzip.decompress(path.read_bytes()))["payload"]["episode_table"]
    assert table["per_state"]["states"]["data"]["dtype"] == "<i8"  # 2-D, flattened
    assert table["per_step"]["rewards"]["data"]["dtype"] == "<f8"
    assert table["per_step"]["decisions"]["dtype"] == "object"  # objects stay JSON lists
    back = s.get_distribution("r")
    assert [e.to_json() for e in back.episodes] == [e.to_json() for e in d.episodes]


# -- atomicity -----------------------------------------------------------------------------

_WRITER = textwrap.dedent("""
    import os, sys, time
    from famsec_core import store as m
    s = m.ResultStore(sys.argv[1])
    mode = sys.argv[2]
    payload = {"values": list(range(__N__))}
    if mode == "pause-before-rename":
        real = os.replace
        def slow_replace(src, dst):
            print("ready", flush=True)
            time.sleep(60)
            real(src, dst)
        m.os.replace = slow_replace
        s.put("ns", "k", payload)
    elif mode == "pause-mid-write":
        real_fdopen = os.fdopen
        class HalfThenStall:
            def __init__(self, fh):
                self.fh = fh
            def write(self, data):
                self.fh.write(data[: len(data) // 2])
                self.fh.flush()
                print("ready", flush=True)
                time.sleep(60)
            def __getattr__(self, name):
                return getattr(self.fh, name)
            def __enter__(self):
                return self
            def __exit__(self, *exc):
                self.fh.close()
        m.os.fdopen = lambda fd, mode: HalfThenStall(real_fdopen(fd, mode))
        s.put("ns", "k", payload)
    else:
        print("ready", flush=True)
        i = 0
        while True:
            payload["i"] = i
            s.put("ns", "k", payload)
            i += 1
""").replace("__N__", "300_000")


def _kill_writer(root: Path, mode: str, delay: float) -> None:
    proc = subprocess.Popen([sys.executable, "-c", _WRITER, str(root), mode],
                            stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "ready"
        time.sleep(delay)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)


@pytest.mark.parametrize("mode", ["pause-mid-write", "pause-before-rename"])
def test_killed_writer_leaves_old_entry_intact(tmp_path, mode):
    s = ResultStore(tmp_path)
    s.put("ns", "k", {"old": True})
    _kill_writer(tmp_path, mode, 0.05)
    temps = list(tmp_path.rglob(".*.tmp"))
    assert len(temps) == 1 and temps[0].stat().st_size > 0  # the killed, partial write
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert s.get("ns", "k") == {"old": True}
        assert s.keys("ns") == ["k"]
    info = s.info()
    assert info.entries == 1 and info.temp_files == 1
    assert s.clear() == 1
    assert s.info().temp_files == 0 and s.info().entries == 0


def test_writer_killed_at_random_moments_never_leaves_a_partial_entry(tmp_path):
    s = ResultStore(tmp_path)
    for delay in (0.02, 0.15, 0.4):
        _kill_writer(tmp_path, "loop", delay)
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # a partial entry would warn here
            got = s.get("ns", "k")
        if got is not None:
            assert len(got["values"]) == 300_000 and got["values"][-1] == 299_999


def test_failed_write_leaves_no_temp_file(tmp_path, monkeypatch):
    def broken_fsync(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(store_mod.os, "fsync", broken_fsync)
    with pytest.raises(StoreError, match="No space left"):
        ResultStore(tmp_path).put("ns", "k", 1)
    assert [p for p in tmp_path.rglob("*") if p.is_file()] == []


# -- housekeeping --------------------------------------------------------------------------


def test_info_and_clear(tmp_path):
    s = ResultStore(tmp_path)
    assert s.info().entries == 0 and s.clear() == 0  # an absent root is empty
    s.put("a", "k1", 1)
    s.put("a", "k2", 2)
    s.put("b", "k1", 3)
    (tmp_path / "README").write_text("not the store's")
    info = s.info()
    assert dict(info.namespaces) == {"a": 2, "b": 1} and info.entries == 3
    assert info.bytes > 0 and info.to_json()["root"] == str(tmp_path)
    assert s.clear("a") == 2
    assert dict(s.info().namespaces) == {"b": 1}
    assert s.clear() == 1
    assert (tmp_path / "README").exists()
    assert s.delete("b", "k1") is False


UNWRITABLE = Path("/proc/self")


@pytest.mark.skipif(not UNWRITABLE.is_dir(), reason="needs Linux's /proc")
def test_ensure_writable(tmp_path):
    s = ResultStore(tmp_path / "new" / "root")
    s.ensure_writable()
    assert s.root.is_dir()
    # /proc/self is a folder no one may create files in, root included (CI runs as root,
    # and root ignores a folder's permission bits, so a chmod 0o500 folder proves nothing).
    with pytest.raises(StoreError, match="not writable"):
        ResultStore(UNWRITABLE).ensure_writable()


# -- code versions -------------------------------------------------------------------------


def test_fingerprints():
    core = package_fingerprint("famsec_core")
    assert core["distribution"] == "famsec" and len(core["source"]) == 16
    assert core["files"] >= 10
    fp = component_fingerprint(ResultStore)
    assert fp["package"] == "famsec_core" and fp["source"] == core["source"]
    v = code_versions(store=ResultStore)
    assert set(v) == {"famsec", "runtime", "store"}


def test_fingerprint_changes_when_a_package_file_changes(tmp_path, monkeypatch):
    pkg = tmp_path / "fp_demo_pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("X = 1\n")
    (pkg / "data.json").write_text("[1]")
    monkeypatch.syspath_prepend(str(tmp_path))
    import importlib

    from famsec_core import versions

    importlib.import_module("fp_demo_pkg")
    try:
        first = versions.package_fingerprint("fp_demo_pkg")
        assert first["files"] == 2 and first["distribution"] is None
        (pkg / "data.json").write_text("[2]")
        assert versions.package_fingerprint("fp_demo_pkg") == first  # cached per process
        versions.clear_cache()
        assert versions.package_fingerprint("fp_demo_pkg")["source"] != first["source"]
    finally:
        sys.modules.pop("fp_demo_pkg", None)
        versions.clear_cache()


def test_fingerprint_of_a_class_without_a_source_file():
    namespace: dict = {"__name__": "__main__"}
    exec("class Typed:\n    version = '3'\n", namespace)  # as if typed at a prompt
    fp = component_fingerprint(namespace["Typed"])
    assert fp["component_version"] == "3" and fp["class"] == "__main__.Typed"
    assert fp["package"] == "__main__"
