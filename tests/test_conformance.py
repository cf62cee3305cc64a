"""Every installed component passes the testing kit: its conformance checker and its
kind's contract property suites (what ``famsec check`` runs).

The checks come from the registry at collection time (:func:`installed_checks`), so
components appear here as their plugins are installed; a solver is checked on every
task, and a pair it does not support passes with a correct refusal. The property suites
run at the active profile's examples times each suite's share (about 1.5 minutes for the
built-ins at famsec-ci; see docs/plugin-guide.md, "Testing your plugin").
"""

from __future__ import annotations

from typing import Any

import pytest

from famsec_core import get_registry
from famsec_core.testing.installed import InstalledCheck, installed_checks

REGISTRY = get_registry()


def _checks() -> list[Any]:
    return [pytest.param(c, id=c.id) for c in installed_checks(REGISTRY)]


@pytest.mark.parametrize("check", _checks())
def test_installed_component_passes_the_kit(check: InstalledCheck) -> None:
    outcomes = check.run()
    failed = [f"{o.check}: {o.detail}" for o in outcomes if o.status == "failed"]
    assert failed == [], f"{check.component} fails:\n" + "\n".join(failed)
    assert any(o.check == "conformance" and o.status == "passed" for o in outcomes) or \
        check.id.endswith("-parameters")


def test_every_installed_plugin_loads() -> None:
    """A built-in plugin that fails to import, validate or register is a bug."""
    assert [str(f) for f in REGISTRY.failures] == []
