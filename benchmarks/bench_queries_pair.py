"""Two source trees side by side on the same map queries, interleaved (issue 32 item 3): paired times.

``bench_queries.py`` plans its queries in one process, so two trees measured one after the other meet
different loads on a shared machine.  This script starts one worker process per tree
(``PYTHONPATH=<tree>``), each loading the scenario once (``MapPlanner``) and drawing the same queries
(``bench_queries.draw_queries``, ``--seed``); then it asks the two workers for query 1, 2, ... in turn,
alternating which tree goes first (A B, B A, A B, ...), so both see the same load within a query's
minute.  Each plan is ``plan`` with ``refine="full"`` and seed 1, as ``bench_queries.py`` plans it; its
CPU time (``time.process_time`` of the worker) and wall time are recorded, with the front's min T,
its size, whether it passed the dense check, a hash of the front (``F`` to the bit) and the front
itself; where two fronts differ, their quality: min T b / a and the HV ratio b / a on the pair's
common normalization (``hv_ratio``).

Usage::

    python benchmarks/bench_queries_pair.py --tree-a /work/main --label-a main --tree-b . --label-b branch \\
        --scenario examples/maps/arena_1.toml --queries 20 --out-name queries_pair

Writes ``benchmarks/results/<out-name>.json``: every query's pair of rows, the medians of each tree,
the median of the per-query CPU ratios b / a, how many fronts are identical to the bit, and the
medians of the per-query min T and HV ratios b / a (with the least HV ratio).
"""
from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import statistics
import subprocess
import sys

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
from bench_queries import write_results  # noqa: E402  (the results file as bench_queries.py writes it)

WORKER = r"""
import hashlib, importlib.util, json, sys, time
scenario, n, seed = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
spec = importlib.util.spec_from_file_location("bq", sys.argv[4])
bq = importlib.util.module_from_spec(spec); spec.loader.exec_module(bq)
import wmr_pymoo
from wmr_pymoo.queries import MapPlanner
planner = MapPlanner(scenario)
queries = bq.draw_queries(planner, n, seed)
print(json.dumps({"ready": [q.name for q in queries], "package": wmr_pymoo.__file__}), flush=True)
for line in sys.stdin:
    q = queries[int(line)]
    w, c = time.perf_counter(), time.process_time()
    r = planner.plan_query(q, refine="full", seed=1)
    cpu, wall = time.process_time() - c, time.perf_counter() - w
    F = r.F if r.feasible else None
    print(json.dumps({"name": q.name, "cpu_s": cpu, "wall_s": wall, "feasible": bool(r.feasible),
                      "min_T": float(F[:, 0].min()) if F is not None else None,
                      "n_front": int(len(F)) if F is not None else 0,
                      "verified": bool(r.summary["verification"]["feasible"]),
                      "front_sha1": hashlib.sha1(F.tobytes()).hexdigest() if F is not None else None,
                      "F": F.tolist() if F is not None else None}), flush=True)
"""


def hv_ratio(Fa: np.ndarray, Fb: np.ndarray) -> float:
    """HV of front b over front a's (T, effort), both normalized by the union's ideal and nadir
    (``indicators.hv.hypervolume``, reference 1.1 times the nadir): 1 where the fronts are one."""
    from wmr_pymoo.indicators.hv import hypervolume

    U = np.vstack([Fa, Fb])
    ideal, nadir = U.min(axis=0), U.max(axis=0)
    nadir = np.where(nadir > ideal, nadir, ideal + 1.0)
    return float(hypervolume(Fb, ideal, nadir) / hypervolume(Fa, ideal, nadir))


def start(tree: str, args) -> subprocess.Popen:
    tree = Path(tree).resolve()
    env = dict(os.environ, PYTHONPATH=str(tree))
    # run in the tree: ``python -c`` puts the working directory first on sys.path, so a worker started
    # elsewhere would import the package found there (as a first version of this script did)
    p = subprocess.Popen([sys.executable, "-c", WORKER, str(Path(args.scenario).resolve()), str(args.queries),
                          str(args.seed), str(ROOT / "benchmarks" / "bench_queries.py")],
                         stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env, cwd=tree)
    return p


