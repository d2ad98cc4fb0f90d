"""Evaluations per second of WMRProblem for a population of 100 on each application.

Usage: python benchmarks/bench_eval.py [--repeats 15] [--pop 100] [--apps app1,app3]

Reports, per application, the median over repeats of the rate for one vectorized evaluation of
the population (fcl clearance included), and the share of it spent in the clearance.  Pin it to one
core with ``taskset -c 0`` to quote a one-core figure; the machine is shared, so compare figures
from one run only.
"""
from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from wmr_pymoo.problems.wmr import WMRProblem
from wmr_pymoo.operators.sampling import corridor_sample


def population(problem, n, seed=0):
    """Half corridor samples (what the optimizer works on), half uniform in the bounds."""
    sc = problem.scene
    rng = np.random.default_rng(seed)
    a = corridor_sample(n - n // 2, sc.start, sc.goal, problem.model.n_free,
                        0.4 * float(np.linalg.norm(sc.goal - sc.start)), problem.xl, problem.xu, sc.segments, rng)
    b = rng.uniform(problem.xl, problem.xu, (n // 2, problem.n_var))
    return np.vstack([a, b])


def measure(app: str, pop: int, repeats: int) -> dict:
    p = WMRProblem(app)
    X = population(p, pop)
    p.evaluate(X)  # warm-up
    rates, clear_share = [], []
    m = p.model
    for _ in range(repeats):
        t0 = time.perf_counter()
        p.evaluate(X, return_values_of=["F", "G"])
        dt = time.perf_counter() - t0
        rates.append(pop / dt)
        b = m.sample(X)
        t1 = time.perf_counter()
        m.clearance_G(b)
        clear_share.append((time.perf_counter() - t1) / dt)
    return {"app": app, "n_obstacles": len(p.scene.obstacles), "evals_per_s": statistics.median(rates),
            "min": min(rates), "max": max(rates), "clearance_share": statistics.median(clear_share)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--pop", type=int, default=100)
    ap.add_argument("--apps", default="app1,app2,app3,app4,app5")
    args = ap.parse_args(argv)
    print(f"population {args.pop}, {args.repeats} repeats, median (min-max) evaluations per second")
    print(f"{'app':6s} {'obst':>4s} {'evals/s':>9s} {'min':>9s} {'max':>9s} {'fcl share':>9s}")
    for app in args.apps.split(","):
        r = measure(app, args.pop, args.repeats)
        print(f"{r['app']:6s} {r['n_obstacles']:4d} {r['evals_per_s']:9.0f} {r['min']:9.0f} {r['max']:9.0f} "
              f"{r['clearance_share']:9.0%}")


if __name__ == "__main__":
    main()
