"""famsec's pytest plugin (the ``pytest11`` entry point ``famsec``).

pytest loads it in every run of an environment where famsec is installed, so loading it
costs nothing: this module imports neither famsec_core (numpy, and a project's
conftest.py may set thread variables before numpy loads) nor hypothesis, loads no
registry and changes no hypothesis profile. Everything happens only when asked:

- ``--famsec-profile NAME`` loads the kit's hypothesis profile ``famsec-ci``
  (derandomised, 200 examples) or ``famsec-dev`` (30); hypothesis's own
  ``--hypothesis-profile famsec-ci`` works too;
- the ``famsec_registry`` fixture is the registry of installed plugins;
- ``--famsec-conformance`` adds one test per installed component (per solver and task
  pair for solvers) running the kit's conformance checker and contract property suites
  (:mod:`famsec_core.testing.installed`); ``--famsec-plugin NAME`` keeps one plugin's.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

__all__ = ["PROFILES", "ConformanceItem", "famsec_registry"]

#: The kit's hypothesis profiles (famsec_core.testing.profiles), by name.
PROFILES = ("famsec-ci", "famsec-dev")


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("famsec", "famsec (the plugin author's testing kit)")
    group.addoption("--famsec-profile", choices=PROFILES, default=None,
                    help="load the famsec hypothesis profile NAME (famsec-ci: "
                    "derandomised, 200 examples; famsec-dev: 30 examples)")
    group.addoption("--famsec-conformance", action="store_true", default=False,
                    help="also run the conformance checkers and contract property suites "
                    "over every installed famsec component")
    group.addoption("--famsec-plugin", default=None, metavar="NAME",
                    help="with --famsec-conformance: only the components of plugin NAME")


def _wanted_profile(config: pytest.Config) -> tuple[str | None, bool]:
    """(profile to register, whether we load it ourselves)."""
    ours = config.getoption("famsec_profile")
    if ours:
        return ours, True
    try:
        theirs = config.getoption("hypothesis_profile")
    except ValueError:  # hypothesis's plugin is not active
        return None, False
    return (theirs, False) if theirs in PROFILES else (None, False)


@pytest.hookimpl(tryfirst=True)
def pytest_configure(config: pytest.Config) -> None:
    # tryfirst: registered before hypothesis's plugin loads --hypothesis-profile.
    profile, load = _wanted_profile(config)
    if profile is None:
        return
    from famsec_core.testing import profiles

    profiles.register_profiles()
    if load:
        profiles.load_profile(profile)


def pytest_report_header(config: pytest.Config) -> str | None:
    profile, _ = _wanted_profile(config)
    return f"famsec: hypothesis profile {profile}" if profile else None


@pytest.fixture(scope="session")
def famsec_registry() -> Any:
    """The registry of the installed famsec plugins (``famsec_core.get_registry()``)."""
    from famsec_core import get_registry

    return get_registry()


@pytest.fixture(scope="session")
def famsec_browser() -> str:
    """The path of a headless Chromium for tests that look at a page
    (``famsec_core.reports.browser.render``). Without one the test is skipped with a
    one-line reason, except where the ``CI`` environment variable is set: there a missing
    browser fails the test (install Debian's ``chromium`` package)."""
    from famsec_core.reports.browser import find_browser
    from famsec_core.testing.profiles import in_ci

    path = find_browser()
    if path is None:
        if in_ci():
            pytest.fail("no Chromium on this CI machine: install Debian's chromium package")
        pytest.skip("no Chromium here (apt-get install chromium) to render the page")
    return path


class ConformanceFailure(Exception):
    """The failed checks of one conformance item."""


class ConformanceItem(pytest.Item):
    """One installed component's (or solver-task pair's) checks."""

    def __init__(self, *, check: Any, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.check = check
        self.outcomes: list[Any] = []

    def runtest(self) -> None:
        self.outcomes = self.check.run()
        failed = [o for o in self.outcomes if o.status == "failed"]
        if failed:
            raise ConformanceFailure(failed)

    def repr_failure(self, excinfo: pytest.ExceptionInfo[BaseException],
                     style: Any = None) -> str:
        if not isinstance(excinfo.value, ConformanceFailure):
            return str(super().repr_failure(excinfo, style))
        lines = [f"{self.check.component} (plugin {self.check.plugin!r}):"]
        for o in excinfo.value.args[0]:
            lines.append(f"  FAILED {o.check}")
            lines += [f"      {line}" for line in o.detail.splitlines()]
        return "\n".join(lines)

    def reportinfo(self) -> tuple[Path, None, str]:
        return self.path, None, f"famsec conformance: {self.check.component}"


class ConformanceCollector(pytest.Collector):
    """The parent of the conformance items (one node, ``famsec-conformance``)."""

    def collect(self) -> Iterator[pytest.Item]:  # pragma: no cover - built directly
        return iter(())


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(session: pytest.Session, config: pytest.Config,
                                  items: list[pytest.Item]) -> None:
    # tryfirst: -k and -m then select among these items too.
    if not config.getoption("famsec_conformance"):
        return
    from famsec_core.testing.installed import installed_checks

    parent = ConformanceCollector.from_parent(session, name="famsec-conformance",
                                              nodeid="famsec-conformance")
    items.extend(ConformanceItem.from_parent(parent, name=check.id, check=check)
                 for check in installed_checks(plugin=config.getoption("famsec_plugin")))
