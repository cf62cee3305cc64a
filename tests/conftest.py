"""Fixtures of the core's tests: one dask cluster for the whole session."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest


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
