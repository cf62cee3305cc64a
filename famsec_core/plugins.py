"""Plugin discovery and loading, with failures isolated per plugin.

Plugins are modules (or objects) named by entry points in the ``famsec`` group. Each is
loaded, checked against the hook specifications and asked to register its components;
a plugin that fails at any stage is recorded in ``Registry.failures`` with its
distribution name and skipped, and the others still load. A plugin's registrations are
all-or-nothing. Set ``FAMSEC_DISABLE_PLUGINS=name,other`` (entry-point or distribution
names) to skip plugins: a name there that is no installed plugin is reported with one
warning (:class:`PluginWarning`, with a did-you-mean), and a component or subcommand of
a disabled plugin is reported as disabled, not unknown.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Iterable
from importlib import metadata
from typing import Any

import pluggy

from . import hookspecs
from .compat import PLUGIN_API_ATTRIBUTE, check_plugin_api
from .errors import FamsecError, PluginError
from .params import suggest
from .registry import DISABLE_ENV, DisabledPlugin, PluginFailure, Registrar, Registry

__all__ = ["ENTRY_POINT_GROUP", "DISABLE_ENV", "PluginWarning", "load_registry",
           "loaded_plugin_of",
           "get_registry", "reset_registry", "disabled_plugins"]

#: The entry-point group a plugin registers in (``[project.entry-points.famsec]``).
ENTRY_POINT_GROUP = "famsec"

_default: Registry | None = None


class PluginWarning(RuntimeWarning):
    """A plugin could not be loaded, or ``FAMSEC_DISABLE_PLUGINS`` names no plugin."""


def disabled_plugins() -> set[str]:
    """Names listed in ``FAMSEC_DISABLE_PLUGINS`` (comma or space separated)."""
    raw = os.environ.get(DISABLE_ENV, "")
    return {p.strip() for p in raw.replace(",", " ").split() if p.strip()}


def _unknown_hooks(plugin: Any) -> list[str]:
    known = set(hookspecs.HOOKS)
    out = []
    for attr in dir(plugin):
        if not attr.startswith("famsec_"):
            continue
        fn = getattr(plugin, attr, None)
        if callable(fn) and attr not in known:
            out.append(f"{attr!r}{suggest(attr, known)}")
    return out


def _register_one(registry: Registry, name: str, plugin: Any, dist: str | None,
                  version: str | None) -> PluginFailure | None:
    """Load ``plugin``'s components into ``registry``; all or nothing."""
    pm = pluggy.PluginManager(hookspecs.PROJECT)
    pm.add_hookspecs(hookspecs)
    try:
        check_plugin_api(getattr(plugin, PLUGIN_API_ATTRIBUTE, None))
        pm.register(plugin, name=name)
        unknown = _unknown_hooks(plugin)
        if unknown:
            raise PluginError("implements unknown hook " + ", ".join(unknown)
                              + f"; known hooks: {', '.join(hookspecs.HOOKS)}")
        pm.check_pending()
    except Exception as exc:
        return PluginFailure(name, dist, "validate", f"{type(exc).__name__}: {exc}")
    staged = Registry()
    try:
        for hook_name, kind in hookspecs.HOOKS.items():
            for impl in getattr(pm.hook, hook_name).get_hookimpls():
                impl.function(registry=Registrar(staged, kind, name, dist, version))
    except Exception as exc:
        return PluginFailure(name, dist, "register", f"{type(exc).__name__}: {exc}")
    try:
        for entry in staged.entries():
            registry.add(entry.component, plugin=name, distribution=dist, version=version)
        for cmd in staged.commands():
            registry.add_command(cmd)
    except FamsecError as exc:
        for entry in staged.entries():  # roll back what this plugin added
            table = registry._entries[entry.kind]
            if table.get(entry.name) is not None and table[entry.name].plugin == name:
                del table[entry.name]
        for cmd in staged.commands():
            if cmd.name in registry._commands and registry._commands[cmd.name].plugin == name:
                del registry._commands[cmd.name]
        return PluginFailure(name, dist, "register", str(exc))
    return None


