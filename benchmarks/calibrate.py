"""Calibration check of the shipped scenarios: min travel time at the paper's NSGA-II budget
(seeds 1-3) against the paper's F_min, and feasibility of the short test run (50 x 50).

Usage: python benchmarks/calibrate.py [app1 app2 ...]

The 30 runs go to the package's executor (a local Dask cluster of two worker processes).
"""
import sys

import numpy as np
from pymoo.optimize import minimize

from wmr_pymoo.algorithms.presets import PAPER_N_GEN, PAPER_POP_SIZE
from wmr_pymoo.algorithms.registry import make_preset
from wmr_pymoo.experiments.executor import run_tasks
from wmr_pymoo.problems.wmr import WMRProblem

PAPER = {"app1": 20.7, "app2": 121.2, "app3": 126.5, "app4": 36.4, "app5": 20.2}


def min_T(job):
    app, seed, pop, n_gen = job
    problem = WMRProblem(app)
    res = minimize(problem, make_preset("nsga2", pop_size=pop), ("n_gen", n_gen), seed=seed)
    if res.F is None:
        return None, ""
    F, G = np.atleast_2d(res.F), np.atleast_2d(res.G)
    i = int(np.argmin(F[:, 0]))
    active = ", ".join(f"{n} {g:+.3f}" for n, g in zip(problem.constraint_names, G[i]) if g > -0.05)
    return float(F[i, 0]), active


if __name__ == "__main__":
    apps = sys.argv[1:] or list(PAPER)
    jobs = [(a, s, PAPER_POP_SIZE, PAPER_N_GEN) for a in apps for s in (1, 2, 3)] + [(a, s, 50, 50) for a in apps for s in (1, 2, 3)]
    done = {}
    for job, result, err in run_tasks(min_T, jobs, workers=2):
        if err is not None:
            raise RuntimeError(f"run {job} failed") from err
        done[job] = result
    out = [(job, *done[job]) for job in jobs]  # in job order
    for a in apps:
        full = [(j[1], T, act) for j, T, act in out if j[0] == a and j[2] == 100]
        short = [T for j, T, act in out if j[0] == a and j[2] == 50]
        Ts = [T for _, T, _ in full if T is not None]
        med = np.median(Ts) if len(Ts) == 3 else float("nan")
        print(f"{a}: median {med:.1f} s  min {min(Ts, default=np.nan):.1f}  max {max(Ts, default=np.nan):.1f}  "
              f"paper {PAPER[a]}  ratio {med / PAPER[a]:.2f}  short-run feasible {sum(T is not None for T in short)}/3")
        for s, T, act in full:
            print(f"    seed {s}: T = {T if T is None else round(T, 2)}  active: {act}")
