"""Where the core calls plugin code: a broken contract becomes a PluginError naming the plugin.

A component that returns the wrong thing, or raises an exception its interface does not
allow, is a bug in its plugin, not the user's mistake. The core checks what crosses the
boundary (once per call of ``solve``, ``run_episodes``, ``compute``; never inside compiled
loops) and turns such failures into one :class:`~famsec_core.errors.PluginError` whose
message starts with who is at fault: ``plugin 'X' (distribution Y): solver 'Z': ...``.

Deliberate errors pass through unchanged (:data:`PASSED_THROUGH`): a ``FamsecError`` is a
component's own account of bad input, and ``MemoryError`` and ``OverflowError`` mean the
sizes asked for are too large (the CLI says so).
"""

from __future__ import annotations

import types
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from .errors import FamsecError, PluginError

__all__ = ["PASSED_THROUGH", "origin", "broken", "raised", "calling", "solve", "unexpected"]

#: Exceptions a component may raise on purpose; everything else is a bug in its plugin.
PASSED_THROUGH: tuple[type[BaseException], ...] = (FamsecError, MemoryError, OverflowError)


def _registry() -> Any:
    from .plugins import get_registry

    try:
        return get_registry()
    except Exception:  # pragma: no cover - reporting a bug must not fail on another
        return None


def _plugin_prefix(plugin: str | None, distribution: str | None) -> str:
    if plugin is None:
        return ""
    return f"plugin {plugin!r}" + (f" (distribution {distribution})" if distribution else "")


def origin(component: Any) -> tuple[str, str | None, str | None]:
    """``(who, plugin, distribution)`` for a component (instance or class) or a policy.

    ``who`` reads ``plugin 'X' (distribution Y): solver 'Z'``; a class no registered plugin
    supplied is named by its module instead.
    """
    cls = component if isinstance(component, type) else type(component)
    kind, name = getattr(cls, "kind", None), getattr(cls, "name", None)
    what = f"{kind} {name!r}" if isinstance(kind, str) and isinstance(name, str) else \
        f"{cls.__qualname__}"
    reg = _registry()
    entry = reg.origin(cls) if reg is not None else None
    if entry is not None:
        plugin, dist = entry.plugin, entry.distribution
    else:
        found = reg.plugin_of_module(cls.__module__) if reg is not None else None
        plugin, dist = found if found is not None else (None, None)
        if found is None:
            what += f" (class {cls.__qualname__} in module {cls.__module__})"
    prefix = _plugin_prefix(plugin, dist)
    return (f"{prefix}: {what}" if prefix else what), plugin, dist


def broken(component: Any, problem: str) -> PluginError:
    """The PluginError for ``component`` (or a policy) breaking its contract: ``problem``."""
    who, plugin, dist = origin(component)
    return PluginError(f"{who}: {problem}", plugin=plugin, distribution=dist,
                       component=who.rpartition(": ")[2])


def raised(component: Any, call: str, exc: BaseException) -> PluginError:
    """The PluginError for ``call`` of ``component`` raising ``exc`` unexpectedly."""
    detail = f": {exc}" if str(exc) else ""
    return broken(component, f"{call} raised {type(exc).__name__}{detail}")


@contextmanager
def calling(component: Any, call: str) -> Iterator[None]:
    """Run plugin code; an exception other than :data:`PASSED_THROUGH` becomes a
    PluginError naming ``component`` and ``call`` (the original is its ``__cause__``)."""
    try:
        yield
    except PASSED_THROUGH:
        raise
    except Exception as exc:
        raise raised(component, call, exc) from exc


def solve(solver: Any, task: Any, seed: int) -> Any:
    """``solver.solve(task, seed)``, checked: it must return a famsec Policy."""
    from .components import Policy

    with calling(solver, "solve()"):
        policy = solver.solve(task, seed)
    if not isinstance(policy, Policy):
        raise broken(solver, f"solve() returned {type(policy).__name__}; expected a famsec "
                             "Policy")
    return policy


def unexpected(exc: BaseException, command: Any = None) -> PluginError | None:
    """An unexpected exception that escaped to the CLI, blamed on a plugin if it can be.

    The innermost frame of the traceback that lies in a plugin's package names the plugin;
    failing that, the plugin that supplied the CLI ``command`` (a registry ``Command``).
    None when no plugin is involved (a bug in famsec itself).
    """
    reg = _registry()
    detail = f"{type(exc).__name__}" + (f": {exc}" if str(exc) else "")
    frames: list[types.FrameType] = []
    tb = exc.__traceback__
    while tb is not None:
        frames.append(tb.tb_frame)
        tb = tb.tb_next
    for frame in reversed(frames):
        module = str(frame.f_globals.get("__name__", ""))
        if reg is None or module.partition(".")[0] == "famsec_core":
            continue
        found = reg.plugin_of_module(module)
        if found is not None:
            where = f"{module}.{frame.f_code.co_qualname}"
            return PluginError(f"{_plugin_prefix(*found)}: unexpected {detail} (in {where})",
                               plugin=found[0], distribution=found[1])
    if command is not None:
        return PluginError(f"{_plugin_prefix(command.plugin, command.distribution)}: "
                           f"command {command.name!r} raised {detail}", plugin=command.plugin,
                           distribution=command.distribution, component=f"command "
                           f"{command.name!r}")
    return None
