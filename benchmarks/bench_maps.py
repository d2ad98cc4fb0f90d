"""Occupancy-grid maps against generated obstacles, and the convex scenes before/after a change.

Usage::

    python benchmarks/bench_maps.py --parts maps                    # map vs 1,000 generated obstacles
    python benchmarks/bench_maps.py --parts convex --before /tmp/old  # old tree (a git archive) vs this one
    python benchmarks/bench_maps.py --parts clearance --before /tmp/old --repeats 15

Parts (population 100, medians):

* ``maps``: app3's robot, limits, start and goal with (a) the 1,000 generated obstacles of
  ``bench_scaling.py`` (squares and discs) and (b) the same obstacles rasterized into an occupancy
  grid of ``--resolution`` m (a cell is occupied if its centre is inside an obstacle), loaded by
  ``maps.map_obstacles`` (non-convex obstacles made of rectangles).  Side by side: evaluations per
  second (``bench_eval.measure``'s timing, ``--repeats``), and the wall time of a short plan
  (NSGA-II, ``--n-gen`` generations, no refinement), the two scenes alternated ``--plans`` times.
* ``convex``: evaluations per second of app1 ... app5 and the generated 1,000, each measured in a
  fresh process of this tree and of the tree ``--before`` (put first on ``PYTHONPATH``),
  alternated ``--rounds`` times; median per tree.
* ``clearance``: the same scenes in one process: ``ClearanceModel.critical_clearance`` of the tree
  ``--before`` (its ``world/clearance.py`` loaded beside this tree's) and of this tree on the same
  population (the problem's margins, floor and layout), the two calls alternated ``--repeats`` x 3
  times (medians); the results must be identical.  Then the whole evaluation of the population
  (``WMRProblem.evaluate``) with the problem's clearance model swapped between the two, alternated
  the same way: evaluations per second before and after.  Far less exposed to a shared machine's
  load than whole processes (whose figures varied 2x between identical runs here).

The machine is shared: compare figures from one run only.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
from pathlib import Path
import statistics
import subprocess
import sys
import time

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


def generated_1000():
    from wmr_pymoo.world.generate import obstacle_field
    from wmr_pymoo.world.scenario import load_scenario
    return obstacle_field(load_scenario("app3"), 1000, 0)


def rasterized(scene, resolution: float):
    """The scene's obstacles as an occupancy grid over its workspace, turned back into obstacles."""
    from wmr_pymoo.world.maps import OccupancyGrid, map_obstacles
    x0, x1, y0, y1 = scene.workspace
    nx, ny = int(np.ceil((x1 - x0) / resolution)), int(np.ceil((y1 - y0) / resolution))
    cx = x0 + (np.arange(nx) + 0.5) * resolution
    cy = y0 + (np.arange(ny) + 0.5) * resolution
    centres = np.stack(np.meshgrid(cx, cy[::-1]), axis=-1)  # row 0 at the top
    occ = np.zeros((ny, nx), dtype=bool)
    for ob in scene.obstacles:
        occ |= ob.signed_distance(centres) <= 0.0
    grid = OccupancyGrid(occupied=occ, unknown=np.zeros_like(occ), resolution=resolution, origin=(x0, y0, 0.0))
    obstacles = map_obstacles(grid, "map")
    return dataclasses.replace(scene, name="map-of-generated-1000", obstacles=tuple(obstacles)), int(occ.sum())


def rate(scene, pop: int, repeats: int) -> float:
    from bench_eval import population
    from wmr_pymoo.problems.wmr import WMRProblem
    p = WMRProblem(scene)
    X = population(p, pop)
    p.evaluate(X)
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        p.evaluate(X, return_values_of=["F", "G"])
        rates.append(pop / (time.perf_counter() - t0))
    return statistics.median(rates)


def plan_time(scene, n_gen: int, seed: int) -> float:
    from wmr_pymoo.planner import plan
    t0 = time.perf_counter()
    plan(scene, "nsga2", pop_size=100, n_gen=n_gen, seed=seed, refine="none")
    return time.perf_counter() - t0


def part_maps(args) -> dict:
    gen = generated_1000()
    mapped, n_cells = rasterized(gen, args.resolution)
    from wmr_pymoo.world.clearance import ClearanceModel
    pieces = ClearanceModel(mapped.obstacles, mapped.robot.radius).n_pieces
    print(f"generated: {len(gen.obstacles)} obstacles; map at {args.resolution} m: {n_cells} occupied cells, "
          f"{len(mapped.obstacles)} obstacles, {pieces} rectangles")
    rates = {"generated": [], "map": []}
    plans = {"generated": [], "map": []}
    for k in range(args.plans):
        for name, sc in (("generated", gen), ("map", mapped)):
            rates[name].append(rate(sc, args.pop, args.repeats))
            plans[name].append(plan_time(sc, args.n_gen, seed=k + 1))
    out = {"occupied_cells": n_cells, "map_obstacles": len(mapped.obstacles), "map_pieces": pieces}
    for name in rates:
        out[name] = {"evals_per_s": statistics.median(rates[name]), "plan_s": statistics.median(plans[name])}
        print(f"  {name:9s} {out[name]['evals_per_s']:8.0f} evals/s   plan ({args.n_gen} generations, pop 100, "
              f"no refinement) {out[name]['plan_s']:6.2f} s")
    return out


