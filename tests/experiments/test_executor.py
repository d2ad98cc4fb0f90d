"""The executor: tasks in this process or on Dask (a local cluster or a running scheduler)."""
import pytest

pytest.importorskip("distributed")

from wmr_pymoo.experiments.executor import open_client, run_tasks, run_unordered  # noqa: E402
from wmr_pymoo.problems.distributed import n_workers  # noqa: E402

# Dask clusters (LocalCluster worker processes): one such module at a time, on one xdist worker
pytestmark = pytest.mark.xdist_group("dask")


def _maybe_fail(x):
    if x == 2:
        raise RuntimeError("boom")
    return x * x


def test_run_unordered_reports_errors_per_task(client):
    got = {item: (res, err) for item, res, err in run_unordered(client, _maybe_fail, [1, 2, 3])}
    assert got[1] == (1, None) and got[3] == (9, None)
    assert got[2][0] is None and "boom" in repr(got[2][1])


def test_connect_to_existing_scheduler(client):
    """--scheduler ADDRESS: a second client on the running cluster's scheduler sees its workers."""
    with open_client(scheduler=client.scheduler.address) as other:
        assert n_workers(other) == 2
        assert other.submit(_maybe_fail, 4).result() == 16


def test_benchmark_grid_on_existing_scheduler(client, tmp_path):
    from wmr_pymoo.experiments.benchmark.command import run_benchmark

    counts = run_benchmark(problems="zdt1", algorithms="hmode,nsga2", seeds=1, budget=200,
                           scheduler=client.scheduler.address, out=tmp_path, report=False, progress=False)
    assert counts["ran"] == 2 and len(list((tmp_path / "runs").rglob("seed001.json"))) == 2


def test_run_tasks_in_this_process_keeps_the_order_and_reports_errors():
    got = list(run_tasks(_maybe_fail, [3, 2, 1], workers=0))
    assert [g[0] for g in got] == [3, 2, 1]
    assert got[0][1:] == (9, None) and got[2][1:] == (1, None)
    assert got[1][1] is None and "boom" in repr(got[1][2])
    assert list(run_tasks(_maybe_fail, [], workers=1)) == []  # no tasks: no cluster started


def test_run_tasks_on_a_running_scheduler(client):
    got = {item: res for item, res, err in run_tasks(_maybe_fail, [1, 3, 4], scheduler=client.scheduler.address)}
    assert got == {1: 1, 3: 9, 4: 16}
