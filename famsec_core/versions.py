"""Code fingerprints: which code produced a result, for cache keys and provenance.

A fingerprint is a distribution's version plus a hash of the files of the top-level
package that defines a component (its Python sources and data files), so editing a
plugin's code or data, even without bumping its version, invalidates the results it
produced. famsec_core's own fingerprint is part of every key. Fingerprints are computed
once per process and package (editing code while a process runs is not noticed).
"""

from __future__ import annotations

import functools
import hashlib
import inspect
import platform
import sys
from collections.abc import Iterable
from importlib import metadata
from pathlib import Path
from typing import Any

__all__ = ["CORE_PACKAGE", "HASHED_SUFFIXES", "package_fingerprint", "component_fingerprint",
           "code_versions", "runtime_versions", "package_versions", "clear_cache",
           "hashed_files"]

#: The core's package name.
CORE_PACKAGE = "famsec_core"

#: Files that take part in a package's hash: sources and the data files packages ship.
HASHED_SUFFIXES = frozenset({
    ".py", ".pyx", ".pxd", ".json", ".csv", ".tsv", ".txt", ".toml", ".yaml", ".yml",
    ".npy", ".npz", ".graphml", ".gml", ".edgelist", ".adjlist",
})
_SKIPPED_DIRS = frozenset({"__pycache__", ".git", ".hypothesis", ".pytest_cache"})


def _package_files(top: str, fallback: Path | None) -> tuple[Path | None, list[Path]]:
    module = sys.modules.get(top)
    roots: list[Path] = []
    if module is not None:
        roots = [Path(p) for p in getattr(module, "__path__", []) or []]
        file = getattr(module, "__file__", None)
        if not roots and file and Path(file).is_file():
            return Path(file).parent, [Path(file)]
    if not roots:
        # A class defined in a script has its file; one typed at a prompt or in a
        # notebook cell ("<stdin>", "<ipython-input-...>") has none to hash.
        if fallback is None or not fallback.is_file():
            return None, []
        return fallback.parent, [fallback]
    files: list[Path] = []
    for root in roots:
        for path in root.rglob("*"):
            rel = path.relative_to(root)
            if (path.is_file() and path.suffix in HASHED_SUFFIXES
                    and not any(part in _SKIPPED_DIRS or part.endswith(".egg-info")
                                for part in rel.parts)):
                files.append(path)
    return roots[0], files


@functools.lru_cache(maxsize=1)
def _top_level_distributions() -> dict[str, list[str]]:
    return dict(metadata.packages_distributions())


def _distribution_of(top: str) -> tuple[str | None, str | None]:
    # Distribution names usually spell the package with dashes; the full scan of
    # installed distributions (a quarter of a second here) is the last resort.
    for guess in dict.fromkeys(("famsec", top.replace("_", "-"), top)):
        try:
            dist = metadata.distribution(guess)
        except metadata.PackageNotFoundError:
            continue
        if top in ((dist.read_text("top_level.txt") or "").split() or [top]):
            return dist.metadata["Name"], dist.version
    names = _top_level_distributions().get(top) or []
    for name in names:
        try:
            return name, metadata.version(name)
        except metadata.PackageNotFoundError:  # pragma: no cover - stale metadata
            continue
    return None, None


@functools.cache
def _fingerprint(top: str, fallback: str | None) -> tuple[tuple[str, Any], ...]:
    root, files = _package_files(top, Path(fallback) if fallback else None)
    h = hashlib.sha256()
    for path in sorted(files, key=lambda p: str(p.relative_to(root)) if root else str(p)):
        rel = path.relative_to(root).as_posix() if root else path.name
        h.update(rel.encode())
        h.update(b"\0")
        h.update(path.read_bytes())
        h.update(b"\0")
    dist, version = _distribution_of(top)
    return (("package", top), ("distribution", dist), ("version", version),
            ("source", h.hexdigest()[:16] if files else None), ("files", len(files)))


def package_fingerprint(top: str) -> dict[str, Any]:
    """Fingerprint of the top-level package ``top`` (e.g. ``"famsec_core"``).

    Returns ``package``, ``distribution`` and ``version`` (None outside any
    installed distribution), ``source`` (16 hex digits of the hash of the package's
    files, None if none were found) and ``files`` (how many were hashed).
    """
    return dict(_fingerprint(top, None))


def component_fingerprint(component: Any) -> dict[str, Any]:
    """Fingerprint of the code behind ``component`` (an instance or a class).

    The component's class, its own ``version`` attribute, and the fingerprint of the
    top-level package that defines it. A class defined outside any package (a script,
    a test file) is fingerprinted by its source file.
    """
    cls = component if isinstance(component, type) else type(component)
    top = cls.__module__.split(".")[0]
    try:
        src = inspect.getsourcefile(cls)
    except TypeError:
        src = None
    out = {"class": f"{cls.__module__}.{cls.__qualname__}",
           "component_version": str(getattr(cls, "version", None))}
    out.update(_fingerprint(top, src))
    return out


def runtime_versions() -> dict[str, str]:
    """Python (major.minor) and numpy versions: numpy may change a Generator method's
    stream between releases (NEP 19), so results are keyed by its version too."""
    import numpy

    return {"python": f"{sys.version_info.major}.{sys.version_info.minor}",
            "numpy": numpy.__version__}


def package_versions(names: Iterable[str]) -> dict[str, str]:
    """Python's full version and the installed version of each named distribution
    (those not installed are left out), for the provenance of published results."""
    out = {"python": platform.python_version()}
    for name in names:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return out


def code_versions(**components: Any) -> dict[str, Any]:
    """famsec_core's fingerprint, the runtime's versions, and one fingerprint per named
    component, e.g. ``code_versions(task=task, solver=solver)``."""
    out: dict[str, Any] = {"famsec": package_fingerprint(CORE_PACKAGE),
                           "runtime": runtime_versions()}
    for role, component in components.items():
        out[role] = component_fingerprint(component)
    return out


def clear_cache() -> None:
    """Forget computed fingerprints (after editing code in a long-lived process)."""
    _fingerprint.cache_clear()
    _top_level_distributions.cache_clear()


def hashed_files(top: str) -> list[Path]:
    """The files that make up ``top``'s fingerprint (for diagnostics)."""
    return sorted(_package_files(top, None)[1])

