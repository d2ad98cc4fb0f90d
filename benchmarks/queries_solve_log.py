"""Every NLP solve of map queries (issue 32 item 3): which phase posed it, from which start, its kind,
warm or cold, iterations, status and CPU time, and whether its result is on the final front.

The queries are ``bench_queries.draw_queries``'s (``--seed``, the scenario's map), each planned as
``bench_queries.py`` plans it (``refine="full"``, seed 1).  The solves are seen by wrapping
``TrajectoryNLP.solve`` (CPU time of each), ``Solver.solve`` (the track's start) and the ``Sweep``'s
phase methods; a solve is "on the front" when its checked result (T, effort) is a member of the
final front, "pre" when it is on the front before the time-scaled copies and the last check.

Usage::

    python benchmarks/queries_solve_log.py --queries 0-19 --out benchmarks/results/queries5_solves_main.json

Prints per query the solves by phase; writes every solve (JSON) to ``--out``.
"""
from __future__ import annotations

import argparse
import collections
import json
from pathlib import Path
import sys
import time

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(ROOT / "examples" / "maps" / "arena_1.toml"))
    ap.add_argument("--queries", default="0-19", help="indices of the drawn queries: 0-19 or 0,3,5")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    if "-" in args.queries:
        a, b = map(int, args.queries.split("-"))
        idx = list(range(a, b + 1))
    else:
        idx = [int(a) for a in args.queries.split(",")]

    from bench_queries import draw_queries
    import wmr_pymoo.planner as planner_module
    from wmr_pymoo.queries import MapPlanner
    from wmr_pymoo.refine import solver as refine_solver, sweep as sweep_module
    from wmr_pymoo.refine.nlp import solver as nlp_solver

    planner = MapPlanner(args.scenario)
    queries = draw_queries(planner, max(idx) + 1, args.seed)
    log, phase, start, caught = [], ["?"], ["?"], {}

    nlp_solve = nlp_solver.TrajectoryNLP.solve

    def solve(self, kind, ctrl, law, **kw):
        c = time.process_time()
        s = nlp_solve(self, kind, ctrl, law, **kw)
        log.append({"phase": phase[0], "start": start[0], "kind": kind, "warm": kw.get("warm") is not None,
                    "T": kw.get("T"), "iterations": s.iterations, "status": s.status, "ok": bool(s.success),
                    "cpu_s": time.process_time() - c, "id": id(s)})
        return s
    nlp_solver.TrajectoryNLP.solve = solve

    track_solve = refine_solver.Solver.solve

    def by_track(self, kind, track, *a, **k):
        before, start[0] = start[0], track.start.name
        try:
            return track_solve(self, kind, track, *a, **k)
        finally:
            start[0] = before
    refine_solver.Solver.solve = by_track

    for name in ("fastest", "sweep", "walks", "walks_below", "split_gaps"):
        def wrap(f=getattr(sweep_module.Sweep, name), name=name):
            def g(self, *a, **k):
                before, phase[0] = phase[0], name
                try:
                    return f(self, *a, **k)
                finally:
                    phase[0] = before
            return g
        setattr(sweep_module.Sweep, name, wrap())
    run = sweep_module.Sweep.run

    def keep(self, X, F):
        caught["sweep"] = self
        return run(self, X, F)
    sweep_module.Sweep.run = keep

    refine = planner_module.refine_front

    def timed_refine(*a, **k):
        c = time.process_time()
        out = refine(*a, **k)
        caught["refine_cpu_s"] = time.process_time() - c
        return out
    planner_module.refine_front = timed_refine

    rows = []
    for i in idx:
        q = queries[i]
        log.clear()
        c = time.process_time()
        r = planner.plan_query(q, refine="full", seed=1)
        cpu = time.process_time() - c
        sw = caught["sweep"]
        members = {tuple(f) for f in r.F.tolist()}
        on_front = {id(c.solution) for c in sw.found if (c.T, c.effort) in members}
        pre = {id(sw.found[k].solution) for k in sweep_module.front(sw.found)[1]}
        for e in log:
            e["on_front"], e["pre"] = e["id"] in on_front, e["id"] in pre
            del e["id"]
        by = collections.defaultdict(lambda: [0, 0.0, 0])
        for e in log:
            b = by[e["phase"]]
            b[0] += 1
            b[1] += e["cpu_s"]
            b[2] += e["on_front"]
        print(f"{q.name}: {cpu:.2f} s CPU (refine {caught['refine_cpu_s']:.2f}), {len(log)} solves "
              f"({sum(e['cpu_s'] for e in log):.2f} s, {sum(not e['ok'] for e in log)} failed), front {len(r.F)}, "
              f"min T {r.F[:, 0].min():.3f}", flush=True)
        for k, (n, t, f) in by.items():
            print(f"    {k:12s} {n:3d} solves {t:6.2f} s, {f} on the front")
        rows.append({"name": q.name, "cpu_s": cpu, "refine_cpu_s": caught["refine_cpu_s"], "solves": list(log),
                     "F": r.F.tolist()})
    if args.out:
        from bench_queries import write_results
        write_results("queries_solve_log.py", argv, {"scenario": args.scenario}, {"n": len(rows)}, rows,
                      Path(args.out).stem)
    return 0


if __name__ == "__main__":
    sys.exit(main())
