"""One site, many plans (issue 32 item 3): the queries file, the scenes of other endpoints made from a
file read once (equal to the scene of a file written with those endpoints), the route graph kept per
map, and ``wmr-plan queries``."""
import json

import numpy as np
import pytest

from wmr_pymoo.cli import main
from wmr_pymoo.queries import MapPlanner, Query, QueryError, read_queries
from wmr_pymoo.world import routes
from wmr_pymoo.world.scenario import ScenarioError, load_scenario

SITE = """name = "two rooms"
length_unit = "cm"
start = [50.0, 50.0]
goal = [350.0, 50.0]

[robot]
preset = "paper"
radius = 0.15  # [robot] is SI

[limits]
v_max = 0.3
a_max = 0.2
j_max = 0.5

[workspace]
x = [0.0, 400.0]
y = [0.0, 300.0]

[[obstacles]]
name = "wall"
kind = "polygon"
vertices = [[190.0, -10.0], [210.0, -10.0], [210.0, 200.0], [190.0, 200.0]]

[[obstacles]]
name = "post"
kind = "circle"
center = [100.0, 220.0]
radius = 20.0
"""


@pytest.fixture
def site(tmp_path):
    path = tmp_path / "site.toml"
    path.write_text(SITE)
    return path


def write_queries(tmp_path, text, name="q.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_queries_file_names_units_and_headings(tmp_path):
    path = write_queries(tmp_path, "start_x,start_y,goal_x,goal_y,goal_heading,name\n"
                                   "50,50,350,50,,\n"
                                   "50,50,350,250,90,to the corner\n\n")
    qs = read_queries(path)
    assert qs == [Query("q001", (50.0, 50.0), (350.0, 50.0), None, None),
                  Query("to_the_corner", (50.0, 50.0), (350.0, 250.0), None, 90.0)]


@pytest.mark.parametrize("text, message", [
    ("", "no header row"),
    ("start_x,start_y,goal_x\n1,2,3\n", "row 1: missing column 'goal_y'"),
    ("start_x,start_y,goal_x,goal_y,speed\n1,2,3,4,5\n", "row 1: unknown column 'speed'"),
    ("start_x,start_y,goal_x,goal_y\n", "no queries"),
    ("start_x,start_y,goal_x,goal_y\n1,2,3,4\n1,2,x,4\n", "row 3, column goal_x: expected a number (got 'x')"),
    ("start_x,start_y,goal_x,goal_y\n1,2,3,nan\n", "row 2, column goal_y: expected a finite number (got 'nan')"),
    ("start_x,start_y,goal_x,goal_y\n1,2,3\n", "row 2: 3 cells, the header has 4"),
    ("name,start_x,start_y,goal_x,goal_y\na b,1,2,3,4\na_b,1,2,3,5\n",
     "row 3, column name: 'a_b' names the same run folder as row 2 ('a_b')"),
])
def test_a_bad_queries_file_is_one_line_naming_the_row_and_column(tmp_path, text, message):
    path = write_queries(tmp_path, text)
    with pytest.raises(QueryError) as exc:
        read_queries(path)
    assert str(exc.value).startswith(f"{path}: ") and message in str(exc.value) and "\n" not in str(exc.value)


def test_a_scene_of_other_endpoints_equals_that_of_a_file_written_with_them(site, tmp_path):
    """Made from the file read once, the query's scene is the one load_scenario makes of the same file
    with the query's start, goal and heading written into it: the same checks, segments and
    duration bounds (derived again from the new endpoints), and the same obstacles, not read again."""
    planner = MapPlanner(site)
    assert planner.scene.to_json() == load_scenario(site).to_json()
    scene = planner.scene_for(Query("q", (50.0, 250.0), (350.0, 40.0), None, -1.2))
    other = tmp_path / "other.toml"
    other.write_text(SITE.replace("start = [50.0, 50.0]", "start = [50.0, 250.0]")
                     .replace("goal = [350.0, 50.0]", "goal = [350.0, 40.0]\ngoal_heading = -1.2"))
    expected = load_scenario(other).to_json()
    got = scene.to_json()
    for key in ("source",):
        expected.pop(key, None), got.pop(key, None)
    assert got == expected
    assert scene.duration_bounds != planner.scene.duration_bounds  # they follow from the endpoints
    assert scene.obstacles is planner.scene.obstacles  # loaded once, the same tuple


@pytest.mark.parametrize("query, message", [
    (Query("far", (50.0, 50.0), (900.0, 50.0)), "(query 'far'): goal: lies outside the workspace (got [900.0, 50.0])"),
    (Query("inwall", (200.0, 100.0), (350.0, 50.0)), "(query 'inwall'): start: robot footprint (radius 0.15 m) overlaps obstacle 'wall'"),
    (Query("turn", (50.0, 50.0), (350.0, 50.0), 7.0), "(query 'turn'): start_heading: expected an angle in [-6.28319, 6.28319] rad"),
])
def test_a_bad_query_names_the_file_the_query_and_the_key(site, query, message):
    planner = MapPlanner(site)
    with pytest.raises(ScenarioError) as exc:
        planner.scene_for(query)
    assert str(exc.value).startswith(f"{site} ") and message in str(exc.value)
    with pytest.raises(QueryError, match="query '" + query.name):
        planner.check([Query("fine", (50.0, 50.0), (350.0, 250.0)), query])


def test_the_route_graph_of_a_second_query_equals_one_built_afresh(site):
    """Edges between the map's nodes are kept per map: the graph of a second pair of endpoints is the
    one the first-time computation gives."""
    planner = MapPlanner(site)
    a = planner.scene_for(Query("a", (50.0, 50.0), (350.0, 250.0)))
    b = planner.scene_for(Query("b", (60.0, 270.0), (330.0, 30.0)))
    routes.route_graph(a)  # fills the map's part
    kept_nodes, kept_W = routes.route_graph(b)
    routes._GRAPHS.clear()
    fresh_nodes, fresh_W = routes.route_graph(b)
    np.testing.assert_array_equal(kept_nodes, fresh_nodes)
    np.testing.assert_array_equal(kept_W, fresh_W)
    assert np.isfinite(kept_W[0]).any()  # the start has edges: the graph is not empty


def test_a_query_searches_its_routes_once_and_gets_those_of_a_fresh_search(site, monkeypatch):
    """The segment count (while the query's scene is read) and the sampling ask find_routes of the
    same scene: the scene is built on the file's obstacle tuple from the start, so the second ask is
    the cache's; and what the cache gives is what a search with empty caches gives."""
    planner = MapPlanner(site)
    searches = []
    real = routes._find_routes
    monkeypatch.setattr(routes, "_find_routes", lambda scene, k: searches.append(k) or real(scene, k))
    scene = planner.scene_for(Query("q", (60.0, 270.0), (330.0, 30.0)))
    assert scene.segments_auto and searches == [4]
    kept = routes.find_routes(scene, 4)  # the sampling's ask
    assert searches == [4]
    routes._CACHE.clear(), routes._GRAPHS.clear()
    fresh = routes.find_routes(scene, 4)
    assert searches == [4, 4] and len(fresh) == len(kept) >= 2
    for a, b in zip(kept, fresh):
        np.testing.assert_array_equal(a.points, b.points)
        assert a.length == b.length


def test_wmr_plan_queries_refuses_a_bad_row_before_any_plan(site, tmp_path, capsys):
    queries = write_queries(tmp_path, "name,start_x,start_y,goal_x,goal_y\nok,50,50,350,250\nbad,50,50,900,50\n")
    out = tmp_path / "out"
    assert main(["queries", str(site), str(queries), "--out", str(out), "--pop", "10", "--gen", "2"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "(query 'bad'): goal: lies outside the workspace" in err[0]
    assert not out.exists()  # nothing planned, nothing written


@pytest.mark.slow  # two small searches
def test_wmr_plan_queries_writes_a_run_folder_per_query_and_the_table(site, tmp_path, capsys):
    queries = write_queries(tmp_path, "name,start_x,start_y,goal_x,goal_y\nacross,50,50,350,50\nup,50,50,350,250\n")
    out = tmp_path / "out"
    rc = main(["queries", str(site), str(queries), "--out", str(out), "--pop", "20", "--gen", "10",
               "--refine", "none", "--no-figures", "--quiet"])
    table = json.loads((out / "queries.json").read_text())["queries"]
    assert [r["name"] for r in table] == ["across", "up"]
    assert rc == (0 if all(r["feasible"] for r in table) else 3)
    for r in table:
        summary = json.loads((out / r["name"] / "summary.json").read_text())
        scene = json.loads((out / r["name"] / "scene.json").read_text())
        assert summary["best"]["T"] == r["best_T"] and summary["best"]["effort"] == r["best_effort"]
        assert np.allclose(scene["goal"], np.array(r["goal"]) * 0.01)  # cm in the file, m in scene.json
        assert not (out / r["name"] / "path.png").exists()
        if r["feasible"]:  # the run's own optimality gap on its fastest trajectory
            bound = summary["route_bound"]
            assert bound["fastest_T"] == r["min_T"] and bound["gap"] == r["min_T"] / bound["time"] - 1.0
            assert bound["gap"] > 0.0  # nothing beats the bound
    csv_rows = (out / "queries.csv").read_text().strip().splitlines()
    assert csv_rows[0].startswith("name,start_x,start_y,goal_x,goal_y") and len(csv_rows) == 3
    assert csv_rows[1].split(",")[11] == repr(table[0]["best_effort"])  # full precision
    # the same folder with one query: the earlier batch's other query folder goes with it
    one = write_queries(tmp_path, "name,start_x,start_y,goal_x,goal_y\nacross,50,50,350,50\n", "one.csv")
    main(["queries", str(site), str(one), "--out", str(out), "--pop", "20", "--gen", "10", "--refine", "none",
          "--no-figures", "--quiet"])
    assert (out / "across" / "summary.json").is_file() and not (out / "up").exists()


@pytest.mark.slow  # a Dask cluster and two small searches
@pytest.mark.xdist_group("dask")
def test_plan_many_on_dask_workers_gives_the_plans_of_this_process(site):
    pytest.importorskip("distributed")
    planner = MapPlanner(site)
    qs = [Query("a", (50.0, 50.0), (350.0, 50.0)), Query("b", (50.0, 250.0), (350.0, 250.0))]
    options = dict(pop_size=20, n_gen=8, refine="none", seed=2)
    here = {q.name: row for q, row, err in planner.plan_many(qs, **options)}
    there = {q.name: row for q, row, err in planner.plan_many(qs, workers=1, **options)}
    for name in ("a", "b"):
        for key in ("feasible", "n_front", "min_T", "best_T", "best_effort"):
            assert here[name][key] == there[name][key], (name, key)


def test_the_route_bound_is_the_rest_to_rest_time_along_the_shortest_route(site):
    """No obstacle: the straight line, D / v + v / a (bang-coast-bang); the wall between start and
    goal: the way round it, longer than the line and shorter than over the wall's top corner and
    back down twice its length; a moving goal: no bound."""
    import dataclasses

    scene = MapPlanner(site).scene
    v, a = scene.limits.v_max, scene.limits.a_max  # the paper robot's wheels allow more than both
    open_floor = dataclasses.replace(scene, obstacles=())
    b = routes.route_time_bound(open_floor)
    assert b["route_length"] == pytest.approx(3.0) and b["time"] == pytest.approx(3.0 / v + v / a)
    walled = routes.route_time_bound(scene)
    # around the wall's top corner (200, 200) cm, offset by the footprint: at least the two straight legs
    legs = np.hypot(1.5, 1.5 + 0.15) * 2
    assert legs <= walled["route_length"] <= legs * 1.1 and walled["bends"] >= 1
    assert walled["time"] == pytest.approx(walled["route_length"] / v + v / a)
    assert routes.route_time_bound(dataclasses.replace(scene, goal_velocity=np.array([0.01, 0.0]))) is None
