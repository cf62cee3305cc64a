#!/usr/bin/env python3
"""Install famsec into ./.venv and run its jobs; needs only Python 3.11.

    python3 dev.py run      install, then run the main job (the paper's experiments)
    python3 dev.py test     install, then run the checks and the test suite
    python3 dev.py lint     install, then run the checks only (ruff, import-linter, mypy)
    python3 dev.py install  install only (famsec with every extra, the example plugin)
    python3 dev.py bench    install, then run every script in benchmarks/
    python3 dev.py docs     install, then build the documentation site strictly into site/
                            (--serve: serve it on http://127.0.0.1:8000, rebuilt on changes)

The install is skipped when nothing it depends on has changed since the last one. pip's
output goes to .venv/install.log; the terminal shows one line per step, and the log's
last lines only when a step fails. Set FAMSEC_VENV to use another folder.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import time
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = Path(os.environ.get("FAMSEC_VENV", ROOT / ".venv"))
BIN = VENV / ("Scripts" if os.name == "nt" else "bin")
PY = BIN / "python"
STAMP = VENV / ".famsec-install"
LOG = VENV / "install.log"
#: The third-party plugin distributions in examples/ that the test suite discovers.
EXAMPLE_PLUGINS = sorted(p.parent for p in (ROOT / "examples").glob("*/pyproject.toml"))
#: What `python3 dev.py lint` (and so `test`) checks before the tests.
LINT_STEPS = (
    ("ruff", ["ruff", "check", "--quiet", "."]),
    ("import-linter", ["lint-imports", "--no-cache", "--no-logo"]),
    ("mypy (famsec_core)", ["mypy", "famsec_core"]),
)
#: Where `python3 dev.py docs` (and so `test`) builds the site; the tests read it from
#: FAMSEC_DOCS_SITE.
SITE = ROOT / "site"


def fingerprint() -> str:
    """What the install depends on: Python, the pins and every pyproject."""
    h = hashlib.sha256(sys.version.encode())
    for path in [ROOT / "constraints.txt", ROOT / "pyproject.toml",
                 *(p / "pyproject.toml" for p in EXAMPLE_PLUGINS)]:
        h.update(str(path.relative_to(ROOT)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def step(title: str, cmd: list[object]) -> None:
    """Run one install step with its output in the log; on failure show the log's tail."""
    print(f"  {title} ...", end="", flush=True)
    start = time.monotonic()
    with LOG.open("a") as log:
        log.write(f"\n$ {' '.join(str(c) for c in cmd)}\n")
        log.flush()
        done = subprocess.run([str(c) for c in cmd], stdout=log, stderr=subprocess.STDOUT,
                              cwd=ROOT, check=False)
    if done.returncode != 0:
        print(" failed", flush=True)
        tail = LOG.read_text(errors="replace").splitlines()[-40:]
        sys.stderr.write("\n".join(tail) + f"\n\ndev.py: {title} failed; the whole output "
                         f"is in {LOG}\n")
        sys.exit(done.returncode)
    print(f" done ({time.monotonic() - start:.0f} s)", flush=True)


def install() -> None:
    if sys.version_info < (3, 11):  # noqa: UP036 - dev.py may be run by an older python3
        sys.exit(f"famsec needs Python 3.11 or newer; this is {sys.version.split()[0]}")
    want = fingerprint()
    if STAMP.exists() and STAMP.read_text() == want and PY.exists():
        return
    print(f"installing famsec into {VENV} (pip's output: {LOG})", flush=True)
    if not PY.exists():
        venv.EnvBuilder(with_pip=True, clear=False).create(VENV)
    LOG.write_text("")
    pip: list[object] = [PY, "-m", "pip", "--disable-pip-version-check", "--no-input"]
    constraints = ["-c", ROOT / "constraints.txt"]
    step("pip and setuptools", [*pip, "install", *constraints, "pip", "setuptools", "wheel"])
    step("famsec with every extra (editable)", [*pip, "install", *constraints,
                                                "-e", f"{ROOT}[all]"])
    for example in EXAMPLE_PLUGINS:
        step(f"example plugin {example.name}", [*pip, "install", *constraints,
                                                "-e", example])
    STAMP.write_text(want)


def lint() -> int:
    """The architecture and style checks CI runs; 0 when all pass. Each check's output is
    shown only when it fails."""
    for title, args in LINT_STEPS:
        exe, *rest = args
        done = subprocess.run([str(BIN / exe), *rest], cwd=ROOT, check=False,
                              capture_output=True, text=True)
        if done.returncode != 0:
            sys.stdout.write(done.stdout)
            sys.stderr.write(done.stderr)
            print(f"dev.py: {title} failed", file=sys.stderr)
            return done.returncode
    print("checks passed: " + ", ".join(title for title, _ in LINT_STEPS), flush=True)
    return 0


def docs(serve: bool = False) -> int:
    """Build the site with ``mkdocs build --strict`` into site/ (one line when it passes,
    MkDocs' output when it fails), or serve it."""
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    if serve:
        return subprocess.call([str(BIN / "mkdocs"), "serve", "--strict"], cwd=ROOT, env=env)
    start = time.monotonic()
    done = subprocess.run([str(BIN / "mkdocs"), "build", "--strict", "--clean",
                           "--site-dir", str(SITE)], cwd=ROOT, env=env, check=False,
                          capture_output=True, text=True)
    if done.returncode != 0:
        sys.stdout.write(done.stdout)
        sys.stderr.write(done.stderr)
        print("dev.py: the documentation site failed to build strictly", file=sys.stderr)
        return done.returncode
    print(f"docs site built strictly in {time.monotonic() - start:.0f} s: "
          f"{SITE / 'index.html'}", flush=True)
    return 0


def main(argv: list[str]) -> int:
    job = argv[0] if argv else "help"
    rest = argv[1:]
    if job in {"help", "-h", "--help"}:
        print(__doc__)
        return 0
    if job not in {"run", "test", "lint", "install", "bench", "docs"}:
        print(f"dev.py: unknown job {job!r}; expected run, test, lint, install, bench or docs",
              file=sys.stderr)
        return 2
    install()
    env = dict(os.environ)
    if job == "install":
        return 0
    if job == "lint":
        return lint()
    if job == "docs":
        if rest not in ([], ["--serve"]):
            print(f"dev.py: docs takes only --serve; got {' '.join(rest)}", file=sys.stderr)
            return 2
        return docs(serve=rest == ["--serve"])
    if job == "test":
        code = lint() or docs()
        if code != 0:
            return code
        env["FAMSEC_DOCS_SITE"] = str(SITE)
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