CHILD = """
import json, sys
sys.path.insert(0, {bench!r})
import wmr_pymoo
from bench_eval import measure
from bench_maps import generated_1000, rate
out = {{"package": wmr_pymoo.__file__}}
for app in {apps!r}:
    out[app] = measure(app, {pop}, {repeats})["evals_per_s"]
out["generated-1000"] = rate(generated_1000(), {pop}, {repeats})
print(json.dumps(out))
"""


def part_convex(args) -> dict:
    if not args.before:
        raise SystemExit("--parts convex needs --before DIR (a copy of the old tree)")
    apps = args.apps.split(",")
    code = CHILD.format(bench=str(HERE), apps=apps, pop=args.pop, repeats=args.repeats)
    trees = {"before": str(Path(args.before).resolve()), "after": str(ROOT)}
    runs = {k: [] for k in trees}
    for _ in range(args.rounds):
        for label, tree in trees.items():
            env = dict(os.environ, PYTHONPATH=tree)
            res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True,
                                 cwd=HERE)  # not the root: "" on sys.path would import this tree
            r = json.loads(res.stdout.strip().splitlines()[-1])
            assert r.pop("package").startswith(tree), "the child imported another tree"
            runs[label].append(r)
    out = {}
    print(f"{'scene':16s} {'before':>9s} {'after':>9s}  evals/s (median of {args.rounds} processes)")
    for key in apps + ["generated-1000"]:
        b = statistics.median(r[key] for r in runs["before"])
        a = statistics.median(r[key] for r in runs["after"])
        out[key] = {"before": b, "after": a}
        print(f"{key:16s} {b:9.0f} {a:9.0f}  {a / b:5.2f}x")
    return out


def part_clearance(args) -> dict:
    import importlib.util
    from bench_eval import population
    from wmr_pymoo.problems.wmr import WMRProblem
    from wmr_pymoo.world import clearance as new
    if not args.before:
        raise SystemExit("--parts clearance needs --before DIR (a copy of the old tree)")
    spec = importlib.util.spec_from_file_location("old_clearance", Path(args.before) / "wmr_pymoo/world/clearance.py")
    old = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(old)
    out = {}
    print(f"{'scene':16s} {'before':>9s} {'after':>9s}  ms per critical_clearance of a population of {args.pop}; "
          f"then evaluations/s before, after")
    for key in args.apps.split(",") + ["generated-1000"]:
        p = WMRProblem(generated_1000() if key == "generated-1000" else key)
        m, R = p.model, p.scene.robot.radius
        b = m.sample(population(p, args.pop))
        n = b.h.shape[0]
        base, rate_ = m.clearance_margin(b.h, b.kin.v)
        call = (b.pos.reshape(n, -1, 2), b.t.reshape(n, -1), base.reshape(n, -1), rate_.reshape(n, -1),
                m.clearance_floor * R)
        worst = m.clearance_layout == "worst"
        models = {"before": old.ClearanceModel(p.scene.obstacles, R), "after": new.ClearanceModel(p.scene.obstacles, R)}
        a, c = (mod.critical_clearance(*call, worst=worst) for mod in models.values())
        assert np.array_equal(a, c), f"{key}: the results differ"
        times = {k: [] for k in models}
        for _ in range(3 * args.repeats):
            for k, mod in models.items():
                t0 = time.perf_counter()
                mod.critical_clearance(*call, worst=worst)
                times[k].append(time.perf_counter() - t0)
        tb, ta = (1e3 * statistics.median(times[k]) for k in ("before", "after"))
        # the whole evaluation, with the problem's clearance model swapped (nothing else differs)
        X = population(p, args.pop)
        rates = {k: [] for k in models}
        for _ in range(3 * args.repeats):
            for k, mod in models.items():
                m.clearance = mod
                t0 = time.perf_counter()
                p.evaluate(X, return_values_of=["F", "G"])
                rates[k].append(args.pop / (time.perf_counter() - t0))
        eb, ea = (statistics.median(rates[k]) for k in ("before", "after"))
        out[key] = {"before_ms": tb, "after_ms": ta, "before_evals_per_s": eb, "after_evals_per_s": ea}
        print(f"{key:16s} {tb:9.2f} {ta:9.2f}  {ta / tb:5.2f}x   evaluations/s {eb:7.0f} {ea:7.0f}  {ea / eb:5.2f}x"
              f"  (identical results)")
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--parts", default="maps")
    ap.add_argument("--before", default=None)
    ap.add_argument("--apps", default="app1,app2,app3,app4,app5")
    ap.add_argument("--pop", type=int, default=100)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--plans", type=int, default=3)
    ap.add_argument("--n-gen", type=int, default=20)
    ap.add_argument("--resolution", type=float, default=0.1)
    ap.add_argument("--out", default=None, help="write the figures as JSON here")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(HERE))
    results = {}
    for part in args.parts.split(","):
        results[part] = {"maps": part_maps, "convex": part_convex, "clearance": part_clearance}[part](args)
    if args.out:
        Path(args.out).write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
