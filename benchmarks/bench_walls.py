"""The workspace edge as a wall on a room of its own (issue 32, item 4): does the planner keep the
robot's footprint inside the room, by how much, and what does it cost?

The scene is ``examples/scenes/room_partition.toml``: a TurtleBot3 Waffle Pi (footprint radius
R = 0.22 m) in a 4 m x 3 m room whose walls are the workspace's edge, a partition at x = 2 m leaving
a 0.30 m gap to the bottom wall (narrower than the footprint, 2 R = 0.44 m) and 0.80 m to the top
one; start and goal on either side of it, 0.30 m above the bottom wall (the short way is under
the partition, with the footprint through the wall).  Each seed is planned at the
default settings (``plan(scene, seed=seed)``: the search and the default refinement) twice: with the
scene's edge, a wall, and with ``workspace_edge = "open"`` (as every scene was planned before walls
existed).  Per run:

* **edge gap**: the least gap (m) between the footprint and the room's walls over every member of
  the written front, each sampled at 4,000 times (``TrajectoryModel.wall_gap``), and over the
  search's front (its decision vectors' trajectories); negative: the footprint went through a wall by
  that much.  With the wall every member must keep a gap >= 0: the margin the run states;
* **gap passing**: the least of those gaps where the centre passes the partition (|x - 2| <= 5 cm):
  with the wall, over the partition, the gap to the top wall;
* **members through a wall**: how many members' footprints cross the edge;
* **way round**: how many members pass the partition above it (centre above y = 2.2 m at x = 2 m)
  and how many under it (centre below y = 0.30 m);
* **verify**: how many members pass ``verify`` (the dense re-check, which judges the edge when it is
  a wall);
* the refinement's ``wall_rerun`` and ``n_wall_checks_failed`` (``refine/sweep.py``: the NLP's wall
  rows are added, and the refinement made again, once a result came too near a wall);
* the fastest member's travel time and the run's wall and CPU seconds (one process).

Usage::

    PYTHONPATH=. python benchmarks/bench_walls.py --seeds 3 --out-name walls_edge2

Writes ``benchmarks/results/OUT_NAME.json`` (every number at full precision) and ``.md``.
"""
from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path
import sys
import time

import numpy as np

from wmr_pymoo.planner import plan, verify
from wmr_pymoo.world.scenario import load_scenario

from bench_optimality import write_results

HERE = Path(__file__).resolve().parent
SCENE = HERE.parent / "examples" / "scenes" / "room_partition.toml"
PARTITION_X, PARTITION_TOP, PARTITION_BOTTOM, HALF_WIDTH = 2.0, 2.2, 0.30, 0.05


def member_facts(trajectory) -> dict:
    """A trajectory's least footprint gap to the room's walls (m, at 4,000 times) and its way round
    the partition ("over", "under" or "through")."""
    s = trajectory.sample(n=4000)
    gaps = trajectory.model.wall_gap(np.column_stack([s.x, s.y]))
    passing = np.abs(s.x - PARTITION_X) <= HALF_WIDTH
    y = s.y[passing]
    way = "over" if y.size and y.min() > PARTITION_TOP else "under" if y.size and y.max() < PARTITION_BOTTOM \
        else "through"
    return {"gap": float(gaps.min()), "gap_passing": float(gaps[passing].min()) if passing.any() else None,
            "way": way}


def run(seed: int, edge: str) -> dict:
    scene = load_scenario(SCENE)
    if edge != scene.workspace_edge:
        scene = replace(scene, workspace_edge=edge)
    t0, c0 = time.perf_counter(), time.process_time()
    r = plan(scene, seed=seed)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    # the gaps against the box's walls, whether or not the run treated them as walls (wall_gap is the
    # geometry alone)
    members = [member_facts(t) for t in r.trajectories]
    search = [member_facts(r.problem.trajectory(x)) for x in r.front_X]
    info = r.summary["stages"].get("refine", {})
    return {"seed": seed, "edge": edge, "feasible": bool(r.feasible), "n_front": len(r.trajectories),
            "front": np.asarray(r.F).tolist(), "min_T": float(np.min(r.F[:, 0])) if len(r.F) else None,
            "edge_gap": min((m["gap"] for m in members), default=None),
            "member_gaps": [m["gap"] for m in members],
            "edge_gap_passing": min((m["gap_passing"] for m in members if m["gap_passing"] is not None), default=None),
            "n_through_wall": sum(m["gap"] < 0 for m in members),
            "n_over": sum(m["way"] == "over" for m in members), "n_under": sum(m["way"] == "under" for m in members),
            "n_verified": sum(bool(verify(t)["feasible"]) for t in r.trajectories),
            "search_n_front": len(r.front_X), "search_edge_gap": min((m["gap"] for m in search), default=None),
            "search_n_under": sum(m["way"] == "under" for m in search),
            "wall_rerun": info.get("wall_rerun"), "n_wall_checks_failed": info.get("n_wall_checks_failed"),
            "n_solves": info.get("n_solves"), "wall": wall, "cpu": cpu}


def fmt(x, spec=".4f") -> str:
    return "–" if x is None else format(x, spec)


def render(records: list, command: str) -> str:
    lines = ["# The workspace edge as a wall: a room of its own", "", f"Command: `{command}`", "",
             f"Scene: `examples/scenes/room_partition.toml` (TurtleBot3 Waffle Pi, R = 0.22 m; a partition "
             f"leaving 0.30 m to the bottom wall). Default settings; `open`: the same scene with "
             f"`workspace_edge = \"open\"`. Gaps against the room's walls, 4,000 samples per trajectory.", "",
             "| seed | edge | front | least gap (m) | passing (m) | through a wall | over / under | verify | search front: least gap (m), under "
             "| min T (s) | wall rerun (checks near a wall) | solves | wall s | CPU s |",
             "|--:|---|--:|--:|--:|--:|--:|--:|--:|--:|---|--:|--:|--:|"]
    for r in records:
        lines.append(f"| {r['seed']} | {r['edge']} | {r['n_front']} | {fmt(r['edge_gap'])} | {fmt(r['edge_gap_passing'])} "
                     f"| {r['n_through_wall']} "
                     f"| {r['n_over']} / {r['n_under']} | {r['n_verified']} of {r['n_front']} "
                     f"| {fmt(r['search_edge_gap'])}, {r['search_n_under']} of {r['search_n_front']} "
                     f"| {fmt(r['min_T'], '.3f')} | {r['wall_rerun']} ({r['n_wall_checks_failed']}) | {r['n_solves']} "
                     f"| {r['wall']:.1f} | {r['cpu']:.1f} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--edges", default="wall,open")
    ap.add_argument("--out-name", default="walls")
    args = ap.parse_args(argv)
    records = []
    for seed in range(1, args.seeds + 1):
        for edge in args.edges.split(","):
            rec = run(seed, edge)
            records.append(rec)
            print(f"seed {seed} {edge}: front {rec['n_front']}, least gap {fmt(rec['edge_gap'])} m "
                  f"(passing {fmt(rec['edge_gap_passing'])} m), "
                  f"{rec['n_through_wall']} through a wall, over/under {rec['n_over']}/{rec['n_under']}, "
                  f"verify {rec['n_verified']}/{rec['n_front']}, min T {fmt(rec['min_T'], '.3f')} s, "
                  f"rerun {rec['wall_rerun']}, cpu {rec['cpu']:.1f} s", flush=True)
    write_results("bench_walls.py", argv, args.out_name, records, render)
    return 0


if __name__ == "__main__":
    sys.exit(main())
