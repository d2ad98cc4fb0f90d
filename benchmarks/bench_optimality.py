"""How near the optimal-control limit the planner's fronts are: refine "none" against the default.

For every application and seed, ``plan(app, seed=s, refine=mode)`` (the paper's NSGA-II preset, pop
100, 100 generations; then the refinement stage unless ``none``) is compared with the independent
optimal-control reference front of that application (``benchmarks/reference_fronts_ocp/appN.csv``,
its README says how it was computed: direct multiple shooting, CasADi + IPOPT, many starts):

* **min T**: the least travel time of the final front, and its ratio to the reference's;
* **HV ratio**: hypervolume of the final front over the reference's, both normalized by the
  reference front's ideal and nadir, reference point 1.1 (points beyond 1.1 add nothing);
* **effort at equal T**: at every reference point (T_r, E_r) with T_r >= our min T, our effort
  E(T_r) over E_r, with E(T_r) the least effort of our front members with T <= T_r (*attained*:
  a trajectory of the front reaches it) and, for comparison, log-linear interpolation between the
  front's members (*between members*); the median and the worst over the reference points;
* **checks**: how many front members pass the dense re-check (``planner.verify``, 20x denser);
* **edge gap**: the least gap (m) between the footprint and the workspace's edge over every front
  member, each sampled at 4,000 times (``TrajectoryModel.wall_gap``); negative: the footprint crossed
  the edge by that much (``--workspace-edge open`` runs the scenes with an open edge, as before walls
  existed, to measure how far their fronts crossed it);
* **time**: wall and CPU seconds of the whole ``plan`` call (search + refinement), one process; the CPU
  includes the C compiler's when the refinement compiled its derivatives (``compile_cpu``: 0 when
  they were found in the cache, ``refine/native.py``).

Usage::

    python benchmarks/bench_optimality.py                        # app1-app5, seeds 1-3, none + full
    python benchmarks/bench_optimality.py --apps app1 --seeds 1 --modes full --scenes extra
    python benchmarks/bench_optimality.py --modes full,full-m9 --out-name optimality_samples  # 9 NLP samples per span
    python benchmarks/bench_optimality.py --modes full,full-p18-f0 --out-name optimality_fill  # 18 sweep times, no copies

A mode ``full-<settings>`` is ``full`` with ``RefineOptions`` changed: ``m9`` (9 NLP samples per span),
``n1`` (one member of the search's front as a start, not 2),
``p18`` (18 sweep times), ``f0`` (no time-scaled copies; ``f0.05``: a copy every 5 % of T_min),
``k4`` (4 refined spans per search span, not 3), ``d6`` (time laws of degree 6, not 5), ``i200``
(IPOPT's iteration cap 200, not 160),
joined by ``-``.

Writes ``benchmarks/results/optimality.md`` and ``optimality.json`` (full precision; every front).
``--scenes extra`` adds the generality scenes of ``benchmarks/scenes/`` (no reference front: their
ratios are against the reference written by ``benchmarks/ocp_reference.py`` if present).
Pin to one core (``taskset -c 0``) to quote one-core times; the machine is shared, so compare the
modes of one run.
"""
from __future__ import annotations

import argparse
from dataclasses import replace
import os
from pathlib import Path
import statistics
import sys
import time

import numpy as np

from wmr_pymoo.experiments.executor import limit_threads, run_tasks
from wmr_pymoo.output.atomic import atomic_write_text, write_json
from wmr_pymoo.indicators import hypervolume
from wmr_pymoo.planner import plan, verify
from wmr_pymoo.refine import MODES as REFINE_MODES, RefineOptions
from wmr_pymoo.world.scenario import load_scenario

HERE = Path(__file__).resolve().parent
REFERENCE_DIR = HERE / "reference_fronts_ocp"
SCENE_DIR = HERE / "scenes"
RESULTS = HERE / "results"
APPS = ("app1", "app2", "app3", "app4", "app5")


def reference_front(name: str):
    """The reference front (n, 2) of a shipped app or a generality scene, or None."""
    for folder in (REFERENCE_DIR, SCENE_DIR):
        p = folder / f"{name}.csv"
        if p.exists():
            return np.loadtxt(p, delimiter=",", skiprows=1, ndmin=2)
    return None


