"""Shared fixtures: a 2-worker local Dask cluster, a hand-made population with the paper's DE
formulas for the operator and HMODE tests, a small scene with light refinement settings, and that
scene planned once per refinement mode for every test that reads such a run (slow lane)."""
from contextlib import contextmanager
import inspect
import os
from pathlib import Path

import numpy as np
import pytest

# The refinement compiles its NLP's derivatives to C, once per NLP and machine (refine/native.py): a
# few seconds each, which the suite's many small NLPs would spend again on every fresh machine.  The
# suite evaluates them with CasADi instead (the same values: tests/refine/test_nlp.py), but for the
# tests of the compiled path, which turn it on.
os.environ.setdefault("WMR_PYMOO_COMPILE", "0")
# pytest-xdist runs a process per core: one BLAS thread each, where OpenBLAS would start one per core in
# every process (measured: two planning tests side by side took 5-8 % less CPU); child processes inherit it
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


#: The cluster of ``client`` while it is open: (the context manager of ``open_client``, its client).
_CLUSTER = {}


@pytest.fixture
def client(request):
    """A ``distributed.Client`` on a LocalCluster of 2 single-threaded workers, shared by the test files
    that read this fixture when they run one after the other (tests/experiments/test_executor.py, then
    tests/problems/test_distributed.py, in the ``dask`` group): one cluster for both instead of one per
    file (a cluster's start, its worker processes and its close cost about 4.5 s of CPU and 5 s).  It
    is closed after the last test of such a run of files (``pytest_runtest_teardown``), before any
    other test, so no two clusters run at once."""
    pytest.importorskip("distributed")
    if "client" not in _CLUSTER:
        from wmr_pymoo.experiments.executor import open_client

        opened = open_client(workers=2)
        _CLUSTER["client"] = (opened, opened.__enter__())
    return _CLUSTER["client"][1]


def _reads_client(item) -> bool:
    return "client" in getattr(item, "fixturenames", ())


def _close_cluster() -> None:
    if "client" in _CLUSTER:
        opened, _ = _CLUSTER.pop("client")
        opened.__exit__(None, None, None)


def pytest_runtest_teardown(item, nextitem):
    """Close ``client``'s cluster when the next test is not in a file that reads it (or there is none)."""
    if nextitem is None or nextitem.path not in _client_files(item.session):
        _close_cluster()


def pytest_sessionfinish(session, exitstatus):
    """And at the end of a session that stopped early (Ctrl-C, ``-x``) with the cluster open."""
    _close_cluster()


def _client_files(session) -> set:
    """The files of this session's tests that read ``client`` (computed once per session)."""
    files = getattr(session, "_wmr_client_files", None)
    if files is None:
        files = session._wmr_client_files = {i.path for i in session.items if _reads_client(i)}
    return files


@pytest.fixture(scope="module")
def compiled(tmp_path_factory):
    """The refinement as a user runs it (compiled derivatives) in a cache of the module's own: for
    planning tests whose NLP solves cost more than the compile (the tracked obstacles, the headings)."""
    with _compiling(tmp_path_factory.mktemp("cache")):
        yield


@pytest.fixture
def hand_population():
    """12 individuals, 4 variables in [0, 1]; bi-objective values with a known first
    front {0, 3, 7} (points on f1 + f2 = 1, everything else strictly behind)."""
    rng = np.random.default_rng(12345)
    X = rng.random((12, 4))
    F = np.column_stack([np.linspace(0, 1, 12), np.linspace(1, 0, 12) + 0.5])
    F[0] = [0.0, 1.0]
    F[3] = [0.4, 0.6]
    F[7] = [0.9, 0.1]
    CV = np.zeros(12)
    return X, F, CV


def _paper_mutant(variant, X, s, K, F):
    """The paper's node formulas, written out independently of the implementation."""
    i, r1, r2, r3, r4, r5, b1, b2 = s
    if variant == "rand/1":
        return X[r1] + F * (X[r2] - X[r3])
    if variant == "rand/2":
        return X[r1] + K * (X[r2] - X[r3]) + F * (X[r4] - X[r5])
    if variant == "current-to-best/1":
        return X[i] + K * (X[b1] - X[r1]) + F * (X[r2] - X[r3])
    if variant == "rand-to-best/1":
        return X[r1] + K * (X[b1] - X[i]) + F * (X[r2] - X[r3])
    if variant == "tsde":
        return X[r1] + K * (X[b1] - X[r2]) + F * (X[b2] - X[r3])
    raise AssertionError(variant)


@pytest.fixture
def expected_mutant():
    """``expected_mutant(variant, X, s, K, F)``: the paper's node formula of one mutant (Appendix,
    step 4c) for the source indices ``s = (i, r1, ..., r5, best1, best2)``."""
    return _paper_mutant


@pytest.fixture(scope="session")
def block_scene():
    """A box straddling the start-goal line and a disc beside it: the path must bend, so turning
    (torque) and clearance both matter; 2 m from start to goal."""
    from wmr_pymoo.model.robot import Limits, RobotParams
    from wmr_pymoo.world.geometry import CircleObstacle, PolygonObstacle, rectangle_vertices
    from wmr_pymoo.world.scene import Scene

    obstacles = (PolygonObstacle("box", rectangle_vertices([1.0, 0.05], [0.3, 0.4])),
                 CircleObstacle("disc", np.array([1.3, 0.6]), 0.15))
    return Scene(name="block", robot=RobotParams(), limits=Limits(v_max=0.3, a_max=0.2, j_max=0.5),
                 workspace=(-0.5, 2.5, -1.0, 1.5), start=np.array([0.0, 0.0]), goal=np.array([2.0, 0.0]),
                 obstacles=obstacles, duration_bounds=(1.0, 20.0),
                 sampling="corridor", between_samples="margin",  # the search these tests were set on
                 workspace_edge="open")  # so is this: the box bounds the search (as the paper's), no room


