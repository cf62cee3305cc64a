"""MkDocs hook: the reference pages, written at every build from the code, and the site's checks.

- The reference (``reference/...``): one page per component kind with every built-in
  component's summary and parameter table (``Component.describe()``, from its ``ParamSpec``);
  one page per module of ``famsec_core`` (each public submodule a section rendering its
  ``__all__`` with mkdocstrings; a name a module re-exports links to where it is defined);
  one page per built-in plugin's package; one for the pytest plugin. The pages are added to
  the nav under *Reference*.
- A page in ``docs/`` that is not in the nav is reported (a warning: ``--strict`` fails).
- A link out of ``docs/`` to a file of the repository is served from a copy of that file in
  the site (``repository/PATH``); a link to a folder becomes its path in code; a link to
  something the repository does not have is reported.

``reference_pages()`` is the plan of the pages without MkDocs; the tests use it.
"""

from __future__ import annotations

import importlib
import logging
import pkgutil
import posixpath
import re
import types
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import cache
from importlib import metadata
from pathlib import Path
from typing import Any

log = logging.getLogger("mkdocs.hooks.famsec")

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = "reference"
CORE = "famsec_core"
PYTEST_PLUGIN = "famsec_pytest"
#: The distribution whose plugins are the built-ins (a third party's are left out).
DISTRIBUTION = "famsec"
#: Page title of each component kind.
KIND_TITLES = {"task": "Tasks", "solver": "Solvers", "surrogate": "Surrogates",
               "factor": "Factors", "interpreter": "Interpreters", "recorder": "Recorders"}
_LINK = re.compile(r"(?<!!)\[(?P<text>[^\]\n]*)\]\((?P<target>[^)\s]+)\)")


@dataclass
class Page:
    """One generated page: where it goes, its nav title and its Markdown."""

    path: str
    title: str
    markdown: str


@dataclass
class Reference:
    """The generated pages, their nav, and each public name's place: Python path -> page."""

    pages: list[Page] = field(default_factory=list)
    nav: list[Any] = field(default_factory=list)
    places: dict[str, str] = field(default_factory=dict)
    #: Public name -> the Python path under which the reference renders it.
    targets: dict[str, str] = field(default_factory=dict)


def public_modules(package: str) -> list[str]:
    """``package`` and every submodule of it whose dotted name has no part starting with _."""
    pkg = importlib.import_module(package)
    names = [package]
    if hasattr(pkg, "__path__"):
        names += [m.name for m in pkgutil.walk_packages(pkg.__path__, package + ".")
                  if not any(part.startswith("_") for part in m.name.split("."))]
    return sorted(names)


def extra_members(module: str) -> list[str]:
    """Public names ``module`` documents besides its ``__all__``: the hooks a plugin
    implements, in famsec_core.hookspecs."""
    if module != "famsec_core.hookspecs":
        return []
    from famsec_core.hookspecs import HOOKS

    return list(HOOKS)


def exported(module: str) -> list[str]:
    """The names in ``module.__all__`` (empty when it has none)."""
    return list(getattr(importlib.import_module(module), "__all__", ()))


@cache
def _griffe_package(package: str) -> Any:
    import griffe

    # From the sources only (as mkdocstrings reads them), found through the installed
    # (editable) distribution: never from a runtime object, whose docstring is its type's.
    return griffe.load(package, resolve_aliases=True, resolve_external=False,
                       allow_inspection=False)


def _griffe_module(module: str) -> Any:
    package = _griffe_package(module.split(".")[0])
    return package[module.split(".", 1)[1]] if "." in module else package


def canonical(module: str, name: str) -> str:
    """The Python path where ``module.name`` is defined (following re-exports, also those
    a module's ``__getattr__`` makes on first use)."""
    value = getattr(importlib.import_module(module), name)
    if isinstance(value, types.ModuleType):
        return value.__name__
    if isinstance(value, (type, types.FunctionType)) and "<" not in value.__qualname__:
        return f"{value.__module__}.{value.__qualname__}"
    member = _griffe_module(module).members.get(name)
    if member is not None and not member.is_module:
        return member.final_target.path if member.is_alias else member.path
    for sub in public_modules(module):
        found = _griffe_module(sub).members.get(name)
        if found is not None and not found.is_alias and not found.is_module:
            return found.path
    raise LookupError(f"{module}.{name} is in __all__ but defined nowhere under {module}")


