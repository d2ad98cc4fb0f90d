"""Every NLP solve of one scene's default refinement, logged: what the diagnosis of issue 32's 100 m
warehouse read (docs/measurements.md, "Long trajectories").

Usage::

    python benchmarks/nlp_solves.py /tmp/wh/warehouse_1.toml [--seed 1] [--cache DIR]

The search runs once at the default settings (NSGA-II preset, 100 x 100, the scene's own sampling)
and its front (or, with none feasible, its least-violating member) is kept in ``--cache`` (one
pickle per scene and seed), so the refinement can be re-run on the same starts.  Then ``refine`` at
the default ``RefineOptions`` with every ``TrajectoryNLP.solve`` printed: the kind, the start's and
the asked travel time, warm or cold, IPOPT's status and iterations, the largest violation of a row
or bound, the travel time found, the shortest and longest span duration and the solve's CPU time.
"""
from __future__ import annotations

import argparse
from pathlib import Path
import pickle
import tempfile
import time

import numpy as np
from pymoo.optimize import minimize

from wmr_pymoo import WMRProblem
from wmr_pymoo.algorithms.registry import make_preset
from wmr_pymoo.refine import sweep
from wmr_pymoo.refine.nlp import solver


def search_front(problem, seed: int, cache: Path):
    """The search's feasible front sorted by T, or its least-violating member; cached."""
    path = cache / f"search_{Path(problem.scene.source or problem.scene.name).stem}_seed{seed}.pkl"
    if path.exists():
        return pickle.loads(path.read_bytes())
    res = minimize(problem, make_preset("nsga2", 100, problem.default_sampling), ("n_gen", 100), seed=seed)
    if res.F is not None:
        feasible = res.opt.get("CV")[:, 0] <= 0
        X, F = res.opt.get("X")[feasible], res.opt.get("F")[feasible]
        order = np.argsort(F[:, 0], kind="stable")
        X, F = X[order], F[order]
    else:
        k = int(np.argmin(res.pop.get("CV")[:, 0]))
        X, F = res.pop.get("X")[k][None], res.pop.get("F")[k][None]
    path.write_bytes(pickle.dumps((X, F)))
    return X, F


def logged(solve):
    """``TrajectoryNLP.solve`` printing one line per solve."""
    def wrapper(self, kind, ctrl, law, T=None, margins=solver.DEFAULT_MARGINS, warm=None, give_up=None):
        t0 = time.process_time()
        sol = solve(self, kind, ctrl, law, T=T, margins=margins, warm=warm, give_up=give_up)
        asked = "-" if T is None else f"{T:.3f}"
        print(f"  {kind:10s} from T {law.T:9.3f} at T {asked:>9s} {'warm' if warm is not None else 'cold'}: "
              f"{sol.status[:36]:36s} {sol.iterations:4d} it, violation {sol.violation:.3g}, T {sol.law.T:.3f}, "
              f"h {sol.law.h.min():.2f}-{sol.law.h.max():.2f} s, {time.process_time() - t0:.2f} s CPU", flush=True)
        return sol
    return wrapper


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--cache", default=str(Path(tempfile.gettempdir()) / "wmr_nlp_solves"))
    args = ap.parse_args(argv)
    cache = Path(args.cache)
    cache.mkdir(parents=True, exist_ok=True)
    problem = WMRProblem(args.scene)
    X, F = search_front(problem, args.seed, cache)
    print(f"search: {len(F)} start member(s), fastest T {F[:, 0].min():.3f} s", flush=True)
    solver.TrajectoryNLP.solve = logged(solver.TrajectoryNLP.solve)
    t0 = time.process_time()
    result = sweep.refine(problem, X, F, sweep.RefineOptions(), progress=print)
    print(f"refinement: {time.process_time() - t0:.1f} s CPU, {result.info['n_solves']} solves, "
          f"front T {np.round(result.F[:, 0], 3).tolist() if len(result.F) else 'none'}")


if __name__ == "__main__":
    main()