def load_registry(*, entry_points: bool = True, plugins: Iterable[tuple[str, Any]] = (),
                  warn: bool = True) -> Registry:
    """Build a fresh registry from installed entry points and/or ``(name, plugin)`` pairs."""
    registry = Registry()
    skip = disabled_plugins()
    pending: list[tuple[str, Any, str | None, str | None]] = []
    known: set[str] = set()
    held_back: dict[str, Any] = {}  # disabled plugins: loaded only to explain a lookup
    if entry_points:
        eps = sorted(metadata.entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name)
        for ep in eps:
            dist = ep.dist.name if ep.dist is not None else None
            version = ep.dist.version if ep.dist is not None else None
            known.update(n for n in (ep.name, dist) if n)
            named = tuple(dict.fromkeys(n for n in (ep.name, dist) if n and n in skip))
            if named:
                registry.disabled.append(ep.name)
                held_back[ep.name] = (ep.load, dist, version, named)
                continue
            try:
                module = ep.load()
            except Exception as exc:
                registry.failures.append(
                    PluginFailure(ep.name, dist, "import", f"{type(exc).__name__}: {exc}"))
                continue
            pending.append((ep.name, module, dist, version))
    for name, plugin in plugins:
        known.add(name)
        if name in skip:
            registry.disabled.append(name)
            held_back[name] = (lambda plugin=plugin: plugin, None, None, (name,))
        else:
            pending.append((name, plugin, None, None))
    if held_back:
        registry.disabled_owner = _DisabledOwner(held_back)
    for name, plugin, dist, version in pending:
        failure = _register_one(registry, name, plugin, dist, version)
        if failure is not None:
            registry.failures.append(failure)
    for name in sorted(skip - known):
        warnings.warn(f"{DISABLE_ENV} names {name!r}, which is no installed plugin, so it "
                      f"disables nothing{suggest(name, known)}", PluginWarning,
                      stacklevel=2)
    if warn:
        for failure in registry.failures:
            warnings.warn(str(failure), PluginWarning, stacklevel=2)
    return registry


class _DisabledOwner:
    """Which disabled plugin supplies a component, a subcommand (kind ``"command"``) or a
    factor kind (kind ``"factor-kind"``, ``x_O``): asked only when a lookup fails, it loads
    the disabled plugins into a registry of their own, running their registration hooks
    only (a command's ``add_parser`` and ``run`` are recorded, never called; a failure
    there is ignored: the answer is then "unknown")."""

    def __init__(self, held_back: dict[str, Any]) -> None:
        self._held_back = held_back
        self._shadow: Registry | None = None

    def __call__(self, kind: str, name: str) -> DisabledPlugin | None:
        if self._shadow is None:
            self._shadow = Registry()
            for plugin_name, (load, dist, version, _) in self._held_back.items():
                try:
                    _register_one(self._shadow, plugin_name, load(), dist, version)
                except Exception:
                    continue
        if kind == "command":
            found: Any = self._shadow._commands.get(name)
        elif kind == "factor-kind":  # the implementation a bare kind such as x_O would pick
            of_kind = [e for e in self._shadow._entries.get("factor", {}).values()
                       if getattr(e.component, "factor_kind", None) == name]
            found = next((e for e in of_kind if getattr(e.component, "default", False)),
                         of_kind[0] if of_kind else None)
        else:
            found = self._shadow._entries.get(kind, {}).get(name)
        if found is None:
            return None
        _, dist, _, named = self._held_back[found.plugin]
        return DisabledPlugin(found.plugin, dist, named)


def get_registry() -> Registry:
    """The process-wide registry of installed plugins (loaded on first use)."""
    global _default
    if _default is None:
        _default = load_registry(warn=False)
    return _default


def loaded_plugin_of(package: str) -> str | None:
    """The plugin, in the registry already loaded, whose components live in the top-level
    package ``package``; None when none does or no registry is loaded (never loads one)."""
    if _default is None or not package:
        return None
    for entry in _default:
        if entry.component.__module__.split(".")[0] == package:
            return entry.plugin
    return None


def reset_registry() -> None:
    """Forget the cached registry (after installing plugins, or in tests)."""
    global _default
    _default = None
