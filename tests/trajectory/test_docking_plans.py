"""Planning runs with a straight stretch (issue 33 item 4 target): with ``goal_approach = 0.3`` (m)
in a U-turn scene (the goal heading opposite to the straight line's direction), the heading error
over the last 0.3 m of every written trajectory is within 0.05 rad, read back from the written files
(2,000 samples per trajectory, the export's default: about 1.4 mm apart on these 2.7 m paths), after
the search and after the refinement; the same for ``start_departure`` (the start heading opposite to
the direction of the goal).  Slow: planning runs."""
import json
from dataclasses import replace

import numpy as np
import pytest

from wmr_pymoo.planner import plan, write_outputs
from wmr_pymoo.world.scene import DOCKING_TOLERANCE

pytestmark = pytest.mark.slow

SCENE = """name = "{name}"
length_unit = "m"
start = [{start}, 1.0]
goal = [{goal}, 1.0]
{heading} = {angle}
{key} = 0.3

[workspace]
x = [0.0, 3.5]
y = [0.0, 2.0]

[robot]
preset = "turtlebot3_burger"
radius = 0.15
"""
# approach: from x = 0.5 to x = 2.5 arriving facing -x; departure: from x = 2.5 leaving facing +x
# towards x = 0.5.  Either way the robot must pass beyond x = 2.5 + 0.3 and turn round.
CASES = {"goal_approach": dict(start=0.5, goal=2.5, heading="goal_heading", angle=np.pi),
         "start_departure": dict(start=2.5, goal=0.5, heading="start_heading", angle=0.0)}


def stretch_error(path, key):
    """Largest heading error (rad) over the stretch of a written trajectory (a best.csv-like file):
    arc length by the chords of its samples, which is below the path's, so every sample of the
    stretch is counted."""
    with open(path) as f:
        header = f.readline().strip().split(",")
    table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    x, y, theta = (table[:, header.index(c)] for c in ("x", "y", "theta"))
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    inside = arc <= 0.3 if key == "start_departure" else arc[-1] - arc <= 0.3
    heading = CASES[key]["angle"]
    return float(np.max(np.abs(np.angle(np.exp(1j * (theta[inside] - heading)))))), arc[-1]


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    """One cache of compiled libraries for the module's plans (the two cases share their NLP's)."""
    return tmp_path_factory.mktemp("cache")


@pytest.mark.parametrize("refine", ["none", "full"])
@pytest.mark.parametrize("key", list(CASES))
def test_written_trajectories_keep_the_stretch_straight(tmp_path, key, refine, monkeypatch, cache, small_refine):
    # the refinement as a user runs it (compiled derivatives, in a cache of the module's own) on the
    # suite's coarser NLP (small_refine: 2 spans a segment, 9 samples a span) with one start and five
    # sweep times: with small_refine's three sweep times its minimum-time solves from the stretch's
    # line once stalled and it added no member; with five it refines the whole front (measured on
    # seed 1: 24 and 25 members found by its solves, 121 and 115 written with the time-scaled copies,
    # against 24 and 19 found, 126 and 116 written at the default NLP of 3 spans a segment and 13
    # samples, which took 11.5 and 15.1 s of CPU to plan where these take 6.1 s each)
    monkeypatch.delenv("WMR_PYMOO_COMPILE", raising=False)
    monkeypatch.setenv("WMR_PYMOO_CACHE", str(cache))
    p = tmp_path / "scene.toml"
    p.write_text(SCENE.format(name=key, key=key, **CASES[key]))
    result = plan(p, pop_size=40, n_gen=30, seed=1, refine=refine, refine_options=replace(small_refine, points=5))
    assert result.feasible
    if refine == "full":  # the written front is the refinement's (its members carry no decision vector)
        assert all(t.x is None for t in result.trajectories)
        assert result.refined.info["n_found"] >= 10  # members of its own solves, not only time-scaled copies
    # (no figures: the assertions read the CSV files)
    write_outputs(result, tmp_path / "out", export_samples=2000, export_front=True, figures=False)
    scene = json.loads((tmp_path / "out" / "scene.json").read_text())
    assert scene[key] == pytest.approx(0.3) and scene[CASES[key]["heading"]] == pytest.approx(CASES[key]["angle"])
    written = sorted((tmp_path / "out" / "front_samples").glob("*.csv")) + [tmp_path / "out" / "best.csv"]
    assert len(written) == len(result.trajectories) + 1
    for path in written:
        error, length = stretch_error(path, key)
        # a U-turn: the path is longer than the 2 m line by at least the 2 x 0.3 m beyond the goal
        assert error <= DOCKING_TOLERANCE and length > 2.6
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["verification"]["feasible"]
