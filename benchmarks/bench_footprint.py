"""Oriented footprints (issue 33 item 3): the rectangular-corridor target and what the polygon costs.

**Target.** ``examples/scenes/rectangular_corridor.toml``: a 0.6 x 0.3 m robot through a 0.4 m corridor,
narrower than its circumscribed disc (0.671 m across) but wider than the robot.  For every seed,
``plan(scene, seed=s)`` at the default settings (NSGA-II preset, pop 100, 100 generations, then the
refinement): success (a feasible front, every written trajectory passing ``verify``), the least
exact clearance over every written trajectory (fcl's oriented prism against each wall at every
sample of the dense re-check's grid, ``verification.margins``), the front's size, min T, and the wall
and CPU seconds of ``plan``.  As a control, the same scene planned as the robot's circumscribed disc
(footprint removed, radius rho), search only: how many of the population are feasible (none can be).

**Cost.** The search's evaluation (``TrajectoryModel.evaluate`` of one population of 100 from the
scene's own initial sampling) with the polygon and with the disc of the same circumscribed radius,
on the corridor scene and on app1 and app3 with a square footprint inscribed in the paper's disc
(side 0.16 sqrt 2 m, rho = 0.16 m, the disc's radius): the median of ``--repeats`` evaluations each,
interleaved (disc, polygon, disc, ...) so that the shared machine's load falls on both alike.

Usage::

    python benchmarks/bench_footprint.py [--seeds 3] [--repeats 11] [--skip-plans]

Writes ``benchmarks/results/footprint.json`` (full precision) and ``footprint.md``.
"""
from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path
import statistics
import time

import numpy as np

from wmr_pymoo.operators.choice import DefaultSampling
from wmr_pymoo.output.atomic import atomic_write_text, write_json
from wmr_pymoo.planner import plan, verify
from wmr_pymoo.problems.wmr import WMRProblem
from wmr_pymoo.trajectory import TrajectoryModel
from wmr_pymoo.trajectory.verification import margins
from wmr_pymoo.world.scenario import load_scenario

HERE = Path(__file__).resolve().parent
SCENE = HERE.parent / "examples" / "scenes" / "rectangular_corridor.toml"
RESULTS = HERE / "results"


def as_disc(scene):
    """The scene with the robot planned as its circumscribed disc (radius rho, no footprint)."""
    return replace(scene, robot=replace(scene.robot, footprint=None))


def with_square(scene):
    """The scene with a square footprint inscribed in the robot's disc (rho = the disc's radius)."""
    a = scene.robot.radius / np.sqrt(2.0)
    return replace(scene, robot=replace(scene.robot, footprint=((-a, -a), (a, -a), (a, a), (-a, a))))


def target_run(scene, seed: int) -> dict:
    t0, c0 = time.perf_counter(), time.process_time()
    res = plan(scene, seed=seed)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    checks = [verify(tr)["feasible"] for tr in res.trajectories]
    least = [min(v["clearance"] for k, v in margins(tr).items() if k.startswith("clearance")) for tr in res.trajectories]
    return {"seed": seed, "feasible": bool(res.feasible), "n_front": len(res.trajectories),
            "n_verified": int(sum(checks)), "success": bool(res.feasible and all(checks) and min(least) >= 0.0),
            "min_exact_clearance_m": float(min(least)), "min_T_s": float(np.min(res.F[:, 0])),
            "search_min_T_s": float(np.min(np.asarray(res.summary["stages"]["search"]["front"])[:, 0])),
            "wall_s": wall, "cpu_s": cpu}


def disc_control(scene, seed: int) -> dict:
    res = plan(as_disc(scene), seed=seed, refine="none")
    return {"seed": seed, "feasible": bool(res.feasible),
            "n_feasible_population": int(res.summary["stages"]["search"]["n_feasible"])}