def compare(F: np.ndarray, ref: np.ndarray) -> dict:
    """min T, HV ratio and effort-at-equal-T ratios of a front F (n, 2) against a reference front."""
    F = F[np.argsort(F[:, 0])]
    ideal, nadir = ref.min(axis=0), ref.max(axis=0)
    spans = bool(np.all(nadir > ideal))  # a one-point reference has no box to normalize by: no HV
    attained, between = [], []
    for T_r, E_r in ref:
        if T_r < F[0, 0]:
            continue
        attained.append(F[F[:, 0] <= T_r, 1].min() / E_r)
        between.append(float(np.exp(np.interp(T_r, F[:, 0], np.log(F[:, 1])))) / E_r)
    stat = lambda v, f: float(f(v)) if v else None
    return {"min_T": float(F[0, 0]), "min_T_ratio": float(F[0, 0] / ref[:, 0].min()),
            "hv_ratio": float(hypervolume(F, ideal, nadir) / hypervolume(ref, ideal, nadir)) if spans else None,
            "effort_ratio_attained_median": stat(attained, statistics.median),
            "effort_ratio_attained_max": stat(attained, max),
            "effort_ratio_between_median": stat(between, statistics.median),
            "effort_ratio_between_max": stat(between, max), "n_reference_points_compared": len(attained)}


#: The settings of a mode ``full-...`` (see the docstring): letter, ``RefineOptions`` field, type.
MODE_SETTINGS = {"m": ("m", int), "n": ("starts", int), "p": ("points", int), "f": ("fill", float),
                 "k": ("factor", int), "d": ("degree", int), "i": ("max_iter", int)}


def mode_options(mode: str):
    """The ``RefineOptions`` of a mode ``full-<settings>``, or None for a plain refine mode."""
    if not mode.startswith("full-"):
        return None
    fields = {}
    for token in mode[len("full-"):].split("-"):
        key, kind = MODE_SETTINGS[token[0]]
        fields[key] = kind(token[1:])
    return RefineOptions(**fields)


def edge_gap(trajectory) -> float:
    """The least gap (m) between a trajectory's footprint and the workspace's edge, at 4,000 times."""
    s = trajectory.sample(n=4000)
    return float(trajectory.model.wall_gap(np.column_stack([s.x, s.y])).min())


def _children_cpu() -> float:
    t = os.times()
    return t.children_user + t.children_system


def run(name: str, seed: int, mode: str, edge: str | None = None) -> dict:
    """One ``plan`` call; ``mode`` is a refine mode, or ``full-<settings>`` (see the docstring);
    ``edge``: the scene's ``workspace_edge`` replaced ("wall" or "open"; None: the scene's own)."""
    options = mode_options(mode)
    scene = load_scenario(name) if edge is None else replace(load_scenario(name), workspace_edge=edge)
    t0, c0, k0 = time.perf_counter(), time.process_time(), _children_cpu()
    r = plan(scene, seed=seed, refine="full" if options is not None else mode, refine_options=options)
    compile_cpu = _children_cpu() - k0  # the C compiler's, when the refinement's derivatives were compiled
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0 + compile_cpu
    checks = [verify(t)["feasible"] for t in r.trajectories]
    gaps = [edge_gap(t) for t in r.trajectories]
    info = r.summary["stages"].get("refine", {})
    rec = {"scene": name, "seed": seed, "mode": mode, "wall": wall, "cpu": cpu, "compile_cpu": compile_cpu,
           "derivatives": info.get("derivatives"), "n_front": len(r.F),
           "n_solves": info.get("n_solves"), "n_copies_kept": info.get("n_copies_kept"),
           "n_checked": int(sum(checks)), "front": r.F.tolist(),
           "edge_gap": min(gaps) if gaps else None, "edge": scene.workspace_edge,
           "wall_rerun": info.get("wall_rerun"),
           "search_time": r.summary["stages"]["search"]["time"],
           "refine_time": info.get("time", 0.0)}
    ref = reference_front(Path(name).stem)  # a shipped name, or a scene file beside its reference
    if ref is not None and len(r.F):
        rec.update(compare(r.F, ref))
    return rec


def _task(item) -> dict:
    name, seed, mode, edge = item
    rec = run(name, seed, mode, edge)
    rec["scene"] = Path(name).stem
    return rec


def fmt(x, spec=".3f"):
    return "–" if x is None else format(x, spec)


