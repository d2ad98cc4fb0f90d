"""Plan one scenario end to end: optimize, pick the compromise, verify, and write the results."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
import time

import numpy as np
from pymoo.optimize import minimize

from wmr_pymoo.algorithms.presets import NSGA2_PAPER, PAPER_N_GEN, PAPER_POP_SIZE
from wmr_pymoo.algorithms.registry import make_preset
from wmr_pymoo.export import write_csv, write_json
from wmr_pymoo.indicators import afmf
from wmr_pymoo.problems.trajectory import TrajectorySamples
from wmr_pymoo.problems.wmr import WMRProblem
from wmr_pymoo.validation import require_int


@dataclass
class PlanResult:
    """Outcome of ``plan``: the front, the chosen solution and the run's facts."""

    problem: WMRProblem
    feasible: bool
    front_X: np.ndarray  # (n, n_var) feasible non-dominated decision vectors (empty if none)
    front_F: np.ndarray  # (n, 2)
    best_x: np.ndarray  # compromise (or least-violating) decision vector
    best_F: np.ndarray
    best_G: np.ndarray
    summary: dict = field(default_factory=dict)
    result: object = None  # pymoo Result


def plan(scenario, algorithm: str = "nsga2", pop_size: int = PAPER_POP_SIZE, n_gen: int = PAPER_N_GEN,
         seed: int = 1, n_samples: int = 100, sampling="corridor", verbose: bool = False,
         callback=None, clearance: str = "auto") -> PlanResult:
    """Optimize a scenario and select the best compromise (highest average fuzzy membership).

    Parameters
    ----------
    scenario : str, path or Scene
    algorithm : {"nsga2", "hmode"}
        The paper preset of that algorithm (``wmr_pymoo.algorithms.registry.PRESETS``).
    pop_size, n_gen, seed : int
    n_samples : int
        Samples per trajectory during optimization.
    clearance : {"auto", "per_obstacle", "worst"}
        Layout of the clearance constraints (see ``WMRProblem``).
    """
    require_int("pop_size", pop_size, 5)
    require_int("n_gen", n_gen, 1)
    problem = WMRProblem(scenario, n_samples=n_samples, clearance=clearance)
    algo = make_preset(algorithm, pop_size, sampling)
    t0 = time.perf_counter()
    extra = {"callback": callback} if callback is not None else {}
    res = minimize(problem, algo, ("n_gen", n_gen), seed=seed, verbose=verbose, **extra)
    exec_time = time.perf_counter() - t0
    pop = res.pop
    if res.F is not None:
        opt = res.opt
        feas = opt.get("CV")[:, 0] <= 0
        front_X, front_F = opt.get("X")[feas], opt.get("F")[feas]
        order = np.argsort(front_F[:, 0], kind="stable")
        front_X, front_F = front_X[order], front_F[order]
        k = afmf(front_F).index
        best_x, best_F = front_X[k], front_F[k]
        feasible = True
    else:
        k = int(np.argmin(pop.get("CV")[:, 0]))
        best_x, best_F = pop.get("X")[k], pop.get("F")[k]
        front_X, front_F = np.empty((0, problem.n_var)), np.empty((0, 2))
        feasible = False
    best_G = problem.model.evaluate(best_x[None]).G[0]
    n_feasible_pop = int(np.sum(pop.get("CV")[:, 0] <= 0))
    summary = {
        "scenario": problem.scene.name,
        "scenario_file": problem.scene.source,
        "algorithm": algorithm,
        "settings": {**_settings(algorithm, algo, pop_size, n_gen, n_samples, sampling),
                     "clearance": problem.model.clearance_layout, "clearance_floor": problem.model.clearance_floor},
        "seed": seed,
        "n_eval": int(res.algorithm.evaluator.n_eval),
        "exec_time": exec_time,
        "feasible": feasible,
        "n_feasible": int(len(front_F)),
        "n_feasible_population": n_feasible_pop,
        "best": {"T": float(best_F[0]), "effort": float(best_F[1]), "feasible": feasible,
                 "constraints": dict(zip(problem.constraint_names, map(float, best_G)))},
    }
    return PlanResult(problem, feasible, front_X, front_F, best_x, best_F, best_G, summary, res)


def _settings(name, algo, pop_size, n_gen, n_samples, sampling) -> dict:
    s = {"pop_size": pop_size, "n_gen": n_gen, "n_samples": n_samples,
         "sampling": sampling if isinstance(sampling, str) else type(sampling).__name__}
    if name == "nsga2":
        s.update(NSGA2_PAPER)
    else:
        for key in ("CR", "variants", "node_assignment", "F_range", "max_retries"):
            if hasattr(algo, key):
                s[key] = getattr(algo, key)
    return s


def verify(problem: WMRProblem, x, factor: int = 20) -> dict:
    """Re-check one solution against the limits themselves on a grid ``factor`` times denser."""
    dense = WMRProblem(problem.scene, n_samples=problem.model.m * problem.scene.segments * factor, limit_margin=0.0,
                       clearance=problem.model.clearance_layout)
    G = dense.model.evaluate(np.asarray(x)[None]).G[0]
    return {"n_samples": int(dense.model.m * problem.scene.segments), "feasible": bool(np.all(G <= 0)),
            "constraints": dict(zip(dense.constraint_names, map(float, G)))}


def write_outputs(result: PlanResult, out_dir, export_samples: int = 2000) -> dict:
    """Write scene.json, front.csv, best.csv, summary.json and the three figures into ``out_dir``."""
    from wmr_pymoo.viz import files as figures  # matplotlib only when figures are wanted

    require_int("export_samples", export_samples, 2)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    problem = result.problem
    scene = problem.scene
    traj = problem.trajectory(result.best_x)
    samples: TrajectorySamples = traj.sample(n=export_samples)
    result.summary["verification"] = verify(problem, result.best_x)
    files = {
        "scene": write_json(out / "scene.json", scene.to_json()),
        "front": write_csv(out / "front.csv", ["T", "effort"] + [f"x{i}" for i in range(problem.n_var)],
                           np.column_stack([result.front_F, result.front_X]) if len(result.front_F)
                           else np.empty((0, 2 + problem.n_var))),
        "best": write_csv(out / "best.csv", list(TrajectorySamples.COLUMNS), samples.table()),
        "summary": write_json(out / "summary.json", result.summary),
    }
    label = result.summary["algorithm"].upper()
    status = "" if result.feasible else " (INFEASIBLE: least-violating solution)"
    files["path_png"] = figures.path_figure(scene, samples, out / "path.png",
                                             title=f"{scene.name}, {label}: T = {traj.T:.2f} s, "
                                                   f"effort = {result.best_F[1]:.3g}{status}")
    fronts = {label: result.front_F} if len(result.front_F) else {label: result.best_F[None]}
    files["front_png"] = figures.front_figure(fronts, out / "front.png", best={label: result.best_F},
                                               title=f"{scene.name}: feasible non-dominated solutions")
    files["profiles_png"] = figures.profiles_figure(samples, scene.limits, scene.robot, out / "profiles.png",
                                                     title=f"{scene.name}, {label}: compromise solution")
    return files
