"""Looking at a report as a person would: a headless Chromium renders it to a screenshot and
its DOM, so tests can check that a page and its figures load.

The browser is Debian's ``chromium`` package (``apt-get install chromium``); browsers that
other tools download cannot be fetched on famsec's CI machines.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import attrs

__all__ = ["BROWSER_NAMES", "find_browser", "Rendering", "render"]

#: Executable names tried, in order.
BROWSER_NAMES = ("chromium", "chromium-browser", "google-chrome")

# No background traffic: the machines have no network but the package registries. Chromium
# still asks Google for the time, updates and accounts; no host name resolves, so nothing
# (not even a DNS query) leaves the machine, whatever the browser or a page asks for.
_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
          "--disable-background-networking", "--disable-component-update", "--disable-sync",
          "--hide-scrollbars", "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE localhost")


def find_browser() -> str | None:
    """The path of a headless-capable Chromium, or None."""
    for name in BROWSER_NAMES:
        path = shutil.which(name)
        if path:
            return path
    return None


@attrs.frozen
class Rendering:
    """What the browser made of a page: its DOM after load and a screenshot."""

    dom: str
    screenshot: Path


def render(page: Path, screenshot: Path, *, width: int = 1280, height: int = 2000,
           browser: str | None = None, timeout: float = 120.0,
           net_log: Path | None = None) -> Rendering:
    """Load ``page`` in headless Chromium; write ``screenshot``; return it and the DOM.

    With ``net_log``, Chromium writes there (as JSON) every request the page made while
    it loaded, so a test can check that it asked for nothing outside the site."""
    exe = browser or find_browser()
    if exe is None:
        raise FileNotFoundError("no Chromium found (apt-get install chromium)")
    url = page.resolve().as_uri()
    with tempfile.TemporaryDirectory(prefix="famsec-browser-") as profile:
        common = [exe, *_FLAGS, f"--user-data-dir={profile}", f"--window-size={width},{height}"]
        env = {**os.environ, "HOME": profile}
        logging = [f"--log-net-log={net_log}"] if net_log is not None else []
        dom = subprocess.run([*common, *logging, "--dump-dom", url], capture_output=True,
                             text=True, timeout=timeout, check=True, env=env).stdout
        subprocess.run([*common, f"--screenshot={screenshot}", url], capture_output=True,
                       timeout=timeout, check=True, env=env)
    return Rendering(dom, screenshot)
