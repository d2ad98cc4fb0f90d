"""How the suite is split: the fast lane holds no planning run, and pytest-xdist's groups
(tests/conftest.py's ``xdist_group``) keep each shared planning fixture to one worker and the Dask
clusters to one at a time.  Read from this session's collected tests (``request.session.items``:
every worker collects them all)."""
from pathlib import Path

import pytest


@pytest.fixture(scope="module")
def suite(request):
    """tests/conftest.py as the plugin pytest loaded (a plain ``import conftest`` may find another)."""
    path = Path(__file__).resolve().parent / "conftest.py"
    return next(p for p in request.config.pluginmanager.get_plugins()
                if Path(getattr(p, "__file__", "") or "").resolve() == path)


@pytest.fixture(scope="module")
def module_value():
    return 2.0


def group_of(item):
    marks = [m.args[0] if m.args else m.kwargs.get("name") for m in item.iter_markers("xdist_group")]
    return "_".join(sorted(marks)) if marks else None


def test_a_module_fixture_groups_its_file_and_a_plain_test_has_no_group(request, suite, module_value):
    here = request.node.nodeid.split("::")[0]
    assert suite.xdist_group(request.node) == here == group_of(request.node)
    plain = [i for i in request.session.items if i.nodeid.endswith("::test_a_plain_test")]
    assert len(plain) == 1 and suite.xdist_group(plain[0]) is None and group_of(plain[0]) is None


def test_a_plain_test():
    assert group_of.__name__ == "group_of"


def test_each_planning_fixture_is_read_on_one_worker(request, suite):
    """Every reader of one planning fixture is in one group, whatever its file, and is in the slow lane."""
    items = request.session.items
    for name in suite.PLANNING_FIXTURES:  # two fixtures may share a name (run_dir: test_cli's, output's)
        by_definition = {}
        for i in items:
            if name in getattr(i, "fixturenames", ()):
                fixture = i._fixtureinfo.name2fixturedefs[name][-1]
                by_definition.setdefault(id(fixture.func), []).append(i)
        for readers in by_definition.values():
            assert len({group_of(i) for i in readers}) == 1, name
            assert all(i.get_closest_marker("slow") for i in readers), name
    blocks = [i for i in items if "block_plans" in getattr(i, "fixturenames", ())]
    if len({i.nodeid.split("::")[0] for i in blocks}) > 1:  # the whole suite collected: several files read it
        assert group_of(blocks[0]) == "planning:conftest.py::_block_runs"


def test_tests_that_start_dask_clusters_share_one_group(request):
    clusters = [i for i in request.session.items if "client" in getattr(i, "fixturenames", ())]
    assert all(group_of(i) == "dask" for i in clusters)
