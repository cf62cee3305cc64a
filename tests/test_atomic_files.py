"""famsec_core.atomic_files: whole-file replacement, permissions, temporary files."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from famsec_core import atomic_files
from famsec_core.atomic_files import (
    atomic_write_bytes,
    atomic_write_text,
    atomic_writer,
    is_temporary_file,
)
from famsec_core.store import ResultStore


def test_atomic_write_text_replaces_whole_file(tmp_path):
    target = tmp_path / "out.json"
    atomic_write_text(target, "old")
    atomic_write_text(target, "new")
    assert target.read_text() == "new"
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]
    with pytest.raises(FileNotFoundError):
        atomic_write_text(tmp_path / "missing" / "x.json", "data")


@pytest.mark.skipif(os.name != "posix", reason="POSIX permissions")
@pytest.mark.parametrize(("umask", "mode"), [(0o022, 0o644), (0o027, 0o640), (0o077, 0o600)])
def test_written_files_get_the_umask_mode_not_mkstemps_0600(tmp_path, umask, mode):
    old = os.umask(umask)
    atomic_files._new_file_mode.cache_clear()
    try:
        assert atomic_files._read_umask() == umask
        target = atomic_write_text(tmp_path / "out.txt", "x")
        path = ResultStore(tmp_path / "store").put("ns", "k", 1)
    finally:
        os.umask(old)
        atomic_files._new_file_mode.cache_clear()
    assert target.stat().st_mode & 0o777 == mode
    assert Path(path).stat().st_mode & 0o777 == mode


def test_temporary_files_are_recognised(tmp_path, monkeypatch):
    def broken_fsync(fd):
        raise OSError(28, "No space left on device")

    seen = []
    real_replace = os.replace

    def spying_replace(src, dst):
        seen.append(Path(src).name)
        real_replace(src, dst)

    monkeypatch.setattr(atomic_files.os, "replace", spying_replace)
    atomic_write_bytes(tmp_path / "entry.json", b"{}")
    assert len(seen) == 1 and is_temporary_file(seen[0])
    assert not is_temporary_file("entry.json")
    assert not is_temporary_file(".hidden.json") and not is_temporary_file("x.tmp")
    monkeypatch.setattr(atomic_files.os, "fsync", broken_fsync)
    with pytest.raises(OSError) as failed:
        atomic_write_bytes(tmp_path / "other.json", b"{}")
    assert failed.value.errno == 28
    assert sorted(p.name for p in tmp_path.iterdir()) == ["entry.json"]


def test_atomic_writer_puts_the_file_in_place_only_when_the_block_ends(tmp_path):
    target = tmp_path / "big.bin"
    atomic_write_bytes(target, b"old")
    with atomic_writer(target) as fh:
        for i in range(4):
            fh.write(bytes([i]) * 1000)
            assert target.read_bytes() == b"old"  # the old file until the end
        (temp,) = [p for p in tmp_path.iterdir() if is_temporary_file(p.name)]
    assert target.read_bytes() == b"".join(bytes([i]) * 1000 for i in range(4))
    assert not temp.exists() and [p.name for p in tmp_path.iterdir()] == ["big.bin"]


@pytest.mark.parametrize("error", [ValueError("encoding failed"), KeyboardInterrupt()])
def test_atomic_writer_leaves_nothing_half_written(tmp_path, error):
    target = tmp_path / "out.json"
    atomic_write_text(target, "old")
    with pytest.raises(type(error)), atomic_writer(target) as fh:
        fh.write(b"half of it")
        raise error
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]
    with pytest.raises(RuntimeError), atomic_writer(tmp_path / "new.json") as fh:
        fh.write(b"x")
        raise RuntimeError
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]  # no new file at all
