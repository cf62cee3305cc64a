"""A griffe extension so that famsec's docstrings render well as Markdown in the reference.

- A ``#:`` comment on the lines above a module or class attribute is its docstring (the
  Sphinx convention the code uses for constants).
- The Sphinx roles ``:class:`X```, ``:func:`~a.b.c```, ``:meth:``, ``:mod:``, ``:attr:``,
  ``:data:``, ``:exc:`` and ``:obj:`` become links to the reference when the name resolves
  to a documented public object, and code otherwise.
- A paragraph ending in ``::`` (a literal block follows) ends in ``:``.
"""

from __future__ import annotations

import re
from typing import Any

import griffe

__all__ = ["FamsecDocstrings", "PAGED_PACKAGES", "documented_path", "is_documented"]

_ROLE = re.compile(r":(?:py:)?(?:class|func|meth|mod|attr|data|exc|obj):`(?P<body>[^`]+)`")


#: Packages whose every public module has a page; of any other package (a plugin's) only
#: the top-level package has one, rendering its ``__all__``.
PAGED_PACKAGES = ("famsec_core", "famsec_pytest")


def documented_path(obj: Any) -> str | None:
    """The Python path under which the reference renders ``obj``, or None: a public module
    of famsec_core or famsec_pytest, a plugin's package, a name in the ``__all__`` of one
    of these (under that module's path), or a public member of a documented class."""
    if obj.is_alias:
        try:
            obj = obj.final_target
        except (griffe.AliasResolutionError, griffe.CyclicAliasError):
            return None
    path = obj.path
    if obj.is_module:
        parts = path.split(".")
        if any(part.startswith("_") for part in parts):
            return None
        return path if parts[0] in PAGED_PACKAGES or len(parts) == 1 else None
    parent = obj.parent
    if parent is None:
        return None
    if parent.is_module:
        if documented_path(parent) is not None and obj.name in (parent.exports or ()):
            return path
        top = obj.package
        if top is not parent and obj.name in (top.exports or ()):
            return f"{top.path}.{obj.name}"
        return None
    if obj.name.startswith("_"):
        return None
    owner = documented_path(parent)
    return f"{owner}.{obj.name}" if owner else None


def is_documented(obj: Any) -> bool:
    """Whether the reference renders ``obj`` (:func:`documented_path` is not None)."""
    return documented_path(obj) is not None


def _resolve(scope: Any, name: str) -> Any | None:
    """The object ``name`` denotes from ``scope`` (a dotted path, or relative to it)."""
    head, _, rest = name.partition(".")
    candidates = []
    try:
        candidates.append(scope.resolve(head))
    except (griffe.NameResolutionError, AttributeError):
        pass
    candidates.append(head)
    for base in candidates:
        path = f"{base}.{rest}" if rest else base
        try:
            return scope.modules_collection[path]
        except KeyError:
            continue
    return None


def _rewrite(text: str, scope: Any) -> str:
    def role(match: re.Match[str]) -> str:
        body = match["body"].strip()
        short = body.startswith("~")
        name = body.lstrip("~").removesuffix("()")
        shown = name.rsplit(".", 1)[-1] if short else name
        if match[0].startswith((":func:", ":meth:")):
            shown += "()"
        target = _resolve(scope, name)
        path = None if target is None else documented_path(target)
        if path is not None:
            return f"[`{shown}`][{path}]"
        return f"`{shown}`"

    text = _ROLE.sub(role, text)
    return re.sub(r"(\S)::\n", r"\1:\n", re.sub(r"\s+::\n", "\n", text))


class FamsecDocstrings(griffe.Extension):
    """The rewrites above, applied once a package is loaded (so names resolve)."""

    def on_attribute_instance(self, *, attr: Any, **kwargs: Any) -> None:
        if attr.docstring is not None or not attr.lineno or attr.parent is None:
            return
        module = attr.module
        lines = module.lines
        comments: list[str] = []
        index = attr.lineno - 2
        while index >= 0 and lines[index].strip().startswith("#:"):
            comments.insert(0, lines[index].strip()[2:].strip())
            index -= 1
        if comments:
            attr.docstring = griffe.Docstring("\n".join(comments), parent=attr)

    def on_package(self, *, pkg: Any, **kwargs: Any) -> None:
        for obj in _walk(pkg):
            if obj.docstring is not None:
                scope = obj if obj.is_module or obj.is_class else obj.parent
                obj.docstring.value = _rewrite(obj.docstring.value, scope)

    # griffe before 2.0 named the event on_package_loaded
    on_package_loaded = on_package


def _walk(obj: Any) -> Any:
    yield obj
    for member in obj.members.values():
        if not member.is_alias:
            yield from _walk(member)
