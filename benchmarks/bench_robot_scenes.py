"""The example scenes of real robots at the default settings: every written trajectory within its limits.

For each scene (default: every ``examples/scenes/*.toml``) and seed 1 ... N, exactly what
``wmr-plan run SCENE --seed s`` plans (``planner.plan(scene, seed=s)``: the default search and the
default refinement), then for every written trajectory:

* ``verify`` (the planner's dense re-check: every limit on the dense grid, the clearance between
  samples) -- its ``feasible`` and the worst graded constraint;
* an independent dense look, 20,000 uniform times per trajectory: the peak wheel speed over
  ``robot.wheel_speed_max`` and the peak |omega| over ``limits.omega_max`` (where the scene gives
  them), i.e. the margin to the motor and turn-rate limits the issue asks to state;
* the run's wall time and the front's size, min T and the compromise's T.

This is the check that the TurtleBot3 scene plans at the default settings within its motor limit
(issue 33's target); it was a slow test of 39 s and is measured here instead, where its time does not
fall on every test run.

Usage::

    python benchmarks/bench_robot_scenes.py                     # every example scene, seeds 1..3
    python benchmarks/bench_robot_scenes.py --scenes examples/scenes/turtlebot3_room.toml --seeds 1

Writes ``benchmarks/results/robot_scenes.json`` (``--out-name``) and prints one line per run; exits
1 if any written trajectory fails a check.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
from pathlib import Path
import platform
import sys
import time

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
N_DENSE = 20000


def wheel_and_turn_peaks(trajectory, n: int = N_DENSE) -> tuple:
    """The largest |omega_w| over both wheels and the largest |omega| (rad/s) on n uniform times."""
    s = trajectory.sample(n=n)
    return float(np.maximum(np.abs(s.omega_right), np.abs(s.omega_left)).max()), float(np.abs(s.omega).max())


def run_one(scene: Path, seed: int) -> dict:
    from wmr_pymoo.planner import plan, verify

    t0 = time.perf_counter()
    r = plan(scene, seed=seed)
    wall = time.perf_counter() - t0
    sc = r.problem.scene
    wheel_max, omega_max = sc.robot.wheel_speed_max, sc.limits.omega_max
    members = []
    for t in r.trajectories:
        check = verify(t)
        wheel, omega = wheel_and_turn_peaks(t)
        members.append({"T": float(t.T), "feasible": bool(check["feasible"]),
                        "worst_constraint": float(max(check["constraints"].values())),
                        "wheel_peak": wheel, "omega_peak": omega,
                        "wheel_share": None if wheel_max is None else wheel / wheel_max,
                        "omega_share": None if omega_max is None else omega / omega_max})
    ok = bool(members) and all(m["feasible"] and (m["wheel_share"] is None or m["wheel_share"] <= 1.0)
                               and (m["omega_share"] is None or m["omega_share"] <= 1.0) for m in members)
    shares = [m["wheel_share"] for m in members if m["wheel_share"] is not None]
    return {"scene": str(scene.relative_to(ROOT) if scene.is_relative_to(ROOT) else scene), "seed": seed,
            "wall_s": wall, "n_written": len(members), "ok": ok,
            "min_T": min((m["T"] for m in members), default=None),
            "wheel_speed_max": wheel_max, "omega_max": omega_max,
            "worst_wheel_share": max(shares) if shares else None, "members": members}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", nargs="*", default=None, help="scene files (default: examples/scenes/*.toml)")
    ap.add_argument("--seeds", type=int, default=3, help="seeds 1..N (default 3)")
    ap.add_argument("--out-name", default="robot_scenes")
    args = ap.parse_args(argv)
    scenes = [Path(s).resolve() for s in args.scenes] if args.scenes else sorted((ROOT / "examples" / "scenes").glob("*.toml"))
    for s in scenes:
        if not s.is_file():
            print(f"bench_robot_scenes: --scenes: no such file: {s}", file=sys.stderr)
            return 2
    runs = []
    for scene in scenes:
        for seed in range(1, args.seeds + 1):
            r = run_one(scene, seed)
            runs.append(r)
            share = "—" if r["worst_wheel_share"] is None else f"{r['worst_wheel_share']:.4f}"
            print(f"{r['scene']} seed {seed}: {'ok' if r['ok'] else 'FAILED'}, {r['n_written']} written, "
                  f"min T {r['min_T']:.3f} s, peak wheel speed / limit {share}, {r['wall_s']:.1f} s", flush=True)
    from wmr_pymoo.output.atomic import atomic_write_text

    meta = {"command": " ".join(["python", "benchmarks/bench_robot_scenes.py"] + (argv or sys.argv[1:])),
            "started": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "machine": f"{platform.node()} {platform.machine()}, {platform.python_version()}"}
    out = ROOT / "benchmarks" / "results" / f"{args.out_name}.json"
    atomic_write_text(out, json.dumps({"meta": meta, "runs": runs}, indent=1))
    print(f"wrote {out}")
    return 0 if all(r["ok"] for r in runs) else 1


if __name__ == "__main__":
    sys.exit(main())
