"""DaskProblem: chunked population evaluation on a 2-worker LocalCluster equals serial."""
import pickle

import numpy as np
import pytest

pytest.importorskip("distributed")

from pymoo.optimize import minimize  # noqa: E402
from pymoo.problems import get_problem  # noqa: E402

from wmr_pymoo.problems.distributed import DaskProblem, chunk_bounds, n_workers  # noqa: E402
from wmr_pymoo.problems.wmr import WMRProblem  # noqa: E402

# Dask clusters (LocalCluster worker processes): one such module at a time, on one xdist worker
pytestmark = pytest.mark.xdist_group("dask")


def test_chunk_bounds():
    assert chunk_bounds(10, 3) == [(0, 4), (4, 7), (7, 10)]
    assert chunk_bounds(2, 5) == [(0, 1), (1, 2)]
    assert chunk_bounds(0, 3) == []
    b = chunk_bounds(101, 4)
    assert b[0][0] == 0 and b[-1][1] == 101 and all(x[1] == y[0] for x, y in zip(b, b[1:]))
    with pytest.raises(ValueError, match="n_chunks"):
        chunk_bounds(5, 0)


def test_two_workers(client):
    assert n_workers(client) == 2


@pytest.mark.slow  # a Dask cluster evaluating populations
@pytest.mark.parametrize("n_chunks", [None, 3, 7])
def test_wmr_chunks_identical_to_serial(client, n_chunks):
    p = WMRProblem("app3")
    X = np.random.default_rng(3).uniform(p.xl, p.xu, (100, p.n_var))
    F, G = p.evaluate(X, return_values_of=["F", "G"])
    dp = DaskProblem(p, client, n_chunks=n_chunks)
    F2, G2 = dp.evaluate(X, return_values_of=["F", "G"])
    assert dp.n_tasks == (2 if n_chunks is None else n_chunks)
    assert np.array_equal(F, F2) and np.array_equal(G, G2)


def test_pymoo_problem_and_small_population(client):
    p = get_problem("bnh")
    X = np.random.default_rng(0).uniform(p.xl, p.xu, (37, 2))
    F, G = p.evaluate(X, return_values_of=["F", "G"])
    dp = DaskProblem(p, client, n_chunks=4)
    F2, G2 = dp.evaluate(X, return_values_of=["F", "G"])
    assert np.array_equal(F, F2) and np.array_equal(G, G2)
    n = dp.n_tasks
    dp.evaluate(X[:5])  # below min_chunk rows: evaluated in this process
    assert dp.n_tasks == n


def test_minimize_identical_to_serial(client):
    from wmr_pymoo.algorithms import HMODE

    p = WMRProblem("app1")
    a = minimize(p, HMODE(pop_size=20), ("n_gen", 3), seed=5)
    b = minimize(DaskProblem(p, client), HMODE(pop_size=20), ("n_gen", 3), seed=5)
    assert np.array_equal(a.pop.get("F"), b.pop.get("F")) and np.array_equal(a.pop.get("G"), b.pop.get("G"))


def test_pickle_drops_client(client):
    p = WMRProblem("app5")
    dp = DaskProblem(p, client)
    X = np.random.default_rng(1).uniform(p.xl, p.xu, (16, p.n_var))
    F = dp.evaluate(X, return_values_of=["F"])
    q = pickle.loads(pickle.dumps(dp))
    assert q.client is None
    assert np.array_equal(q.evaluate(X, return_values_of=["F"]), F)


def test_rejects_elementwise_and_bad_chunks(client):
    from pymoo.core.problem import ElementwiseProblem

    class E(ElementwiseProblem):
        def __init__(self):
            super().__init__(n_var=1, n_obj=1, xl=0, xu=1)

        def _evaluate(self, x, out, *a, **k):
            out["F"] = x

    with pytest.raises(ValueError, match="vectorized"):
        DaskProblem(E(), client)
    with pytest.raises(ValueError, match="n_chunks"):
        DaskProblem(get_problem("zdt1"), client, n_chunks=0)


def test_reads_through_to_the_wrapped_problem(client):
    # a ProblemWrapper like TimedProblem: CorridorSampling can read scene and model through it
    p = WMRProblem("app5")
    dp = DaskProblem(p, client)
    assert dp.scene is p.scene and dp.model is p.model and dp.constraint_names == p.constraint_names
