"""The names of a new plugin: checked, and derived from the one the author gives."""

from __future__ import annotations

import importlib.util
import keyword
import re

import attrs

from ..errors import ParameterError

__all__ = ["PluginNames", "plugin_names"]

# PEP 508: letters, digits, '.', '_' and '-', starting and ending with a letter or digit.
_DISTRIBUTION = re.compile(r"^[A-Za-z0-9]([A-Za-z0-9._-]*[A-Za-z0-9])?$")


@attrs.frozen
class PluginNames:
    """``plugin`` (the entry-point name), ``distribution``, ``package``, ``title``."""

    plugin: str
    distribution: str
    package: str
    title: str


def plugin_names(name: str) -> PluginNames:
    """The names of plugin ``name`` (``grid-world``: distribution ``famsec-grid-world``,
    package ``famsec_grid_world``); ParameterError for a name that is not a valid
    distribution or package name, or whose package is already importable here."""
    plugin = name.strip().lower()
    if plugin.startswith("famsec-") or plugin.startswith("famsec_"):
        plugin = plugin[len("famsec-"):]
    if not _DISTRIBUTION.match(plugin):
        raise ParameterError(f"plugin name {name!r} is not a valid distribution name: use "
                             "letters, digits, '-', '_' and '.', starting and ending with a "
                             "letter or digit (e.g. grid-world)")
    package = "famsec_" + re.sub(r"[-_.]+", "_", plugin)
    if not package.isidentifier() or keyword.iskeyword(package):
        raise ParameterError(f"plugin name {name!r} gives the package name {package!r}, "
                             "which is not a Python identifier")
    if importlib.util.find_spec(package) is not None:
        raise ParameterError(f"plugin name {name!r} gives the package {package!r}, which is "
                             "already installed here; choose another name")
    title = re.sub(r"[-_.]+", " ", plugin).title().replace(" ", "")
    if not title[:1].isalpha():
        title = "Plugin" + title
    return PluginNames(re.sub(r"[_.]+", "-", plugin), f"famsec-{re.sub(r'[_.]+', '-', plugin)}",
                       package, title)
