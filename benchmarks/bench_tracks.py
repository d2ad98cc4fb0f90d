"""Cost of obstacle tracks (issue 34 item 3): the search's evaluation and the refinement NLP's solve
with moving obstacles given as 1,000-sample tracks, against the same obstacles at constant velocity.

Usage::

    python benchmarks/bench_tracks.py --out benchmarks/results/tracks_bench.json
    python benchmarks/bench_tracks.py --samples 1000 --repeats 7 --nlp-repeats 3

The scene is app4 (three moving obstacles: two discs and a square).  Its tracked twin replaces each
velocity by a track sampled from it at ``--samples`` times over [-1, 80] s (the scene's longest
travel time is 56 s), evenly spaced ("track") or with each time moved by up to 30 % of the spacing
("jittered", as recorded stamps are; the NLP's lookup is then a bisection instead of an index): the
same motion, so all evaluate the same pairs and the ratio is the price of the interpolation alone
(tests/world/test_tracks.py: their G agree to 1e-12).  Both between-samples
rules are timed (app4 pins ``margin``; ``adaptive`` is a new scene's default and queries more points).

* **Search**: the populations of one NSGA-II search on app4 (pop 100, 100 generations, seed 1, every
  10th generation's, 10 populations), each evaluated by ``WMRProblem._evaluate`` of both problems,
  alternated, ``--repeats`` times; median of the total per problem, in us per trajectory.
* **NLP**: ``TrajectoryNLP.solve("min_effort")`` at 1.3 times the straight line's time, cold from the
  straight line, on app4 with both obstacle forms (derivatives compiled first, outside the timing),
  alternated, ``--nlp-repeats`` times; median wall time and IPOPT's iterations.

The machine is shared: compare the figures of one run only (they are measured side by side).
"""
from __future__ import annotations

import argparse
from dataclasses import replace
import os
import platform
import statistics
import time

import numpy as np

from wmr_pymoo.output.atomic import write_json
from wmr_pymoo.planner import plan
from wmr_pymoo.problems.wmr import WMRProblem
from wmr_pymoo.world.scenario import load_scenario
from wmr_pymoo.world.tracks import ObstacleTrack


def tracked_twin(scene, n_samples: int, jitter: float = 0.0):
    """The scene with every velocity replaced by a track of ``n_samples`` samples of it over [-1, 80] s:
    evenly spaced, or each inner time moved by up to ``jitter`` of the spacing (seeded), as recorded
    stamps are."""
    t = np.linspace(-1.0, 80.0, n_samples)
    if jitter:
        t[1:-1] += np.random.default_rng(0).uniform(-jitter, jitter, n_samples - 2) * (t[1] - t[0])
    obstacles = []
    for ob in scene.obstacles:
        if not ob.moving:
            obstacles.append(ob)
            continue
        ref = ob.center if ob.kind == "circle" else ob.vertices.mean(axis=0)
        track = ObstacleTrack(t, ref + t[:, None] * ob.velocity, source=f"{ob.name} sampled")
        obstacles.append(replace(ob, velocity=np.zeros(2), track=track))
    return replace(scene, obstacles=tuple(obstacles))


def visited_populations(scene, every: int = 10) -> list:
    pops = []

    def keep(algorithm):
        if algorithm.n_gen % every == 1:
            pops.append(algorithm.pop.get("X").copy())

    plan(scene, seed=1, refine="none", callback=keep)
    return pops


def eval_times(problems: dict, pops: list, repeats: int) -> dict:
    times = {name: [] for name in problems}
    for _ in range(repeats):
        for name, problem in problems.items():
            t0 = time.perf_counter()
            for X in pops:
                problem._evaluate(X, {})
            times[name].append(time.perf_counter() - t0)
    n = sum(len(X) for X in pops)
    return {name: {"median_us_per_trajectory": statistics.median(ts) / n * 1e6,
                   "all_s": ts} for name, ts in times.items()}


