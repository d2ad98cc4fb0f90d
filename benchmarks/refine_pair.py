"""The refinement alone of two trees side by side, from one cached search: each scene's
``benchmarks/nlp_solves.py`` run in a child process of tree A, then of tree B, alternately, ``--rounds``
times, so that both meet the same load; the refinement's CPU time (``time.process_time`` of the child,
as ``nlp_solves.py`` prints it), its solves and its fastest T, and the medians per tree.

Usage::

    python benchmarks/refine_pair.py --tree-a /work/main --tree-b . --rounds 2 \\
        --scene examples/maps/arena_1.toml --scene examples/maps/arena_2.toml --out-name refine_pair_NAME

The search is the default one of ``nlp_solves.py`` (seed 1), run once per scene into ``--cache`` and
shared by both trees, so only the refinement differs.  Writes ``benchmarks/results/<out-name>.json``.
"""
from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import re
import statistics
import subprocess
import sys
import tempfile

ROOT = Path(__file__).resolve().parent.parent
LAST = re.compile(r"refinement: ([0-9.]+) s CPU, ([0-9]+) solves, front T \[([0-9.]+)")


def one(tree: str, scene: str, cache: str) -> dict:
    env = dict(os.environ, PYTHONPATH=str(Path(tree).resolve()), OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    out = subprocess.run([sys.executable, str(Path(tree).resolve() / "benchmarks/nlp_solves.py"), scene,
                          "--cache", cache], env=env, capture_output=True, text=True, check=True).stdout
    cpu, solves, fastest = LAST.search(out).groups()
    return {"cpu_s": float(cpu), "n_solves": int(solves), "fastest_T": float(fastest)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tree-a", required=True)
    ap.add_argument("--tree-b", required=True)
    ap.add_argument("--scene", action="append", required=True)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--cache", default=str(Path(tempfile.gettempdir()) / "wmr_refine_pair"))
    ap.add_argument("--out-name", required=True)
    args = ap.parse_args(argv)
    records = {}
    for scene in args.scene:
        scene = str(Path(scene).resolve())
        cache = str(Path(args.cache) / Path(scene).parent.name)
        Path(cache).mkdir(parents=True, exist_ok=True)
        runs = {"a": [], "b": []}
        for _ in range(args.rounds):
            for key, tree in (("a", args.tree_a), ("b", args.tree_b)):
                runs[key].append(one(tree, scene, cache))
                print(scene, key, runs[key][-1], flush=True)
        records[scene] = {k: {"runs": v, "median_cpu_s": statistics.median(r["cpu_s"] for r in v)}
                          for k, v in runs.items()}
        records[scene]["ratio_b_over_a"] = records[scene]["b"]["median_cpu_s"] / records[scene]["a"]["median_cpu_s"]
        print(scene, "median CPU a", records[scene]["a"]["median_cpu_s"], "b", records[scene]["b"]["median_cpu_s"],
              "ratio", round(records[scene]["ratio_b_over_a"], 3), flush=True)
    out = ROOT / "benchmarks/results" / f"{args.out_name}.json"
    out.write_text(json.dumps({"command": " ".join(sys.argv), "tree_a": args.tree_a, "tree_b": args.tree_b,
                               "records": records}, indent=1))


if __name__ == "__main__":
    main()
