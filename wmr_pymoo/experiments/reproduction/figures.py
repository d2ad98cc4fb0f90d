"""The reproduction's figures: Figures 7-11 (each application's scene with both compromise paths)
and 12-16 (the fronts of every seed), from the median-HV seed of each algorithm."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from wmr_pymoo.experiments.reproduction.runs import ALGOS, LABEL
from wmr_pymoo.problems.wmr import WMRProblem


FIG_PATHS = {"app1": 7, "app2": 8, "app3": 9, "app4": 10, "app5": 11}
FIG_FRONTS = {"app1": 12, "app2": 13, "app3": 14, "app4": 15, "app5": 16}


def median_hv_seed(a: dict, alg: str):
    """Seed of the feasible run with the median HV (lower median for an even count), or None."""
    ms = sorted((m for m in a["metrics"][alg] if m["feasible"]), key=lambda m: (m["hv"], m["seed"]))
    return ms[(len(ms) - 1) // 2]["seed"] if ms else None


def _figure_inputs(a: dict, mains: list, problem) -> tuple:
    paths, best, fronts, highlight, chosen = {}, {}, {}, {}, {}
    for g in ALGOS:
        runs = sorted((r for r in mains if r["algorithm"] == g and len(r["front_F"])), key=lambda r: r["seed"])
        fronts[LABEL[g]] = [r["front_F"] for r in runs]
        k = median_hv_seed(a, g)
        if k is None:
            continue
        i = next(j for j, r in enumerate(runs) if r["seed"] == k)
        c = a["pairs"][k][g]
        paths[LABEL[g]] = problem.trajectory(runs[i]["front_X"][c["index"]]).sample(n=800)
        best[LABEL[g]], highlight[LABEL[g]], chosen[g] = c["F"], i, k
    return paths, best, fronts, highlight, chosen


def make_figures(a: dict, mains: list, out_dir: Path) -> dict:
    """Figure 7-11 (scene with both compromise paths) and 12-16 (fronts) of one application."""
    from wmr_pymoo.viz.files import compromise_paths_figure, fronts_comparison_figure  # matplotlib only here

    app = a["app"]
    problem = WMRProblem(app)
    paths, best, fronts, highlight, chosen = _figure_inputs(a, mains, problem)
    T = max([s.t[-1] for s in paths.values()] or [problem.scene.duration_bounds[1] * problem.scene.segments])
    times = np.linspace(0.0, T, 5)
    seeds = ", ".join(f"{LABEL[g]} seed {k}" for g, k in chosen.items())
    p = compromise_paths_figure(
        problem.scene, paths, out_dir / f"fig{FIG_PATHS[app]:02d}_{app}_paths.png", times=times,
        title=f"Fig. {FIG_PATHS[app]}: {app}, compromise paths of the median-HV runs ({seeds})\n"
              f"moving items and robot positions (dots) at t = {', '.join(f'{t:.1f}' for t in times)} s")
    f = fronts_comparison_figure(
        fronts, out_dir / f"fig{FIG_FRONTS[app]:02d}_{app}_fronts.png", highlight=highlight, best=best,
        title=f"Fig. {FIG_FRONTS[app]}: {app}, feasible fronts of all seeds (thin) and of the median-HV run (bold)")
    return {"paths": p, "fronts": f, "seeds": chosen, "times": times}
