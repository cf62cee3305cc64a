"""The plugin API's version, and the check that a plugin was written for this one.

The plugin API is what a plugin is written against: the hook specifications
(:mod:`famsec_core.hookspecs`), the component interfaces (:mod:`famsec_core.components`),
the evidence types and the values factors return. Its version is ``MAJOR.MINOR``: a minor
release only adds (new hooks, new optional methods, new fields with defaults); a major
release may change or remove. A plugin states the version it was written against as a
module attribute ``FAMSEC_PLUGIN_API = "1.0"``; it loads when the major versions agree and
its minor is at most ours. A plugin that states none is loaded as it is.
"""

from __future__ import annotations

import re

from .errors import PluginError

__all__ = ["PLUGIN_API_VERSION", "PLUGIN_API_ATTRIBUTE", "parse_api_version",
           "check_plugin_api"]

#: The plugin API this famsec provides.
PLUGIN_API_VERSION = "1.3"
#: The module attribute in which a plugin states the plugin API it was written against.
PLUGIN_API_ATTRIBUTE = "FAMSEC_PLUGIN_API"

_VERSION = re.compile(r"(\d+)\.(\d+)")


def parse_api_version(text: object) -> tuple[int, int]:
    """``"1.0"`` -> ``(1, 0)``; anything else is a :class:`PluginError`."""
    match = _VERSION.fullmatch(text) if isinstance(text, str) else None
    if match is None:
        raise PluginError(f"{PLUGIN_API_ATTRIBUTE} = {text!r} is not a plugin API version; "
                          "expected 'MAJOR.MINOR', e.g. '1.0'")
    return int(match.group(1)), int(match.group(2))


def check_plugin_api(stated: object) -> None:
    """Refuse a plugin written for a plugin API this famsec does not provide."""
    if stated is None:
        return
    want = parse_api_version(stated)
    have = parse_api_version(PLUGIN_API_VERSION)
    if want[0] != have[0] or want[1] > have[1]:
        advice = "upgrade famsec" if want > have else "use a release of the plugin for it"
        raise PluginError(f"was written for famsec plugin API {stated}; this famsec "
                          f"provides {PLUGIN_API_VERSION} ({advice})")