@pytest.fixture(scope="session")
def small_refine():
    """Refinement settings light enough for tests (8 spans, 9 samples each, one start, 3 sweep times)."""
    from wmr_pymoo.refine import RefineOptions
    return RefineOptions(factor=2, m=9, starts=1, points=3)


class CountingStop:
    """A refinement stop hook (``RefineOptions.stop``, asked before each solve) that never stops;
    ``calls`` counts the questions."""

    def __init__(self):
        self.calls = 0

    def __call__(self):
        self.calls += 1
        return False


@pytest.fixture(scope="session")
def _block_cache(tmp_path_factory):
    return tmp_path_factory.mktemp("block-cache")


@pytest.fixture
def block_compiled(_block_cache):
    """Compiled derivatives, in the session's cache of the block scene's full NLP, for a test that plans
    ``block_scene`` with ``refine="full"`` again and compares with ``block_plans["full"]`` (the same
    derivatives, so the same solves; the library compiled once for all of them)."""
    with _compiling(_block_cache):
        yield


@contextmanager
def _compiling(cache):
    """Compiled derivatives (``WMR_PYMOO_COMPILE`` unset), their libraries in the folder ``cache``."""
    with pytest.MonkeyPatch.context() as mp:
        mp.delenv("WMR_PYMOO_COMPILE", raising=False)
        mp.setenv("WMR_PYMOO_CACHE", str(cache))
        yield


@pytest.fixture(scope="session")
def _block_runs(block_scene, small_refine, _block_cache):
    from dataclasses import replace

    from wmr_pymoo.planner import plan

    never, first = CountingStop(), []
    runs = {mode: plan(block_scene, pop_size=30, n_gen=15, seed=3, refine=mode, refine_options=small_refine)
            for mode in ("none", "retime")}
    with _compiling(_block_cache):
        runs["full"] = plan(block_scene, pop_size=30, n_gen=15, seed=3, refine="full",
                            refine_options=replace(small_refine, stop=never),
                            progress=lambda line: first.append(never.calls) if "refine: fastest" in line else None)
    return runs, (first[0] if first else None)


@pytest.fixture(scope="session")
def block_plans(_block_runs):
    """``{mode: plan(block_scene, pop_size=30, n_gen=15, seed=3, refine=mode, refine_options=small_refine)}``
    for the modes none, retime and full, planned once per session (the tests of the refinement, its
    stop hook and the robot formats read the same runs).  The full run's stop hook never stops; it only
    counts its questions (``block_first_point_solves``).  The full run evaluates compiled derivatives
    (its library in a cache of the session's, which ``block_compiled`` lends the tests that plan it
    again): with the three full refinements of the block scene in a session (this one, the stopped one
    of tests/refine/test_stop.py and the reproduced one of tests/refine/test_sweep.py) the compile costs
    less than CasADi's evaluation (measured: 3.6 s of CPU for the first, 1.7 s for the next, against
    5.4 and 4.6 s); the retime run keeps CasADi's (1.2 s, where compiling its NLP took longer)."""
    return _block_runs[0]


@pytest.fixture(scope="session")
def block_first_point_solves(_block_runs):
    """How many solves the full run of ``block_plans`` had asked its stop hook for when it reported its
    first refined point (the "refine: fastest" progress line); None if it reported none."""
    return _block_runs[1]


#: Fixtures that plan (a search, and often a refinement): a test that reads one is in the slow lane.
PLANNING_FIXTURES = frozenset({"_block_runs", "block_plans", "block_first_point_solves", "run_dir", "moving_run"})


def pytest_collection_modifyitems(config, items):
    """The fast lane has no planning run: a test that reads a planning fixture and is not marked
    ``slow`` is a collection error naming it, so a new test cannot slip a run into the fast lane."""
    stray = [item.nodeid for item in items
             if PLANNING_FIXTURES & set(getattr(item, "fixturenames", ())) and item.get_closest_marker("slow") is None]
    if stray:
        raise pytest.UsageError(f"tests reading a planning fixture ({', '.join(sorted(PLANNING_FIXTURES))}) "
                                f"must be marked slow: {', '.join(stray)}")
    for item in items:
        if item.get_closest_marker("xdist_group") is None and (group := xdist_group(item)) is not None:
            item.add_marker(pytest.mark.xdist_group(group))


TESTS = Path(__file__).resolve().parent


def xdist_group(item) -> str | None:
    """The group of a test for pytest-xdist's ``--dist loadgroup`` (pyproject's addopts), which sends a
    group's tests to one worker: tests that share a fixture of ours scoped wider than a test would
    otherwise build it once per worker.  A planning fixture (``PLANNING_FIXTURES``) groups its readers
    across files by where it is defined (``block_plans`` is read by the sweep, stop and format tests);
    a module-scoped one groups its file; a test with neither has no group and goes to whichever worker
    is free.  A module may name its group itself (``pytestmark = pytest.mark.xdist_group("dask")``:
    the modules that start Dask clusters run on one worker, one cluster at a time)."""
    info = getattr(item, "_fixtureinfo", None)
    if info is None:
        return None
    planning, module = [], False
    for name, defs in info.name2fixturedefs.items():
        fixture = defs[-1]
        try:
            source = Path(inspect.getsourcefile(fixture.func)).resolve()
        except TypeError:  # a fixture without a source file
            continue
        if not source.is_relative_to(TESTS):
            continue
        if name in PLANNING_FIXTURES:
            planning.append(f"{source.relative_to(TESTS)}::{name}")
        module |= fixture.scope == "module"
    if planning:
        return "planning:" + min(planning)
    return item.nodeid.split("::")[0] if module else None