def render(records: list, command: str) -> str:
    lines = ["# Optimality of the planner's fronts", "",
             f"Made by `{command}` ({time.strftime('%Y-%m-%d')}); see the script's docstring for every measure.",
             "References: app1–app5, the independent optimal-control fronts of `benchmarks/reference_fronts_ocp/`; "
             "the scenes of `benchmarks/scenes/`, the fronts beside them (`NAME.csv`, made by `benchmarks/ocp_reference.py`).", "",
             "| scene | seed | refine | min T (s) | min T / ref | HV ratio | effort / ref at equal T, attained: median (worst) "
             "| between members: median (worst) | front (checked) | edge gap (m) | wall s | CPU s |",
             "|---|--:|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|"]
    for r in records:
        lines.append(f"| {r['scene']} | {r['seed']} | {r['mode']} | {fmt(r.get('min_T'))} | {fmt(r.get('min_T_ratio'))} "
                     f"| {fmt(r.get('hv_ratio'))} | {fmt(r.get('effort_ratio_attained_median'), '.2f')} "
                     f"({fmt(r.get('effort_ratio_attained_max'), '.2f')}) | "
                     f"{fmt(r.get('effort_ratio_between_median'), '.2f')} ({fmt(r.get('effort_ratio_between_max'), '.2f')}) "
                     f"| {r['n_front']} ({r['n_checked']}) | {fmt(r.get('edge_gap'))} | {r['wall']:.1f} | {r['cpu']:.1f} |")
    lines += ["", "## Medians over seeds", "",
              "| scene | refine | min T / ref | HV ratio | effort / ref, attained (median over points) | CPU s |",
              "|---|---|--:|--:|--:|--:|"]
    groups = {}
    for r in records:
        groups.setdefault((r["scene"], r["mode"]), []).append(r)
    for (scene, mode), rs in groups.items():
        med = lambda k: statistics.median([x[k] for x in rs if x.get(k) is not None]) if any(
            x.get(k) is not None for x in rs) else None
        lines.append(f"| {scene} | {mode} | {fmt(med('min_T_ratio'))} | {fmt(med('hv_ratio'))} "
                     f"| {fmt(med('effort_ratio_attained_median'), '.2f')} | {fmt(med('cpu'), '.1f')} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--apps", default=",".join(APPS))
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--modes", default="none,full")
    ap.add_argument("--scenes", default="", help="'extra': also the scenes of benchmarks/scenes/*.toml")
    ap.add_argument("--out-name", default="optimality")
    ap.add_argument("--workspace-edge", choices=("wall", "open"), default=None,
                    help="every scene's workspace_edge replaced (default: the scene's own)")
    ap.add_argument("--workers", type=int, default=0,
                    help="0 (default): the runs one after the other in this process; N: on N worker processes "
                         "(wmr_pymoo.experiments.executor; each run stays on one core, its CPU time is its own)")
    args = ap.parse_args(argv)
    names = [a for a in args.apps.split(",") if a]
    if args.scenes == "extra":
        names += [str(p) for p in sorted(SCENE_DIR.glob("*.toml"))]
    modes = args.modes.split(",")
    for mode in modes:  # every mode is read before any run: one line naming the bad one
        try:
            if mode_options(mode) is None and mode not in REFINE_MODES:
                raise ValueError("not a refine mode")
        except (KeyError, ValueError, IndexError) as exc:
            settings = ", ".join(f"{key}<{'int' if kind is int else 'number'}>" for key, (_, kind) in MODE_SETTINGS.items())
            ap.error(f"--modes: {mode!r} is not none, retime, full or full-<settings> "
                     f"(settings {settings}, joined by '-'): {exc}")
    items = [(name, seed, mode, args.workspace_edge) for name in names for seed in range(1, args.seeds + 1)
             for mode in modes]
    done = {}
    if args.workers:
        limit_threads()
    for item, rec, error in run_tasks(_task, items, workers=args.workers):
        if error is not None:
            raise error
        done[item] = rec
        print(f"{rec['scene']} seed {rec['seed']} {rec['mode']}: min T {fmt(rec.get('min_T'))} HV {fmt(rec.get('hv_ratio'))} "
              f"effort {fmt(rec.get('effort_ratio_attained_median'), '.2f')} cpu {rec['cpu']:.1f}s "
              f"edge gap {fmt(rec.get('edge_gap'), '.4f')} m", flush=True)
    write_results("bench_optimality.py", argv, args.out_name, [done[item] for item in items], render)
    return 0


def write_results(script: str, argv, out_name: str, records: list, render) -> None:
    """benchmarks/results/OUT_NAME.json (the command that made it and the records) and OUT_NAME.md
    (``render(records, command)``), for this script and the others that write their records so."""
    command = (f"python benchmarks/{script} " + " ".join(argv if argv is not None else sys.argv[1:])).strip()
    RESULTS.mkdir(exist_ok=True)
    write_json(RESULTS / f"{out_name}.json", {"command": command, "records": records})
    atomic_write_text(RESULTS / f"{out_name}.md", render(records, command))


if __name__ == "__main__":
    sys.exit(main())