def nlp_times(scenes: dict, repeats: int) -> dict:
    from wmr_pymoo.refine.nlp import TrajectoryNLP
    from wmr_pymoo.refine.starts import straight_line, straight_line_time
    out, nlps = {}, {}
    for name, scene in scenes.items():
        nlp = TrajectoryNLP(scene, scene.segments, scene.weights, m=13)
        start = straight_line(scene, 1, 1.3 * straight_line_time(scene))
        nlp.solve("min_effort", start.ctrl, start.law, T=start.law.T)  # compiles the derivatives: not timed
        nlps[name] = (nlp, start)
        out[name] = {"wall_s": [], "iterations": [], "compiled": bool(nlp.compiled)}
    for _ in range(repeats):
        for name, (nlp, start) in nlps.items():
            t0 = time.perf_counter()
            sol = nlp.solve("min_effort", start.ctrl, start.law, T=start.law.T)
            out[name]["wall_s"].append(time.perf_counter() - t0)
            out[name]["iterations"].append(int(sol.iterations))
            out[name]["success"] = bool(sol.success)
            out[name]["x"] = sol.x
    for name in out:
        out[name]["median_s"] = statistics.median(out[name]["wall_s"])
    # the same problem: the two solutions agree (to IPOPT's path from values equal to rounding)
    x = {name: out[name].pop("x") for name in out}
    out["max_abs_x_difference"] = {name: float(np.max(np.abs(x[name] - x["velocity"]))) for name in x
                                   if name != "velocity"}
    return out


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=1000, help="samples per obstacle track (default 1000)")
    ap.add_argument("--repeats", type=int, default=7, help="evaluations of the populations per problem")
    ap.add_argument("--nlp-repeats", type=int, default=3, help="NLP solves per scene (0: none)")
    ap.add_argument("--out", default=None, help="write the results as JSON")
    args = ap.parse_args(argv)
    base = load_scenario("app4")
    twins = {"track": tracked_twin(base, args.samples), "jittered": tracked_twin(base, args.samples, 0.3)}
    pops = visited_populations(base)
    result = {"scene": "app4", "samples_per_track": args.samples, "populations": len(pops),
              "trajectories": int(sum(len(X) for X in pops)), "machine": platform.machine(),
              "cpus": os.cpu_count(), "search": {}, "nlp": {}}
    print(f"search: {result['trajectories']} trajectories of app4, {args.samples} samples per track, "
          f"median of {args.repeats}")
    for mode in ("margin", "adaptive"):
        problems = {"velocity": WMRProblem(replace(base, between_samples=mode)),
                    **{name: WMRProblem(replace(twin, between_samples=mode)) for name, twin in twins.items()}}
        t = eval_times(problems, pops, args.repeats)
        ratios = {name: t[name]["median_us_per_trajectory"] / t["velocity"]["median_us_per_trajectory"]
                  for name in twins}
        result["search"][mode] = {**t, "ratio": ratios}
        print(f"  {mode:8s}: " + ", ".join(f"{name} {v['median_us_per_trajectory']:.1f} us" for name, v in t.items())
              + " per trajectory; ratios " + ", ".join(f"{k} {v:.3f}" for k, v in ratios.items()), flush=True)
    if args.nlp_repeats > 0:
        t = nlp_times({"velocity": base, **twins}, args.nlp_repeats)
        ratios = {name: t[name]["median_s"] / t["velocity"]["median_s"] for name in twins}
        per_iteration = {name: (t[name]["median_s"] / statistics.median(t[name]["iterations"]))
                         / (t["velocity"]["median_s"] / statistics.median(t["velocity"]["iterations"])) for name in twins}
        result["nlp"] = {**t, "ratio": ratios, "ratio_per_iteration": per_iteration}
        print(f"nlp (min effort from the straight line, median of {args.nlp_repeats}): " + ", ".join(
            f"{name} {t[name]['median_s']:.3f} s ({t[name]['iterations']} iterations)" for name in ("velocity", *twins))
            + "; ratios " + ", ".join(f"{k} {v:.3f} ({per_iteration[k]:.3f} per iteration)" for k, v in ratios.items())
            + "; solutions differ by " + ", ".join(f"{k} {t['max_abs_x_difference'][k]:.3g}" for k in twins))
    if args.out:
        write_json(args.out, result)
    return result


if __name__ == "__main__":
    main()
