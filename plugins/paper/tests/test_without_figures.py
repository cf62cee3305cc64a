"""`famsec reproduce` runs without the figures extra: data and report, no PNGs, one note."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

#: Runs famsec with matplotlib made unimportable, as in an install without famsec[figures].
_WITHOUT_MATPLOTLIB = ("import sys; sys.modules['matplotlib'] = None; "
                       "from famsec_core.cli import main; sys.exit(main(sys.argv[1:]))")


def test_reproduce_without_matplotlib_writes_data_and_report(tmp_path: Path) -> None:
    env = {**os.environ, "FAMSEC_STORE": str(tmp_path / "store")}
    out = subprocess.run([sys.executable, "-c", _WITHOUT_MATPLOTLIB, "reproduce", "1",
                          "--preset", "smoke", "--out", str(tmp_path / "out"), "--quiet",
                          "--workers", "1"],
                         capture_output=True, text=True, timeout=300, env=env, check=False)
    assert out.returncode == 0, out.stderr
    assert out.stderr.strip().splitlines() == [
        "famsec: note: no figures will be drawn: matplotlib is not installed "
        "(pip install 'famsec[figures]')"]
    folder = tmp_path / "out" / "experiment-1"
    assert (folder / "results.csv").is_file() and (folder / "summary.json").is_file()
    assert list(folder.glob("*.png")) == []
    assert (tmp_path / "out" / "report.html").is_file()
