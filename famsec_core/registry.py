"""The typed component registry: who supplied what, found by name."""

from __future__ import annotations

import argparse
from collections.abc import Callable, Iterator
from typing import Any, Literal, cast, overload

import attrs

from .components import COMPONENT_KINDS, Component, Factor, Interpreter, Solver, Surrogate, Task
from .errors import DuplicateComponentError, PluginError, UnknownComponentError
from .evidence import Evidence
from .params import suggest
from .values import FACTOR_KINDS

__all__ = ["Entry", "Command", "PluginFailure", "DisabledPlugin", "Registry", "Registrar",
           "DISABLE_ENV"]

#: Environment variable: the names of plugins not to load (comma or space separated; read
#: by :mod:`famsec_core.plugins`, which re-exports it).
DISABLE_ENV = "FAMSEC_DISABLE_PLUGINS"


@attrs.frozen
class Entry:
    """A registered component class and where it came from."""

    kind: str
    name: str
    component: type[Component]
    plugin: str
    distribution: str | None = None
    version: str | None = None

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "kind": self.kind, "name": self.name, "plugin": self.plugin,
            "distribution": self.distribution, "version": self.version,
            "summary": self.component.summary, "component_version": self.component.version}
        if issubclass(self.component, Factor):
            out["factor_kind"] = self.component.factor_kind
            out["default"] = self.component.default
        return out


@attrs.frozen
class Command:
    """A CLI subcommand contributed by a plugin."""

    name: str
    help: str
    add_parser: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]
    plugin: str
    distribution: str | None = None


@attrs.frozen
class PluginFailure:
    """A plugin that could not be loaded, and why (it is skipped; others still load)."""

    plugin: str
    distribution: str | None
    stage: str
    error: str

    def __str__(self) -> str:
        dist = f" (distribution {self.distribution})" if self.distribution else ""
        return f"plugin {self.plugin!r}{dist} failed to {self.stage}: {self.error}"

    def to_json(self) -> dict[str, Any]:
        return attrs.asdict(self)


@attrs.frozen
class DisabledPlugin:
    """A plugin skipped because ``FAMSEC_DISABLE_PLUGINS`` names it: ``named`` holds the
    names given there that matched it (its own, its distribution's, or both)."""

    plugin: str
    distribution: str | None
    named: tuple[str, ...]

    def reason(self) -> str:
        """Why it is disabled and how to enable it, for a one-line error."""
        names = " and ".join(repr(n) for n in self.named)
        if self.named == (self.plugin,):
            why = f"its plugin {self.plugin!r} is named in {DISABLE_ENV}"
        else:
            why = (f"its plugin {self.plugin!r} (distribution {self.distribution!r}) is "
                   f"disabled by {names} in {DISABLE_ENV}")
        return f"{why}; remove {names} from {DISABLE_ENV} to enable it"


#: The base class of each component kind below the registry's layer: a registered class
#: of that kind subclasses it, so :meth:`Registry.get` and :meth:`Registry.create` are
#: typed by kind (a recorder, from a higher layer, is typed as a Component).
BASE_CLASSES: dict[str, type[Component]] = {
    "task": Task, "solver": Solver, "surrogate": Surrogate, "factor": Factor,
    "interpreter": Interpreter}


def _factor_class(entry: Entry) -> type[Factor]:
    """The class of an entry in the factor table (:meth:`Registry.add` checked it)."""
    return cast("type[Factor]", entry.component)