def ask(p: subprocess.Popen, k: int) -> dict:
    p.stdin.write(f"{k}\n")
    p.stdin.flush()
    line = p.stdout.readline()
    if not line:
        raise SystemExit("bench_queries_pair: a worker stopped (see its error above)")
    return json.loads(line)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tree-a", required=True)
    ap.add_argument("--tree-b", required=True)
    ap.add_argument("--label-a", default="a")
    ap.add_argument("--label-b", default="b")
    ap.add_argument("--scenario", default=str(ROOT / "examples" / "maps" / "arena_1.toml"))
    ap.add_argument("--queries", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1, help="seed of the endpoints (the plans use seed 1)")
    ap.add_argument("--out-name", default="queries_pair")
    args = ap.parse_args(argv)

    workers = {args.label_a: start(args.tree_a, args), args.label_b: start(args.tree_b, args)}
    ready = {label: json.loads(p.stdout.readline()) for label, p in workers.items()}
    if ready[args.label_a]["ready"] != ready[args.label_b]["ready"]:
        raise SystemExit("bench_queries_pair: the two trees drew different queries")
    packages = {label: r["package"] for label, r in ready.items()}
    print(f"packages: {packages}", flush=True)
    if packages[args.label_a] == packages[args.label_b]:
        raise SystemExit(f"bench_queries_pair: both workers imported {packages[args.label_a]}")
    rows = []
    for k in range(args.queries):
        order = [args.label_a, args.label_b] if k % 2 == 0 else [args.label_b, args.label_a]
        row = {label: ask(workers[label], k) for label in order}
        a, b = row[args.label_a], row[args.label_b]
        row["same_front"] = a["front_sha1"] == b["front_sha1"]
        if a["feasible"] and b["feasible"]:
            row["hv_ratio"] = hv_ratio(np.array(a["F"]), np.array(b["F"]))
        rows.append(row)
        quality = "" if row["same_front"] or "hv_ratio" not in row else \
            f" (min T {b['min_T'] / a['min_T']:.4f}, HV {row['hv_ratio']:.4f} of {args.label_a}'s)"
        print(f"{a['name']}: {args.label_a} {a['cpu_s']:.1f} s CPU ({a['wall_s']:.1f} wall), {args.label_b} "
              f"{b['cpu_s']:.1f} s CPU ({b['wall_s']:.1f} wall), fronts {'identical' if row['same_front'] else 'DIFFER'}"
              f"{quality}", flush=True)
    for p in workers.values():
        p.stdin.close()
        p.wait()
    summary = {}
    for label in (args.label_a, args.label_b):
        summary[label] = {"median_cpu_s": statistics.median(r[label]["cpu_s"] for r in rows),
                          "median_wall_s": statistics.median(r[label]["wall_s"] for r in rows),
                          "feasible": sum(r[label]["feasible"] for r in rows),
                          "verified": sum(r[label]["verified"] for r in rows)}
    summary["median_cpu_ratio"] = statistics.median(r[args.label_b]["cpu_s"] / r[args.label_a]["cpu_s"] for r in rows)
    both = [r for r in rows if r[args.label_a]["feasible"] and r[args.label_b]["feasible"]]
    if both:
        summary["median_min_T_ratio"] = statistics.median(r[args.label_b]["min_T"] / r[args.label_a]["min_T"] for r in both)
        summary["median_hv_ratio"] = statistics.median(r["hv_ratio"] for r in both)
        summary["min_hv_ratio"] = min(r["hv_ratio"] for r in both)
    summary["identical_fronts"] = sum(r["same_front"] for r in rows)
    summary["n"] = len(rows)
    print(json.dumps(summary))
    trees = {args.label_a: str(Path(args.tree_a).resolve()), args.label_b: str(Path(args.tree_b).resolve())}
    write_results("bench_queries_pair.py", argv, {"trees": trees, "packages": packages}, summary, rows,
                  args.out_name)
    return 0


if __name__ == "__main__":
    sys.exit(main())