def _static_path(module: str, name: str) -> str | None:
    """What griffe (reading the source) finds as ``module.name``, if anything."""
    member = _griffe_module(module).members.get(name)
    if member is None:
        return None
    return member.final_target.path if member.is_alias else member.path


def builtin_plugins() -> dict[str, str]:
    """Plugin name -> package, for the plugins of the famsec distribution."""
    eps = metadata.distribution(DISTRIBUTION).entry_points
    return {ep.name: ep.value.split(".")[0].split(":")[0]
            for ep in sorted(eps, key=lambda e: e.name) if ep.group == "famsec"}


def _ref(text: str, path: str) -> str:
    return f"[`{text}`][{path}]"


def _render(module: str, members: list[str] | None, heading_level: int = 2) -> str:
    """A mkdocstrings block for ``module`` with only ``members`` (None: its public ones)."""
    lines = [f"::: {module}", "    options:", f"      heading_level: {heading_level}"]
    if members is not None:
        lines.append("      members:" + ("" if members else " false"))
        lines += [f"        - {m}" for m in members]
    return "\n".join(lines)


def _module_section(module: str, ref: Reference, page: str, heading_level: int,
                    render_all: bool = False) -> str:
    """The section of one module: its own names rendered, its re-exports linked (or, with
    ``render_all``, rendered here too: a plugin's package, whose modules have no page)."""
    names = exported(module) + extra_members(module)
    own, reexports, apart = [], [], []
    for name in names:
        path = canonical(module, name)
        public = f"{module}.{name}"
        ref.places[public] = page
        if path == public or (render_all and _static_path(module, name) == path):
            own.append((name, path))
            ref.targets[public] = public
        elif render_all:  # made on first use, or shadowed by a submodule of the same name
            apart.append((name, path))
            ref.targets[public] = path
        else:
            reexports.append((name, path))
            ref.targets[public] = path
    out = [_render(module, [n for n, _ in own], heading_level)]
    out += [_render(path, None, heading_level + 1) for _, path in apart]
    if reexports:
        out.append(f"\nAlso importable from `{module}`:\n\n| name | defined in |\n|---|---|")
        out += [f"| `{name}` | {_ref(path, path)} |" for name, path in reexports]
    return "\n".join(out)


def _core_pages(ref: Reference) -> list[Any]:
    modules = public_modules(CORE)
    tops: dict[str, list[str]] = {}
    for mod in modules:
        top = ".".join(mod.split(".")[:2])
        tops.setdefault(top, []).append(mod)
    nav: list[Any] = []
    for top, mods in sorted(tops.items(), key=lambda kv: (kv[0] != CORE, kv[0])):
        path = f"{REFERENCE}/core/{'index' if top == CORE else top.split('.', 1)[1]}.md"
        mods = [top] if top == CORE else mods
        # The module's own heading is the page's title; each submodule is a section.
        parts = [_module_section(mod, ref, path, 1 if mod == top else 2) for mod in mods]
        ref.pages.append(Page(path, top, "\n\n".join(parts) + "\n"))
        nav.append({top: path})
    return nav


def _components(plugins: dict[str, str]) -> Iterator[Any]:
    from famsec_core.plugins import load_registry

    registry = load_registry(warn=False)
    for entry in registry.entries():
        if entry.distribution == DISTRIBUTION and entry.plugin in plugins:
            yield entry


def _class_path(entry: Any, plugins: dict[str, str]) -> str:
    cls = entry.component
    package = plugins[entry.plugin]
    if cls.__name__ in exported(package):
        return f"{package}.{cls.__name__}"
    return f"{cls.__module__}.{cls.__qualname__}"


