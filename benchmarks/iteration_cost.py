"""What one IPOPT iteration of the refinement costs, and where it goes.

Plans a scene with the default settings and records every NLP solve of the refinement: its
iterations, its CPU time and IPOPT's per-function timing statistics (the Hessian, the Jacobian,
the objective, the rows, the objective's gradient, the iteration callback).  The rest of a solve's
time is IPOPT's own linear algebra (refine/kkt.c, or MUMPS without a compiler).  The number of solves and iterations of a run changes
with the last bits of the derivatives (IPOPT's path through a solve is chaotic), so two versions are
compared by their CPU per iteration, measured side by side::

    python benchmarks/iteration_cost.py app5 2
    python benchmarks/iteration_cost.py app5 2 --json /tmp/app5s2.json   # every solve's record
"""
from __future__ import annotations

import argparse
import collections
import json
import sys
import time

from wmr_pymoo.planner import plan
from wmr_pymoo.refine import nlp as N


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scene")
    ap.add_argument("seed", type=int)
    ap.add_argument("--json", help="write every solve's record here")
    args = ap.parse_args(argv)
    log, solve = [], N.TrajectoryNLP.solve

    def recorded(self, kind, ctrl, law, T=None, margins=N.DEFAULT_MARGINS, warm=None, give_up=None):
        t0 = time.process_time()
        s = solve(self, kind, ctrl, law, T=T, margins=margins, warm=warm, give_up=give_up)
        stats = self._solvers[warm is not None].stats()
        log.append(dict(kind=kind, warm=warm is not None, T=T, iterations=s.iterations, converged=s.converged,
                        success=s.success, status=s.status, cpu=time.process_time() - t0,
                        **{k: v for k, v in stats.items() if k.startswith("t_proc_")}))
        return s

    N.TrajectoryNLP.solve = recorded
    t0 = time.process_time()
    plan(args.scene, seed=args.seed)
    total = time.process_time() - t0
    iterations, cpu = sum(s["iterations"] for s in log), sum(s["cpu"] for s in log)
    parts = collections.Counter()
    for s in log:
        for key in ("nlp_hess_l", "nlp_jac_g", "nlp_f", "nlp_g", "nlp_grad_f", "callback_fun"):
            parts[key] += s.get(f"t_proc_{key}", 0.0)
    print(f"{args.scene} seed {args.seed}: run {total:.1f} s CPU, {len(log)} solves, {iterations} iterations, "
          f"solves {cpu:.1f} s, {1e3 * cpu / max(iterations, 1):.2f} ms per iteration")
    for key, value in parts.items():
        print(f"  {key:14s} {value:6.2f} s  {1e3 * value / max(iterations, 1):5.2f} ms per iteration")
    rest = cpu - sum(parts.values())
    print(f"  {'IPOPT itself':14s} {rest:6.2f} s  {1e3 * rest / max(iterations, 1):5.2f} ms per iteration")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(dict(cpu=total, solves=log), f, indent=0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
