"""What every component kind shares: naming, parameters, ``config()``, pickling."""

from __future__ import annotations

import pickle

from ..components import Component
from ..params import ParamSpec
from ..values import to_jsonable
from .problems import Problems, component_name, json_problem

__all__ = ["check_component", "component_problems"]


def check_component(component: Component) -> None:
    """Checks every component kind shares: naming, parameters, config(), pickling."""
    problems = Problems(component_name(component))
    component_problems(component, problems)
    problems.raise_if_any()


def component_problems(c: Component, p: Problems, *, rebuild: bool = True) -> None:
    """The shared checks, added to ``p``; ``rebuild=False`` leaves out rebuilding and
    pickling (a recorder owns a file, so it is neither rebuilt nor pickled)."""
    if not p.expect(isinstance(c, Component), f"{c!r} is not a famsec Component"):
        return
    cls = type(c)
    for attr in ("name", "summary", "version"):
        value = getattr(cls, attr, None)
        p.expect(isinstance(value, str) and bool(value.strip()),
                 f"class attribute {attr!r} must be a non-empty string; got {value!r}")
    spec = getattr(cls, "params", None)
    if not isinstance(spec, ParamSpec):
        p.add(f"'params' must be a ParamSpec; got {spec!r}")
        return
    for param in spec:
        if param.default is not None:
            with p.attempt(f"validating the default of parameter {param.name!r}"):
                param.validate(param.default, c.label())
    with p.attempt("resolving options"):
        again = spec.resolve(dict(c.options), owner=c.label())
        p.expect(spec.to_json(again) == spec.to_json(c.options),
                 "options do not resolve to themselves")
    with p.attempt("config()"):
        config = c.config()
        for key in ("kind", "name", "version", "params"):
            p.expect(key in config, f"config() lacks {key!r}")
        p.expect(config.get("kind") == c.kind and config.get("name") == c.name,
                 "config() names another kind or name")
        why = json_problem(config)
        if why is None:
            p.expect(to_jsonable(config) == config, "config() holds non-JSON values "
                     "(numpy numbers, tuples, ...); it must be plain JSON")
        else:
            p.add(f"config() is not JSON-able: {why}")
        p.expect(c.config() == config, "config() differs between two calls")
        p.expect(list(config.get("params", {})) == list(spec.names),
                 "config()['params'] must list every declared parameter in order")
        if not rebuild:
            return
        with p.attempt("rebuilding from options"):
            p.expect(cls(**dict(c.options)).config() == config,
                     "a component rebuilt from its options has another config()")
        with p.attempt("pickling"):
            back = pickle.loads(pickle.dumps(c))
            p.expect(type(back) is cls and back.config() == config,
                     "a pickled and unpickled component has another config()")
    with p.attempt("repr()"):
        repr(c)