def _component_pages(ref: Reference, plugins: dict[str, str]) -> list[Any]:
    entries = list(_components(plugins))
    nav = []
    for kind, title in KIND_TITLES.items():
        mine = sorted((e for e in entries if e.kind == kind), key=lambda e: (e.plugin, e.name))
        path = f"{REFERENCE}/components/{kind}s.md"
        parts = [f"# {title}\n",
                 f"Every built-in {kind}, by plugin: its summary and its parameters (the "
                 "table is generated from the component's declared `ParamSpec`; "
                 f"`famsec plugins` lists what is installed).\n"]
        plugin = None
        for e in mine:
            if e.plugin != plugin:
                plugin = e.plugin
                parts.append(f"## Plugin `{plugin}`\n\nPackage "
                             f"[`{plugins[plugin]}`]({_plugin_page(plugin, kind)}).\n")
            cls_path = _class_path(e, plugins)
            parts.append(e.component.describe() + f"\n\nClass: {_ref(cls_path, cls_path)}.\n")
        if not mine:
            parts.append(f"famsec ships no {kind} of its own.\n")
        ref.pages.append(Page(path, title, "\n".join(parts)))
        nav.append({title: path})
    return nav


def _plugin_page(plugin: str, kind: str) -> str:
    return f"../plugins/{plugin}.md"


def _plugin_pages(ref: Reference, plugins: dict[str, str]) -> list[Any]:
    entries = list(_components(plugins))
    nav = []
    for plugin, package in plugins.items():
        path = f"{REFERENCE}/plugins/{plugin}.md"
        parts = [_module_section(package, ref, path, 1, render_all=True)]
        mine = [e for e in entries if e.plugin == plugin]
        if mine:
            parts.append("\n## Its components\n\n| kind | name | summary |\n|---|---|---|")
            parts += [f"| {e.kind} | [`{e.name}`](../components/{e.kind}s.md#"
                      f"{e.kind}-{_slug(e.name)}) | {e.component.summary} |" for e in mine]
            hidden = [e for e in mine if _class_path(e, plugins) != f"{package}."
                      f"{e.component.__name__}"]
            for e in hidden:
                parts.append("\n" + _render(_class_path(e, plugins), None, 3))
        ref.pages.append(Page(path, plugin, "\n".join(parts) + "\n"))
        nav.append({plugin: path})
    return nav


def _slug(text: str) -> str:
    return re.sub(r"[^\w-]", "", text.lower().replace(" ", "-"))


def _index_page(ref: Reference) -> None:
    from famsec_core.components import COMPONENT_KINDS
    from famsec_core.evidence import EVIDENCE_BY_KIND
    from famsec_core.hookspecs import HOOKS

    hook_of = {kind: hook for hook, kind in HOOKS.items()}
    rows = []
    for kind in COMPONENT_KINDS:
        module = "famsec_core.recorder" if kind == "recorder" else "famsec_core.components"
        base = f"{module}.{kind.capitalize()}"
        hook = f"famsec_core.hookspecs.{hook_of[kind]}"
        rows.append(f"| {kind} | {_ref(kind.capitalize(), base)} | {_ref(hook_of[kind], hook)}"
                    f" | [built-in {KIND_TITLES[kind].lower()}](components/{kind}s.md) |")
    evidence = [f"| {kind} | " + ", ".join(_ref(c.__name__, f"{c.__module__}.{c.__qualname__}")
                                          for c in classes) + " |"
                for kind, classes in EVIDENCE_BY_KIND.items()]
    text = f"""# Reference

Generated from the code at every build: every public name of `famsec_core` (each module's
`__all__`), of the pytest plugin `famsec_pytest` and of each built-in plugin's package,
and every built-in component with its parameter table. The command line's errors and exit
statuses are on [their own page](../cli.md); how these pages are made is in
[the documentation site](../docs-site.md).

## Component kinds

Each kind is an abstract class to subclass and a hook to register it with
([writing a plugin](../plugin-guide.md));
[`famsec_register_commands`][famsec_core.hookspecs.famsec_register_commands] adds CLI
subcommands.

| kind | interface | hook | built-in |
|---|---|---|---|
{chr(10).join(rows)}

## Evidence per factor kind

| factor kind | evidence types |
|---|---|
{chr(10).join(evidence)}

## The top-level names

`import famsec_core` gives these; each is documented where it is defined.

| name | defined in |
|---|---|
"""
    top = [f"| `{n}` | {_ref(p, p)} |" for n in exported(CORE)
           if (p := canonical(CORE, n)) != f"{CORE}.{n}"]
    own = [f"| `{n}` | [`{CORE}.{n}`](core/index.md#{CORE}.{n}) |" for n in exported(CORE)
           if canonical(CORE, n) == f"{CORE}.{n}"]
    ref.pages.insert(0, Page(f"{REFERENCE}/index.md", "Reference", text + "\n".join(own + top)
                             + "\n"))


