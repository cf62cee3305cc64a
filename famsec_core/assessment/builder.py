"""Building an assessment's components from their declarations, each error naming the key
path of the value at fault (``candidates[2].params.depth``) and what is allowed."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..components import Component
from ..errors import FamsecError
from ..input_errors import InputFileError
from ..params import suggest
from .toml_reader import AssessmentFileError

__all__ = ["Builder", "brief"]


def brief(component: Component) -> str:
    """``name(param=value, ...)`` with the parameters that differ from their defaults."""
    spec = component.params
    changed = {k: v for k, v in component.params.to_json(component.options).items()
               if v != spec[k].to_json(spec[k].default)}
    return f"{component.name}(" + ", ".join(f"{k}={v!r}" for k, v in changed.items()) + ")"


class Builder:
    """Looks components up in a registry and builds them; errors carry ``source`` (the
    file, or ``assessment``) and the key path."""

    def __init__(self, source: str, registry: Any) -> None:
        self.source = source
        self.registry = registry

    def fail(self, key: str, message: str) -> AssessmentFileError:
        return AssessmentFileError(self.source, key, message)

    def component_class(self, kind: str, name: str, key: str) -> type[Component]:
        try:
            return self.registry.entry(kind, name).component
        except FamsecError as exc:
            raise self.fail(key, str(exc)) from None

    def build(self, kind: str, name: str, params: Mapping[str, Any], key: str,
              name_key: str | None = None, params_key: str | None = None) -> Any:
        """The component ``name`` built with ``params`` (at ``params_key``, default
        ``key``.params); an unknown name is reported at ``name_key`` (default ``key``.name,
        ``key``.solver for solvers)."""
        default = f"{key}.solver" if kind == "solver" else f"{key}.name"
        cls = self.component_class(kind, name, name_key or default)
        spec = cls.params
        pkey = params_key or f"{key}.params"
        for pname, value in params.items():
            where = f"{pkey}.{pname}"
            if pname not in spec:
                known = ", ".join(spec.names) or "none"
                raise self.fail(where, f"{cls.label()} has no parameter {pname!r}"
                                f"{suggest(pname, spec.names)} (parameters: {known})")
            try:
                spec[pname].validate(value, owner=cls.label())
            except FamsecError as exc:
                raise self.fail(where, str(exc)) from None
        try:
            return cls(**params)
        except InputFileError:
            raise  # a bad value in a file a parameter names (a road network): its own line
        except FamsecError as exc:
            raise self.fail(pkey, str(exc)) from None

