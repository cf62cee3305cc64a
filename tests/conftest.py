"""Fixtures of the tests in tests/: one dask cluster for the whole session, and the built
documentation site."""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def dask_client() -> Iterator[Any]:
    """A client of a real LocalCluster: 2 worker processes of one thread, no dashboard;
    shut down at the end of the session (these tests run last: see the root conftest)."""
    distributed = pytest.importorskip("distributed", reason="needs famsec[dask]")
    from famsec_core.scheduler import local_cluster

    cluster = local_cluster(2)
    client = distributed.Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()


@pytest.fixture(scope="session")
def docs_site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The documentation site, built strictly: the one ``python3 dev.py test`` has just
    built (``$FAMSEC_DOCS_SITE``), else built here with ``mkdocs build --strict``."""
    given = os.environ.get("FAMSEC_DOCS_SITE")
    if given and (Path(given) / "index.html").is_file():
        return Path(given)
    from famsec_core.extras import has_extra

    if not has_extra("docs"):
        pytest.skip("the docs extra is not installed (pip install -e '.[docs]')")
    site = tmp_path_factory.mktemp("site")
    done = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict",
                           "--site-dir", str(site)], cwd=ROOT, capture_output=True, text=True,
                          env={**os.environ, "NO_MKDOCS_2_WARNING": "1"}, check=False)
    assert done.returncode == 0, f"mkdocs build --strict failed:\n{done.stderr[-4000:]}"
    return site
