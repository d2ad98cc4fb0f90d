"""Per-generation optimizer overhead of HMODE versus pymoo's NSGA-II.

Overhead = wall time of a run minus the time spent inside the problem's
``_evaluate`` (i.e. everything the algorithm and pymoo's machinery do: mating,
survival, bookkeeping), divided by the number of generations.  Both algorithms run
on the same problem, population size, generation count and seeds; the runs are
interleaved (HMODE, NSGA-II, HMODE, ...) so that machine load affects both alike, and
the medians over the repeats are reported.

Usage::

    python benchmarks/bench_hmode_overhead.py                      # ZDT1, pop 100
    python benchmarks/bench_hmode_overhead.py --problem bnh --pop-size 100 --n-gen 200
    python benchmarks/bench_hmode_overhead.py --problem mw1 --repeats 9 --max-ratio 1.1

The exit status is 1 if ``--max-ratio`` is given and the HMODE/NSGA-II overhead ratio
exceeds it.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.optimize import minimize
from pymoo.problems import get_problem

from wmr_pymoo.algorithms import HMODE
from wmr_pymoo.problems.wrapper import TimedProblem


def measure(make_algorithm, problem_name, n_gen, seed, problem_kwargs):
    problem = TimedProblem(get_problem(problem_name, **problem_kwargs))  # times the wrapped _evaluate
    t0 = time.perf_counter()
    minimize(problem, make_algorithm(), ("n_gen", n_gen), seed=seed)
    total = time.perf_counter() - t0
    return total, problem.eval_time, (total - problem.eval_time) / n_gen


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", default="zdt1", help="pymoo problem name (get_problem)")
    ap.add_argument("--n-var", type=int, default=None, help="n_var passed to get_problem")
    ap.add_argument("--pop-size", type=int, default=100)
    ap.add_argument("--n-gen", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--CR", type=float, default=0.95, help="HMODE crossover constant")
    ap.add_argument("--max-ratio", type=float, default=None,
                    help="fail (exit 1) if HMODE/NSGA-II overhead ratio exceeds this")
    args = ap.parse_args(argv)

    pkw = {} if args.n_var is None else {"n_var": args.n_var}
    algos = {
        "HMODE": lambda: HMODE(pop_size=args.pop_size, CR=args.CR),
        "NSGA2": lambda: NSGA2(pop_size=args.pop_size),
    }
    # warm-up (imports, caches)
    for make in algos.values():
        measure(make, args.problem, 5, 0, pkw)

    rows = {k: [] for k in algos}
    for rep in range(args.repeats):
        for name, make in algos.items():
            rows[name].append(measure(make, args.problem, args.n_gen, rep + 1, pkw))

    print(f"problem={args.problem} pop_size={args.pop_size} n_gen={args.n_gen} "
          f"repeats={args.repeats} (medians)")
    print(f"{'algorithm':<10} {'total [s]':>10} {'eval [s]':>10} {'overhead/gen [ms]':>18}")
    med = {}
    for name, r in rows.items():
        tot = statistics.median(x[0] for x in r)
        ev = statistics.median(x[1] for x in r)
        ov = statistics.median(x[2] for x in r)
        med[name] = ov
        print(f"{name:<10} {tot:>10.3f} {ev:>10.3f} {ov * 1e3:>18.3f}")
    ratio = med["HMODE"] / med["NSGA2"]
    print(f"overhead ratio HMODE/NSGA2 = {ratio:.3f}")
    if args.max_ratio is not None and ratio > args.max_ratio:
        print(f"FAIL: ratio {ratio:.3f} > {args.max_ratio}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