@cache
def reference_pages() -> Reference:
    """Every generated page, its nav, and the page and path of each public name."""
    ref = Reference()
    plugins = builtin_plugins()
    components = _component_pages(ref, plugins)
    core = _core_pages(ref)
    plugin_nav = _plugin_pages(ref, plugins)
    pytest_path = f"{REFERENCE}/{PYTEST_PLUGIN}.md"
    ref.pages.append(Page(pytest_path, PYTEST_PLUGIN,
                          _module_section(PYTEST_PLUGIN, ref, pytest_path, 1) + "\n"))
    _index_page(ref)
    ref.nav = [{"Components by kind": components}, {"famsec_core": core},
               {"Plugins' packages": plugin_nav}, {"The pytest plugin": pytest_path}]
    return ref


# --- MkDocs events -------------------------------------------------------------------------


def _reference_section(nav: list[Any]) -> list[Any]:
    for item in nav:
        if isinstance(item, dict) and "Reference" in item:
            return item["Reference"]
    raise ValueError("mkdocs.yml's nav needs a 'Reference' section for the generated pages")


def on_config(config: Any) -> Any:
    # `mkdocs serve` runs every event again on each change: read the sources again.
    reference_pages.cache_clear()
    _griffe_package.cache_clear()
    section = _reference_section(config["nav"])
    section += [entry for entry in reference_pages().nav if entry not in section]
    return config


def _outside_links(config: Any, files: Any) -> dict[str, str]:
    """Repository path -> site path of each file that a page links to outside docs/."""
    out: dict[str, str] = {}
    docs = Path(config["docs_dir"])
    for file in files.documentation_pages():
        if file.generated_by:
            continue
        text = (docs / file.src_uri).read_text(encoding="utf-8")
        for match in _LINK.finditer(text):
            repo = _outside(file.src_uri, match["target"])
            if repo is not None and (ROOT / repo).is_file():
                out[repo] = f"repository/{repo}"
    return out


def _outside(src_uri: str, target: str) -> str | None:
    """The repository path of a relative link that leaves docs/, else None."""
    if re.match(r"^[a-z][a-z0-9+.-]*:|^#|^/", target):
        return None
    path = posixpath.normpath(posixpath.join(posixpath.dirname(src_uri),
                                             target.split("#", 1)[0]))
    if not path.startswith("../"):
        return None
    return posixpath.normpath(posixpath.join("docs", path))


def on_files(files: Any, config: Any) -> Any:
    from mkdocs.structure.files import File

    for page in reference_pages().pages:
        files.append(File.generated(config, page.path, content=page.markdown))
    for repo, site in _outside_links(config, files).items():
        files.append(File.generated(config, site, abs_src_path=str(ROOT / repo)))
    return files


def on_nav(nav: Any, config: Any, files: Any) -> Any:
    listed = {page.file.src_uri for page in nav.pages}
    for file in files.documentation_pages():
        if file.src_uri not in listed:
            log.warning(f"docs/{file.src_uri} is not in the nav of mkdocs.yml: add it to a "
                        "section of 'nav' (docs/docs-site.md, 'Adding a page')")
    return nav


def on_page_markdown(markdown: str, page: Any, config: Any, files: Any) -> str:
    src = page.file.src_uri

    def fix(match: re.Match[str]) -> str:
        target = match["target"]
        repo = _outside(src, target)
        if repo is None:
            return match[0]
        where = ROOT / repo
        if where.is_file():
            site = f"repository/{repo}"
            anchor = "#" + target.split("#", 1)[1] if "#" in target else ""
            return f"[{match['text']}]({posixpath.relpath(site, posixpath.dirname(src))}{anchor})"
        if where.is_dir():
            shown = f"`{repo}/`"
            return match["text"] if match["text"].strip("`/") == repo.strip("/") \
                else f"{match['text']} ({shown} in the repository)"
        log.warning(f"docs/{src} links to {target!r}, which is neither in docs/ nor in the "
                    "repository")
        return match[0]

    return _LINK.sub(fix, markdown)
