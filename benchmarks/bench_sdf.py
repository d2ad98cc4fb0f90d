"""Default ``wmr-plan run`` on SLAM-like maps (examples/maps/make_arena.py), one tree or another, cold and warm.

Usage::

    python benchmarks/bench_sdf.py --scenes arena_1,arena_2 --out benchmarks/results/sdf_maps.json
    python benchmarks/bench_sdf.py --tree /work/main --scenes arena_1 --runs cold --label main ...
    python benchmarks/bench_sdf.py --scenes warehouse_1 --maps-dir /tmp/maps   # generated there first
    python benchmarks/bench_sdf.py --scenes warehouse_1 --maps-dir /tmp/maps --seed 2  # the search's seed 2

Each run is ``wmr-plan run SCENE`` at default settings in a child process of the tree ``--tree`` (put
first on ``PYTHONPATH``; the child must import that tree), timed by ``/usr/bin/time``: wall time, CPU
time (user + system: "of one core" when the run is single-threaded), peak memory (maximum resident
set), and from the run's ``summary.json`` the search's and the refinement's times, the compile time,
the number of NLP solves, the fastest trajectory and the dense check.  ``cold``: a fresh compile
cache (``WMR_PYMOO_CACHE``), so the run compiles its NLP; ``warm``: the same cache again (after the
first compile).  The scenes of one map share the cache: the second goal's ``time_compile`` says
whether it compiled (a cache hit takes milliseconds).

With ``summary.json``'s ``route_bound`` (a feasible run on a static map): the shortest route's length,
its rest-to-rest time at the straight-line limits and the gap of the run's fastest trajectory to it
(issue 32 item 6: within 10 % where turning is not the limit); ``segments`` is the scene's count
(``path.segments = "auto"``: ``world.routes.auto_segments``).  ``--summary`` prints a table of the
records of a results file.

The machine is shared: compare figures from one run only; do not run two benchmarks at once.
"""
from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import shutil
import subprocess
import sys
import tempfile

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
CHILD = "import sys; from wmr_pymoo.cli import main; sys.exit(main(sys.argv[1:]))"


def ensure_maps(maps_dir: Path, scenes) -> None:
    """Generate the maps the scenes need into ``maps_dir`` (the arena is committed in examples/maps)."""
    for name in {s.rsplit("_", 1)[0] for s in scenes} & {"arena", "warehouse"}:
        if not (maps_dir / f"{name}.yaml").exists():
            subprocess.run([sys.executable, str(ROOT / "examples/maps/make_arena.py"), "--map", name, "--out",
                            str(maps_dir)], check=True)


def one_run(tree: str, scene: Path, out: Path, cache: Path, timeout: float, seed: int | None = None) -> dict:
    env = dict(os.environ, PYTHONPATH=tree, WMR_PYMOO_CACHE=str(cache), OMP_NUM_THREADS="1",
               OPENBLAS_NUM_THREADS="1")
    with tempfile.NamedTemporaryFile("r", suffix=".time") as tf:
        cmd = ["/usr/bin/time", "-o", tf.name, "-f", "%e %U %S %M", sys.executable, "-c", CHILD, "run", str(scene),
               "--out", str(out)] + ([] if seed is None else ["--seed", str(seed)])
        try:
            res = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout, cwd="/")
        except subprocess.TimeoutExpired:
            return {"timeout_s": timeout}
        wall, user, system, rss = tf.read().split()[-4:]
    rec = {"returncode": res.returncode, "wall_s": float(wall), "cpu_s": float(user) + float(system),
           "peak_rss_mb": int(rss) / 1024.0, "last_line": res.stdout.strip().splitlines()[-1] if res.stdout else ""}
    summary = out / "summary.json"
    if summary.exists():
        s = json.loads(summary.read_text())
        st = s.get("stages", {})
        ref = st.get("refine", {})
        rec.update({"search_s": st.get("search", {}).get("time"), "search_feasible": st.get("search", {}).get("n_feasible"),
                    "refine_s": ref.get("time"), "time_compile": ref.get("time_compile"),
                    "n_solves": ref.get("n_solves"), "nlp_pieces": ref.get("nlp_pieces"),
                    "nlp_fields": ref.get("nlp_fields"), "n_failed_final_check": ref.get("n_failed_final_check"),
                    "fastest_T": min((f[0] for f in ref.get("front", [])), default=None),
                    "segments": json.loads((out / "scene.json").read_text())["path"]["segments"]
                    if (out / "scene.json").exists() else None})
        bound = s.get("route_bound")  # the run's own optimality gap on its fastest trajectory
        if bound:
            rec.update({"route_length": bound["route_length"], "route_bound_s": bound["time"],
                        "run_fastest_T": bound["fastest_T"], "gap": bound["gap"]})
    rec["dense_check_passed"] = "dense re-check passed" in res.stdout
    return rec


