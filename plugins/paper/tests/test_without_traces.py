"""`famsec reproduce --rerun` without rerun-sdk stops before any work, naming the extra."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

#: Runs famsec with rerun made unimportable, as in an install without famsec[traces].
_WITHOUT_RERUN = ("import sys; sys.modules['rerun'] = None; "
                  "from famsec_core.cli import main; sys.exit(main(sys.argv[1:]))")


def _famsec(*args: str, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", _WITHOUT_RERUN, *args], capture_output=True,
                          text=True, timeout=300, env=env, check=False)


def test_rerun_without_the_traces_extra_is_one_line_before_any_work(tmp_path: Path) -> None:
    env = {**os.environ, "FAMSEC_STORE": str(tmp_path / "store")}
    out = _famsec("reproduce", "1", "--preset", "smoke", "--out", str(tmp_path / "out"),
                  "--quiet", "--rerun", str(tmp_path / "traces.rrd"), env=env)
    assert out.returncode == 2, out.stderr
    assert out.stderr.strip().splitlines() == [
        "famsec: error: --rerun needs famsec's 'traces' extra (rerun not installed): "
        "pip install 'famsec[traces]'"]
    assert not (tmp_path / "out").exists() and not (tmp_path / "store").exists()
    assert not (tmp_path / "traces.rrd").exists()


def test_the_rerun_plugin_registers_without_rerun_sdk() -> None:
    out = _famsec("plugins", "--json", "--strict", env=dict(os.environ))
    assert out.returncode == 0, out.stderr
    assert ("recorder", "rerun") in {(r["kind"], r["name"]) for r in json.loads(out.stdout)}


def test_the_recorder_without_rerun_sdk_names_the_extra(tmp_path: Path) -> None:
    code = ("import sys; sys.modules['rerun'] = None\n"
            "import famsec_core as fc\n"
            "try:\n"
            f"    fc.create('recorder', 'rerun', path={str(tmp_path / 't.rrd')!r})\n"
            "except fc.MissingExtraError as exc:\n"
            "    print(exc.extra, exc.missing)\n")
    env = {k: v for k, v in os.environ.items() if k != "RERUN"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, env=env, check=False)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "traces ('rerun',)"
    assert not (tmp_path / "t.rrd").exists()