class Registry:
    """Components of every kind, keyed by name, with the plugin that supplied each."""

    def __init__(self) -> None:
        self._entries: dict[str, dict[str, Entry]] = {k: {} for k in COMPONENT_KINDS}
        self._commands: dict[str, Command] = {}
        self.failures: list[PluginFailure] = []
        #: Plugins skipped because ``FAMSEC_DISABLE_PLUGINS`` names them.
        self.disabled: list[str] = []
        #: Asked, on a failed lookup, which disabled plugin would supply ``(kind, name)``
        #: (kind ``"command"`` for a subcommand; set by
        #: :func:`famsec_core.plugins.load_registry`; None: no plugin is disabled).
        self.disabled_owner: Callable[[str, str], DisabledPlugin | None] | None = None

    # -- adding -------------------------------------------------------------------------
    def add(self, component: type[Component], *, plugin: str = "<direct>",
            distribution: str | None = None, version: str | None = None) -> Entry:
        """Register a component class; its ``kind`` and ``name`` say where it goes."""
        if not (isinstance(component, type) and issubclass(component, Component)):
            raise PluginError(f"{component!r} is not a famsec Component subclass")
        kind = getattr(component, "kind", None)
        name = getattr(component, "name", None)
        if kind not in self._entries:
            raise PluginError(f"{component.__name__} has kind {kind!r}; expected one of "
                              f"{', '.join(COMPONENT_KINDS)}")
        if not isinstance(name, str) or not name:
            raise PluginError(f"{component.__name__} needs a non-empty string 'name'")
        base = BASE_CLASSES.get(kind, Component)
        if not issubclass(component, base):
            raise PluginError(f"{component.__name__} has kind {kind!r} but does not subclass "
                              f"famsec's {base.__name__}")
        if getattr(component, "__abstractmethods__", None):
            missing = ", ".join(sorted(component.__abstractmethods__))
            raise PluginError(f"{kind} {name!r} ({component.__name__}) does not implement "
                              f"{missing}")
        if issubclass(component, Factor):
            if getattr(component, "factor_kind", None) not in FACTOR_KINDS:
                raise PluginError(f"factor {name!r} needs factor_kind in {FACTOR_KINDS}")
            evidence = getattr(component, "evidence", None)
            if not (isinstance(evidence, type) and issubclass(evidence, Evidence)):
                raise PluginError(f"factor {name!r} needs 'evidence' set to an Evidence "
                                  f"subclass; got {evidence!r}")
        existing = self._entries[kind].get(name)
        if existing is not None:
            raise DuplicateComponentError(
                f"{kind} {name!r} from plugin {plugin!r} clashes with the one from plugin "
                f"{existing.plugin!r}; component names must be unique within a kind")
        entry = Entry(kind, name, component, plugin, distribution, version)
        self._entries[kind][name] = entry
        return entry

    def add_command(self, command: Command) -> None:
        if command.name in self._commands:
            raise DuplicateComponentError(
                f"command {command.name!r} from plugin {command.plugin!r} clashes with the "
                f"one from plugin {self._commands[command.name].plugin!r}")
        self._commands[command.name] = command

    # -- finding ------------------------------------------------------------------------
    def entries(self, kind: str | None = None) -> list[Entry]:
        kinds = [kind] if kind else list(COMPONENT_KINDS)
        return [e for k in kinds for _, e in sorted(self._entries[self._kind(k)].items())]

    def __iter__(self) -> Iterator[Entry]:
        return iter(self.entries())

    def names(self, kind: str) -> list[str]:
        return sorted(self._entries[self._kind(kind)])

    def entry(self, kind: str, name: str) -> Entry:
        """The entry for ``name``; for factors, ``name`` may be a kind such as ``x_Q``."""
        table = self._entries[self._kind(kind)]
        if name in table:
            return table[name]
        if kind == "factor" and name in FACTOR_KINDS:
            return self.default_factor(name)
        owner = self.disabled_owner(kind, name) if self.disabled_owner is not None else None
        if owner is not None:
            raise UnknownComponentError(f"{kind} {name!r} is disabled: {owner.reason()}")
        pool = list(table) + (list(FACTOR_KINDS) if kind == "factor" else [])
        known = ", ".join(sorted(table)) or "none installed"
        raise UnknownComponentError(f"no {kind} named {name!r}{suggest(name, pool)} "
                                    f"(available: {known}){self._failure_note()}")

    @overload
    def get(self, kind: Literal["task"], name: str) -> type[Task]: ...
    @overload
    def get(self, kind: Literal["solver"], name: str) -> type[Solver]: ...
    @overload
    def get(self, kind: Literal["surrogate"], name: str) -> type[Surrogate]: ...
    @overload
    def get(self, kind: Literal["factor"], name: str) -> type[Factor]: ...
    @overload
    def get(self, kind: Literal["interpreter"], name: str) -> type[Interpreter]: ...
    @overload
    def get(self, kind: str, name: str) -> type[Component]: ...

    def get(self, kind: str, name: str) -> type[Component]:
        """The class registered as ``name`` of ``kind``, typed by its kind
        (:meth:`add` checked that it is a subclass of the kind's base class)."""
        return self.entry(kind, name).component

    @overload
    def create(self, kind: Literal["task"], name: str, **params: Any) -> Task: ...
    @overload
    def create(self, kind: Literal["solver"], name: str, **params: Any) -> Solver: ...
    @overload
    def create(self, kind: Literal["surrogate"], name: str, **params: Any) -> Surrogate: ...
    @overload
    def create(self, kind: Literal["factor"], name: str, **params: Any) -> Factor: ...
    @overload
    def create(self, kind: Literal["interpreter"], name: str, **params: Any) -> Interpreter: ...
    @overload
    def create(self, kind: str, name: str, **params: Any) -> Any: ...

    def create(self, kind: str, name: str, **params: Any) -> Any:
        """Instantiate the component ``name`` of ``kind`` with validated parameters."""
        return self.get(kind, name)(**params)

    def default_factor(self, factor_kind: str) -> Entry:
        """The implementation a bare factor kind picks (the one marked ``default``)."""
        cands = [e for e in self._entries["factor"].values()
                 if _factor_class(e).factor_kind == factor_kind]
        if not cands:
            owner = self.disabled_owner("factor-kind", factor_kind) \
                if self.disabled_owner is not None else None
            if owner is not None:
                raise UnknownComponentError(f"factor kind {factor_kind!r} is disabled: "
                                            f"{owner.reason()}")
            raise UnknownComponentError(f"no factor of kind {factor_kind!r} is installed"
                                        f"{self._failure_note()}")
        defaults = [e for e in cands if _factor_class(e).default]
        if len(defaults) == 1:
            return defaults[0]
        if len(cands) == 1:
            return cands[0]
        names = ", ".join(sorted(e.name for e in (defaults or cands)))
        raise UnknownComponentError(f"factor kind {factor_kind!r} has several implementations "
                                    f"({names}) and no single default; name one")

    def factors_of(self, factor_kind: str) -> list[Entry]:
        return [e for e in self.entries("factor") if _factor_class(e).factor_kind == factor_kind]

    def commands(self) -> list[Command]:
        return [self._commands[k] for k in sorted(self._commands)]

    def disabled_command(self, name: str) -> DisabledPlugin | None:
        """The disabled plugin that would supply the subcommand ``name``, if any."""
        if name in self._commands or self.disabled_owner is None:
            return None
        return self.disabled_owner("command", name)

    def origin(self, component: type[Component]) -> Entry | None:
        """The entry that registered exactly the class ``component``, if any."""
        for table in self._entries.values():
            for entry in table.values():
                if entry.component is component:
                    return entry
        return None

    def plugin_of_module(self, module: str) -> tuple[str, str | None] | None:
        """``(plugin, distribution)`` whose components or commands live in the top-level
        package of ``module``; None when no plugin, or more than one, does."""
        top = module.partition(".")[0]
        if top == "famsec_core":
            return None
        found = {(e.plugin, e.distribution) for e in self.entries()
                 if e.component.__module__.partition(".")[0] == top}
        found |= {(c.plugin, c.distribution) for c in self._commands.values()
                  if getattr(c.run, "__module__", "").partition(".")[0] == top}
        return found.pop() if len(found) == 1 else None

    def _failure_note(self) -> str:
        """A hint for lookup errors: plugins that failed to load, or were disabled, may be
        the cause."""
        note = ""
        if self.failures:
            names = ", ".join(repr(f.plugin) for f in self.failures)
            note = f"; plugins that failed to load: {names} (see `famsec plugins`)"
        if self.disabled:
            note += ("; plugins disabled by FAMSEC_DISABLE_PLUGINS: "
                     + ", ".join(repr(n) for n in self.disabled))
        return note

    def _kind(self, kind: str) -> str:
        if kind not in self._entries:
            raise UnknownComponentError(f"unknown component kind {kind!r}"
                                        f"{suggest(kind, COMPONENT_KINDS)} (kinds: "
                                        f"{', '.join(COMPONENT_KINDS)})")
        return kind