def summary_table(results: dict) -> str:
    """A markdown table of a results file: per tree, scene and run, the segments, CPU, wall, peak
    memory, fastest T, the route bound and the gap."""
    def f(v, fmt):
        return "" if v is None else format(v, fmt)

    def check(r):
        if r.get("dense_check_passed"):
            return "passed"
        return "no feasible member" if r.get("returncode") == 3 else str(r.get("returncode", r.get("timeout_s")))
    rows = ["| tree | scene | run | segments | CPU s | wall s | peak MB | dense check | fastest T s | route m | "
            "bound s | gap |", "|---|---|---|--:|--:|--:|--:|---|--:|--:|--:|--:|"]
    for label, scenes in results.items():
        for scene, runs in scenes.items() if isinstance(scenes, dict) else ():
            for run, r in runs.items() if isinstance(runs, dict) else ():
                gap = "" if r.get("gap") is None else format(100 * r["gap"], "+.1f") + " %"
                rows.append(f"| {label} | {scene} | {run} | {r.get('segments', '')} | {f(r.get('cpu_s'), '.1f')} | "
                            f"{f(r.get('wall_s'), '.1f')} | {f(r.get('peak_rss_mb'), '.0f')} | {check(r)} | "
                            f"{f(r.get('fastest_T'), '.2f')} | {f(r.get('route_length'), '.2f')} | "
                            f"{f(r.get('route_bound_s'), '.2f')} | {gap} |")
    return "\n".join(rows)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tree", default=str(ROOT))
    ap.add_argument("--label", default=None, help="name of the tree in the results (default: its folder)")
    ap.add_argument("--scenes", default="arena_1,arena_2")
    ap.add_argument("--runs", default="cold,warm")
    ap.add_argument("--maps-dir", default=str(ROOT / "examples/maps"))
    ap.add_argument("--timeout", type=float, default=3600.0)
    ap.add_argument("--seed", type=int, default=None, help="the runs' --seed (default: wmr-plan run's); the "
                    "records go under SCENE@SEED")
    ap.add_argument("--out", default=None, help="JSON file (results are added to it)")
    ap.add_argument("--keep", default=None, help="folder: each run's front.csv, summary.json and scene.json "
                    "are copied to KEEP/LABEL/SCENE_RUN/ (to compare fronts: benchmarks/compare_fronts.py)")
    ap.add_argument("--summary", action="store_true", help="print the table of --out's records and stop")
    args = ap.parse_args(argv)
    if args.summary:
        print(summary_table(json.loads(Path(args.out).read_text())))
        return
    scenes = args.scenes.split(",")
    maps_dir = Path(args.maps_dir)
    ensure_maps(maps_dir, scenes)
    label = args.label or Path(args.tree).name
    work = Path(tempfile.mkdtemp(prefix="bench_sdf_"))
    results = json.loads(Path(args.out).read_text()) if args.out and Path(args.out).exists() else {}
    caches = {}
    try:
        for scene in scenes:
            mp = scene.rsplit("_", 1)[0]
            cache = caches.setdefault(mp, work / f"cache_{mp}")  # one cache per map: goals share it
            for run in args.runs.split(","):
                if run == "cold" and cache.exists() and scene == scenes[0]:
                    shutil.rmtree(cache)
                rec = one_run(args.tree, maps_dir / f"{scene}.toml", work / f"{scene}_{run}", cache, args.timeout,
                              args.seed)
                key = scene if args.seed is None else f"{scene}@{args.seed}"
                results.setdefault(label, {}).setdefault(key, {})[run] = rec
                if args.keep:
                    kept = Path(args.keep) / label / f"{key}_{run}"
                    kept.mkdir(parents=True, exist_ok=True)
                    for name in ("front.csv", "summary.json", "scene.json"):
                        if (work / f"{scene}_{run}" / name).exists():
                            shutil.copy2(work / f"{scene}_{run}" / name, kept / name)
                print(label, scene, run, json.dumps(rec), flush=True)
                if args.out:
                    Path(args.out).write_text(json.dumps(results, indent=1))
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
