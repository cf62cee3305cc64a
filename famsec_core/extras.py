"""famsec's optional extras: which are installed, and one clear line when one is missing.

``pip install famsec`` runs every task, solver, surrogate and factor; the heavy or optional
parts are extras (``pip install 'famsec[figures]'``). A built-in plugin whose extra is
missing still registers; what needs the extra calls :func:`require_extra` before any work,
which stops with one line naming the extra.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Mapping

from .errors import FamsecError

__all__ = ["EXTRAS", "MissingExtraError", "missing_modules", "has_extra", "require_extra"]

#: Each extra and the modules it provides (what is checked, not what is installed).
EXTRAS: Mapping[str, tuple[str, ...]] = {
    "figures": ("matplotlib",),
    "traces": ("rerun", "pyarrow"),
    "gym": ("gymnasium",),
    "dask": ("dask", "distributed"),
    "test": ("pytest", "hypothesis", "mdptoolbox"),
    "bench": ("pomdp_py",),
    "lint": ("ruff", "importlinter", "mypy"),
    "docs": ("mkdocs", "material", "mkdocstrings", "mkdocstrings_handlers.python", "griffe"),
}


class MissingExtraError(FamsecError):
    """Something needs an extra that is not installed (exit status 2, like bad input)."""

    def __init__(self, extra: str, purpose: str, missing: tuple[str, ...]) -> None:
        self.extra = extra
        self.purpose = purpose
        self.missing = missing
        super().__init__(f"{purpose} needs famsec's '{extra}' extra ({', '.join(missing)} "
                         f"not installed): pip install 'famsec[{extra}]'")


def _importable(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):  # a parent missing, or sys.modules[module] is None
        return False


def missing_modules(extra: str) -> tuple[str, ...]:
    """The modules of ``extra`` that cannot be imported here (empty when it is installed)."""
    try:
        modules = EXTRAS[extra]
    except KeyError:
        raise ValueError(f"unknown extra {extra!r}; famsec's extras: "
                         f"{', '.join(EXTRAS)}") from None
    return tuple(m for m in modules if not _importable(m))


def has_extra(extra: str) -> bool:
    """Whether every module of ``extra`` can be imported (without importing it)."""
    return not missing_modules(extra)


def require_extra(extra: str, purpose: str) -> None:
    """Stop with :class:`MissingExtraError` unless ``extra`` is installed.

    ``purpose`` says what needs it, e.g. ``"--rerun"`` or ``"the rerun trace recorder"``.
    """
    missing = missing_modules(extra)
    if missing:
        raise MissingExtraError(extra, purpose, missing)
