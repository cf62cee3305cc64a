"""The built documentation site, looked at in headless Chromium: the home page and a reference
page load with their figure and navigation, and ask for nothing outside the site."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any
from urllib.parse import unquote

import pytest

from famsec_core.reports.browser import Rendering, render

#: The fill of the factor boxes in docs/images/pipeline.svg, in no other part of the page.
FIGURE_RGB = (0xE4, 0x57, 0x2E)


def _look(page: Path, tmp_path: Path, browser: str) -> tuple[Rendering, list[str]]:
    """Render ``page``; return what the browser made of it and what it asked the network
    for (file:// loads do not go through the network)."""
    log = tmp_path / "net.json"
    shown = render(page, tmp_path / "page.png", browser=browser, net_log=log)
    return shown, page_requests(json.loads(log.read_text(encoding="utf-8")))


def page_requests(net_log: dict[str, Any]) -> list[str]:
    """The URLs a page opened from file:// asked the network for, from Chromium's net log
    (the browser's own requests, for the time or updates, belong to no page: left out)."""
    start = net_log["constants"]["logEventTypes"]["URL_REQUEST_START_JOB"]
    return sorted(e["params"]["url"] for e in net_log["events"]
                  if e["type"] == start and "file://" in e["params"].get(
                      "network_isolation_key", ""))


def _assert_navigation(dom: str, page: Path) -> None:
    """Material's script ran, and the nav has every section, each link to a page that exists."""
    assert re.search(r'<html[^>]*class="[^"]*\bjs\b', dom), "Material's script did not run"
    nav = dom.split('class="md-nav md-nav--primary"', 1)
    assert len(nav) == 2, "the page has no primary navigation"
    for section in ("Getting started", "Concepts", "How-to guides", "Reference"):
        assert f">{section}<" in nav[1] or f"{section}\n" in nav[1], f"the nav lacks {section}"
    links = re.findall(r'class="md-nav__link[^"]*"[^>]*href="([^"#]+)"', dom) \
        + re.findall(r'href="([^"#:]+\.html)[^"]*"\s+class="md-nav__link', dom)
    assert len(links) > 20, f"only {len(links)} links in the navigation"
    for href in links:
        assert (page.parent / unquote(href)).resolve().is_file(), f"nav link {href} is broken"


def _pixels(screenshot: Path) -> set[tuple[int, int, int]]:
    image = pytest.importorskip("PIL.Image")
    with image.open(screenshot) as png:
        data = png.convert("RGB").tobytes()
    return {(data[i], data[i + 1], data[i + 2]) for i in range(0, len(data), 3)}


def test_the_home_page_loads_with_its_figure_and_navigation(
        docs_site: Path, famsec_browser: str, tmp_path: Path) -> None:
    page = docs_site / "index.html"
    shown, urls = _look(page, tmp_path, famsec_browser)
    assert "<h1" in shown.dom and "Where to go from here" in shown.dom
    assert 'src="images/pipeline.svg"' in shown.dom
    assert FIGURE_RGB in _pixels(shown.screenshot), "the figure is not drawn"
    _assert_navigation(shown.dom, page)
    assert urls == [], f"the page asked for something outside the site: {urls}"


def test_a_reference_page_loads_with_its_parameter_table_and_navigation(
        docs_site: Path, famsec_browser: str, tmp_path: Path) -> None:
    page = docs_site / "reference" / "components" / "tasks.html"
    shown, urls = _look(page, tmp_path, famsec_browser)
    assert 'id="task-vip-escort"' in shown.dom
    assert "<code>p_trans</code>" in shown.dom and "md-typeset__table" in shown.dom
    assert re.search(r'href="[^"]*famsec_vip_escort[^"]*"', shown.dom), "no link to the class"
    _assert_navigation(shown.dom, page)
    assert urls == [], f"the page asked for something outside the site: {urls}"
    assert len(_pixels(shown.screenshot)) > 10, "the page is blank"


def test_an_api_page_renders_signatures_and_cross_references(
        docs_site: Path, famsec_browser: str, tmp_path: Path) -> None:
    page = docs_site / "reference" / "core" / "params.html"
    shown, urls = _look(page, tmp_path, famsec_browser)
    assert 'id="famsec_core.params.ParamSpec"' in shown.dom
    assert 'id="famsec_core.params.ParamSpec.markdown"' in shown.dom
    assert ":class:" not in shown.dom, "a Sphinx role was left unrendered"
    assert re.search(r'<a[^>]+href="[^"]*#famsec_core\.params\.Param"', shown.dom), \
        "the docstrings' cross-references are not links"
    _assert_navigation(shown.dom, page)
    assert urls == [], f"the page asked for something outside the site: {urls}"


def test_the_request_check_sees_a_page_that_asks_outside(famsec_browser: str,
                                                         tmp_path: Path) -> None:
    page = tmp_path / "outside.html"
    page.write_text('<html><body><img src="https://example.invalid/x.png">'
                    '<script src="https://cdn.example.invalid/a.js"></script></body></html>',
                    encoding="utf-8")
    _, urls = _look(page, tmp_path, famsec_browser)
    assert urls == ["https://cdn.example.invalid/a.js", "https://example.invalid/x.png"]
