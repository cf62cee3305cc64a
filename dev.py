#!/usr/bin/env python3
"""Install famsec into ./.venv and run its jobs; needs only Python 3.11.

    python3 dev.py run      install, then run the main job (the paper's experiments)
    python3 dev.py test     install, then run the test suite
    python3 dev.py install  install only (core, every plugin, the example plugin)
    python3 dev.py bench    install, then run every script in benchmarks/

The install is skipped when nothing it depends on has changed since the last one.
Set FAMSEC_VENV to use another folder.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = Path(os.environ.get("FAMSEC_VENV", ROOT / ".venv"))
BIN = VENV / ("Scripts" if os.name == "nt" else "bin")
PY = BIN / "python"
STAMP = VENV / ".famsec-install"


def projects() -> list[Path]:
    """Every installable project folder: the core, each plugin, the example plugins."""
    found = [ROOT]
    found += sorted(p.parent for p in (ROOT / "plugins").glob("*/pyproject.toml"))
    found += sorted(p.parent for p in (ROOT / "examples").glob("*/pyproject.toml"))
    return found


def fingerprint() -> str:
    h = hashlib.sha256(sys.version.encode())
    for path in [ROOT / "constraints.txt", *(p / "pyproject.toml" for p in projects())]:
        h.update(str(path.relative_to(ROOT)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def sh(*cmd: object, **kw: object) -> None:
    print("+", " ".join(str(c) for c in cmd), flush=True)
    subprocess.run([str(c) for c in cmd], check=True, **kw)  # type: ignore[arg-type]


def install() -> None:
    if sys.version_info < (3, 11):
        sys.exit(f"famsec needs Python 3.11 or newer; this is {sys.version.split()[0]}")
    want = fingerprint()
    if STAMP.exists() and STAMP.read_text() == want and PY.exists():
        return
    if not PY.exists():
        print(f"creating virtual environment {VENV}", flush=True)
        venv.EnvBuilder(with_pip=True, clear=False).create(VENV)
    pip = [PY, "-m", "pip", "--disable-pip-version-check", "-q"]
    sh(*pip, "install", "--upgrade", "pip", "setuptools", "wheel")
    editable = []
    for proj in projects():
        editable += ["-e", f"{proj}[test,bench]" if proj == ROOT else str(proj)]
    sh(*pip, "install", "-c", ROOT / "constraints.txt", *editable)
    STAMP.write_text(want)


def main(argv: list[str]) -> int:
    job = argv[0] if argv else "help"
    rest = argv[1:]
    if job in {"help", "-h", "--help"}:
        print(__doc__)
        return 0
    if job not in {"run", "test", "install", "bench"}:
        print(f"dev.py: unknown job {job!r}; expected run, test, install or bench",
              file=sys.stderr)
        return 2
    install()
    env = dict(os.environ)
    if job == "install":
        return 0
    if job == "test":
        return subprocess.call([str(PY), "-m", "pytest", *rest], cwd=ROOT, env=env)
    if job == "bench":
        code = 0
        for script in sorted((ROOT / "benchmarks").glob("*.py")):
            code |= subprocess.call([str(PY), str(script), *rest], cwd=ROOT, env=env)
        return code
    return subprocess.call([str(BIN / "famsec"), *MAIN_JOB, *rest], cwd=ROOT, env=env)


#: The main job (after ``famsec``); its defaults are the quick preset into famsec-results.
MAIN_JOB = ["reproduce"]

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
