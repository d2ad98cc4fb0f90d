"""Many plans on one map (issue 32 item 3): the median time per query of ``MapPlanner``, the map loaded once.

A scenario file (default ``examples/maps/small_flat.toml``) is loaded once into a
``wmr_pymoo.queries.MapPlanner``; ``--queries`` (default 20) (start, goal) pairs are drawn from
``--seed``: points of the workspace with room for the footprint and at least 1.5 footprint radii
from every fixed obstacle, pairs at least a quarter of the workspace's diagonal apart, each pair
accepted only if its scene passes the scenario checks (``MapPlanner.check``).  Each query is then
planned as ``wmr-plan queries`` plans it (``plan`` with the options below, written to a run
folder), one after the other in this process, and timed (wall and CPU of the plan alone, and of
writing its folder).

Side by side, for the first ``--cold`` queries: the same query as a separate ``wmr-plan run`` of a
scene file would plan it -- the file loaded again (``load_scenario``) before the plan -- so the
load that the planner saves is measured on the same machine in the same run.

Usage::

    python benchmarks/bench_queries.py                                  # default settings, 20 queries
    python benchmarks/bench_queries.py --pop 40 --gen 40 --queries 6    # a quick look

Writes ``benchmarks/results/queries.json`` (``--out-name``): every query's endpoints, result and
times, the medians, and the command.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
from pathlib import Path
import platform
import statistics
import sys
import tempfile
import time

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def draw_queries(planner, n: int, seed: int):
    """n checked queries of free, well separated endpoints (the file's units)."""
    from wmr_pymoo.queries import Query
    from wmr_pymoo.world.scenario import ScenarioError

    sc = planner.scene
    unit = planner.file.length_unit
    x0, x1, y0, y1 = sc.workspace
    R = sc.robot.radius
    fixed = [ob for ob in sc.obstacles if not ob.moving]
    rng = np.random.default_rng(seed)
    far = 0.25 * float(np.hypot(x1 - x0, y1 - y0))

    def free_points(k):
        pts = np.column_stack([rng.uniform(x0 + 1.5 * R, x1 - 1.5 * R, k), rng.uniform(y0 + 1.5 * R, y1 - 1.5 * R, k)])
        clear = np.min([ob.signed_distance(pts) for ob in fixed], axis=0) if fixed else np.full(k, np.inf)
        return pts[clear >= 1.5 * R]

    queries, tries = [], 0
    while len(queries) < n:
        tries += 1
        if tries > 200:
            raise SystemExit(f"bench_queries: found only {len(queries)} of {n} queries on {planner.file.path}")
        pts = free_points(64)
        for a, b in zip(pts[0::2], pts[1::2]):
            if len(queries) == n or np.linalg.norm(a - b) < far:
                continue
            q = Query(f"q{len(queries) + 1:03d}", tuple(a / unit), tuple(b / unit))
            try:
                planner.scene_for(q)
            except ScenarioError:
                continue
            queries.append(q)
    return queries


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(ROOT / "examples" / "maps" / "small_flat.toml"))
    ap.add_argument("--queries", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1, help="seed of the endpoints (the plans use seed 1)")
    ap.add_argument("--pop", type=int, default=None, help="population (default: plan's, the paper's 100)")
    ap.add_argument("--gen", type=int, default=None, help="generations (default: plan's)")
    ap.add_argument("--refine", default="full", choices=["full", "retime", "none"])
    ap.add_argument("--cold", type=int, default=3, help="queries also planned with the file loaded again (default 3)")
    ap.add_argument("--figures", action="store_true", help="also draw each query's figures (as wmr-plan queries does "
                                                            "without --no-figures)")
    ap.add_argument("--out-name", default="queries")
    args = ap.parse_args(argv)

    from wmr_pymoo.planner import write_outputs
    from wmr_pymoo.queries import MapPlanner
    from wmr_pymoo.world.scenario import load_scenario

    t0 = time.perf_counter()
    planner = MapPlanner(args.scenario)
    load_s = time.perf_counter() - t0
    queries = draw_queries(planner, args.queries, args.seed)
    options = {"refine": args.refine, "seed": 1}
    if args.pop:
        options["pop_size"] = args.pop
    if args.gen:
        options["n_gen"] = args.gen
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for k, q in enumerate(queries):
            w0, c0 = time.perf_counter(), time.process_time()
            result = planner.plan_query(q, **options)
            plan_wall, plan_cpu = time.perf_counter() - w0, time.process_time() - c0
            w1 = time.perf_counter()
            write_outputs(result, Path(tmp) / q.name, figures=args.figures)
            write_s = time.perf_counter() - w1
            row = {"name": q.name, "start": list(q.start), "goal": list(q.goal), "feasible": bool(result.feasible),
                   "n_front": int(len(result.F)) if result.feasible else 0,
                   "min_T": float(result.F[:, 0].min()) if result.feasible else None,
                   "verified": bool(result.summary["verification"]["feasible"]),
                   "plan_wall_s": plan_wall, "plan_cpu_s": plan_cpu, "write_s": write_s}
            if k < args.cold:  # the same query with the file read again, as a separate run would
                w2 = time.perf_counter()
                load_scenario(args.scenario)
                row["cold_load_s"] = time.perf_counter() - w2
            rows.append(row)
            print(f"{q.name}: {'feasible' if row['feasible'] else 'INFEASIBLE'}, min T {row['min_T']}, "
                  f"plan {plan_wall:.1f} s ({plan_cpu:.1f} s CPU), write {write_s:.1f} s", flush=True)
    plans = [r["plan_wall_s"] for r in rows]
    summary = {"load_once_s": load_s, "median_plan_s": statistics.median(plans),
               "median_plan_cpu_s": statistics.median(r["plan_cpu_s"] for r in rows),
               "median_write_s": statistics.median(r["write_s"] for r in rows),
               "median_cold_load_s": statistics.median([r["cold_load_s"] for r in rows if "cold_load_s" in r] or [0.0]),
               "feasible": sum(r["feasible"] for r in rows), "verified": sum(r["verified"] for r in rows),
               "n": len(rows)}
    print(f"load once {load_s:.2f} s (a separate run loads it again: median {summary['median_cold_load_s']:.2f} s); "
          f"median per query: plan {summary['median_plan_s']:.1f} s, write {summary['median_write_s']:.1f} s; "
          f"{summary['feasible']} of {len(rows)} feasible")
    write_results("bench_queries.py", argv, {"options": options, "scenario": args.scenario}, summary, rows,
                  args.out_name)
    return 0


def write_results(script: str, argv, meta: dict, summary: dict, rows: list, out_name: str) -> None:
    """benchmarks/results/OUT_NAME.json: the command, when, the machine and ``meta``, the summary and
    one row per query (full float precision)."""
    from wmr_pymoo.output.atomic import atomic_write_text

    head = {"command": " ".join(["python", f"benchmarks/{script}"] + (argv if argv is not None else sys.argv[1:])),
            "started": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "machine": f"{platform.node()} {platform.machine()}, {platform.python_version()}", **meta}
    out = ROOT / "benchmarks" / "results" / f"{out_name}.json"
    atomic_write_text(out, json.dumps({"meta": head, "summary": summary, "queries": rows}, indent=1))
    print(f"wrote {out}")


if __name__ == "__main__":
    sys.exit(main())