class Registrar:
    """What every ``famsec_register_<kind>s`` hook receives, bound to that hook's kind.

    ``add(ComponentClass)`` registers a component of the hook's kind (a task in
    ``famsec_register_tasks``, ...); in ``famsec_register_commands``,
    ``add_command(name, add_parser, run, help=...)`` registers a CLI subcommand. Each
    registration records the plugin and distribution it came from. famsec builds the
    registrar; a plugin only calls it.
    """

    def __init__(self, registry: Registry, kind: str, plugin: str,
                 distribution: str | None, version: str | None) -> None:
        self._registry, self._kind = registry, kind
        self._plugin, self._dist, self._version = plugin, distribution, version
        #: Names registered through this registrar, in order.
        self.added: list[str] = []

    @property
    def kind(self) -> str:
        """The kind this registrar registers (``"command"`` in the commands hook)."""
        return self._kind

    def add(self, component: type[Component]) -> None:
        """Register ``component``, a class of this registrar's kind."""
        if self._kind == "command":
            raise PluginError("the commands hook registers subcommands with "
                              "registry.add_command(name, add_parser, run, help=...)")
        kind = getattr(component, "kind", None)
        if kind != self._kind:
            raise PluginError(f"{getattr(component, '__name__', component)!r} has kind "
                              f"{kind!r} but was added in the {self._kind} hook")
        self._registry.add(component, plugin=self._plugin, distribution=self._dist,
                           version=self._version)
        self.added.append(component.name)

    def add_command(self, name: str, add_parser: Callable[[argparse.ArgumentParser], None],
                    run: Callable[[argparse.Namespace], int], *, help: str = "") -> None:
        """Register the subcommand ``famsec NAME``: ``add_parser(parser)`` adds its
        arguments to an argparse subparser, ``run(args)`` does the work and returns the
        exit status."""
        if self._kind != "command":
            raise PluginError(f"command {name!r} was added in the {self._kind} hook; "
                              "register commands in famsec_register_commands")
        if not isinstance(name, str) or not name:
            raise PluginError(f"command name {name!r} must be a non-empty string")
        if not (callable(add_parser) and callable(run)):
            raise PluginError(f"command {name!r} needs callables add_parser(parser) and "
                              "run(args)")
        self._registry.add_command(Command(name, help, add_parser, run, self._plugin,
                                           self._dist))
        self.added.append(name)