def eval_cost(name: str, polygon_scene, disc_scene, repeats: int) -> dict:
    problem = WMRProblem(polygon_scene)
    X = DefaultSampling()._do(problem, 100, random_state=np.random.default_rng(0))
    X = np.asarray(getattr(X, "get", lambda _: X)("X") if not isinstance(X, np.ndarray) else X, dtype=float)
    models = {"disc": TrajectoryModel(disc_scene), "polygon": TrajectoryModel(polygon_scene)}
    times = {k: [] for k in models}
    for m in models.values():
        m.evaluate(X)  # warm-up
    for _ in range(repeats):
        for k, m in models.items():
            t0 = time.perf_counter()
            m.evaluate(X)
            times[k].append(time.perf_counter() - t0)
    med = {k: statistics.median(v) for k, v in times.items()}
    return {"scene": name, "n_pop": int(len(X)), "repeats": repeats, "disc_median_s": med["disc"],
            "polygon_median_s": med["polygon"], "ratio": med["polygon"] / med["disc"], "times_s": times}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--repeats", type=int, default=11)
    ap.add_argument("--skip-plans", action="store_true", help="only the evaluation cost")
    args = ap.parse_args(argv)
    scene = load_scenario(SCENE)
    out = {"scene": str(SCENE.relative_to(HERE.parent)), "footprint": [list(p) for p in scene.robot.footprint],
           "rho_m": float(scene.robot.radius)}
    costs = [eval_cost("rectangular_corridor", scene, as_disc(scene), args.repeats)]
    for app in ("app1", "app3"):
        shipped = load_scenario(app)
        costs.append(eval_cost(f"{app} + inscribed square", with_square(shipped), shipped, args.repeats))
    out["eval_cost"] = costs
    for c in costs:
        print(f"cost {c['scene']}: disc {1e3 * c['disc_median_s']:.1f} ms, polygon {1e3 * c['polygon_median_s']:.1f} ms "
              f"(x{c['ratio']:.2f})", flush=True)
    if not args.skip_plans:
        out["target"] = []
        for s in range(1, args.seeds + 1):
            r = target_run(scene, s)
            out["target"].append(r)
            print(f"target seed {s}: success {r['success']}, {r['n_verified']}/{r['n_front']} verified, least exact "
                  f"clearance {r['min_exact_clearance_m']:.4f} m, min T {r['min_T_s']:.3f} s (search "
                  f"{r['search_min_T_s']:.3f}), wall {r['wall_s']:.1f} s, cpu {r['cpu_s']:.1f} s", flush=True)
        out["disc_control"] = disc_control(scene, 1)
        print(f"disc control: {out['disc_control']}", flush=True)
    RESULTS.mkdir(exist_ok=True)
    write_json(RESULTS / "footprint.json", out)
    lines = ["# Oriented footprints: the rectangular corridor and the cost (`benchmarks/bench_footprint.py`)", ""]
    if "target" in out:
        lines += ["| seed | success | verified | least exact clearance (m) | min T (s) | search min T (s) | wall s | CPU s |",
                  "|--:|---|--:|--:|--:|--:|--:|--:|"]
        lines += [f"| {r['seed']} | {r['success']} | {r['n_verified']}/{r['n_front']} | {r['min_exact_clearance_m']:.4f} | "
                  f"{r['min_T_s']:.3f} | {r['search_min_T_s']:.3f} | {r['wall_s']:.1f} | {r['cpu_s']:.1f} |"
                  for r in out["target"]]
        d = out["disc_control"]
        lines += ["", f"Planned as its circumscribed disc (r = {out['rho_m']:.4f} m), search only, seed {d['seed']}: "
                      f"feasible {d['feasible']}, {d['n_feasible_population']} feasible in the final population.", ""]
    lines += ["| scene | disc (ms) | polygon (ms) | polygon / disc |", "|---|--:|--:|--:|"]
    lines += [f"| {c['scene']} | {1e3 * c['disc_median_s']:.1f} | {1e3 * c['polygon_median_s']:.1f} | {c['ratio']:.2f} |"
              for c in costs]
    lines += ["", f"Medians of {args.repeats} interleaved evaluations of one population of 100 (the scene's initial "
                  "sampling), one process, on a shared machine."]
    atomic_write_text(RESULTS / "footprint.md", "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
