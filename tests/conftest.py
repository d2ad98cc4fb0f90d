"""Shared fixtures: a 2-worker local Dask cluster for the modules that need one."""
import pytest


@pytest.fixture(scope="module")
def client():
    """A ``distributed.Client`` on a new LocalCluster of 2 single-threaded workers (per test module)."""
    pytest.importorskip("distributed")
    from wmr_pymoo.experiments.executor import open_client

    with open_client(workers=2) as c:
        yield c
