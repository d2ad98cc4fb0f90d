"""Plan one scenario end to end: search, refine, pick the compromise, verify, and write the results.

``plan`` runs the evolutionary search (the paper's NSGA-II or HMODE preset) and then, unless
``refine="none"``, the refinement stage (``wmr_pymoo.refine``: exact re-timing, ``"retime"``, or
re-timing and local polishing of the geometry, ``"full"``, the default).  The final front is the
refined one (or the search's, with ``"none"``, or when refinement finds nothing); every member of it
has passed the dense re-check (``verify``), and the compromise is its highest average fuzzy
membership (paper 4.1).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
import time

import numpy as np
from pymoo.optimize import minimize

from wmr_pymoo.algorithms.presets import NSGA2_PAPER, PAPER_N_GEN, PAPER_POP_SIZE
from wmr_pymoo.algorithms.registry import make_preset
from wmr_pymoo.output.atomic import write_csv, write_json
from wmr_pymoo.indicators import afmf
from wmr_pymoo.trajectory import Trajectory, TrajectorySamples, margins, verify
from wmr_pymoo.problems.wmr import WMRProblem
from wmr_pymoo.refine import MODES as REFINE_MODES, RefineOptions, RefineResult, refine as refine_front
from wmr_pymoo.validation import plain, require_int
from wmr_pymoo.world.routes import route_time_bound
from wmr_pymoo.memory import require_run_fits

#: The refinement mode of ``plan`` and ``wmr-plan run`` unless told otherwise.
DEFAULT_REFINE = "full"

#: Largest seed ``plan`` takes: a signed 64-bit integer (summary.json, NumPy arrays of seeds).
MAX_SEED = 2**63 - 1

@dataclass
class PlanResult:
    """Outcome of ``plan``: the search's front, the final front, the chosen solution and the run's facts.

    ``front_X``, ``front_F``, ``best_x``, ``best_F`` and ``best_G`` are the evolutionary search's
    (decision vectors of the problem).  ``trajectories`` and ``F`` are the final front (refined,
    unless ``refine="none"``), sorted by travel time; ``best`` is the index of the compromise in it.
    """

    problem: WMRProblem
    feasible: bool
    front_X: np.ndarray  # (n, n_var) feasible non-dominated decision vectors of the search (empty if none)
    front_F: np.ndarray  # (n, 2)
    best_x: np.ndarray  # the search's compromise (or least-violating) decision vector
    best_F: np.ndarray
    best_G: np.ndarray
    summary: dict = field(default_factory=dict)
    result: object = None  # pymoo Result
    trajectories: list = field(default_factory=list)  # the final front, sorted by T
    F: np.ndarray = None  # (n, 2) objectives of the final front
    best: int = 0  # index of the compromise in the final front
    refined: RefineResult | None = None

    @property
    def best_trajectory(self) -> Trajectory:
        """The compromise of the final front (the least-violating search result if none is feasible)."""
        return self.trajectories[self.best] if self.trajectories else self.problem.trajectory(self.best_x)

    @property
    def refine_mode(self) -> str:
        return self.summary.get("refine", {}).get("mode", "none")


def plan(scenario, algorithm: str = "nsga2", pop_size: int = PAPER_POP_SIZE, n_gen: int = PAPER_N_GEN,
         seed: int = 1, n_samples: int = 100, sampling=None, verbose: bool = False,
         callback=None, clearance: str = "auto", refine: str = DEFAULT_REFINE,
         refine_options: RefineOptions | None = None, progress=None) -> PlanResult:
    """Search, refine, and select the best compromise (highest average fuzzy membership).

    Parameters
    ----------
    scenario : str, path or Scene
    algorithm : {"nsga2", "hmode", "hmode-adaptive"}
        The paper preset of that algorithm (``wmr_pymoo.algorithms.registry.PRESETS``), or the adaptive
        HMODE (``HMODE(adaptive=True)``; ``RUN_ALGORITHMS``).
    pop_size, n_gen, seed : int
        ``pop_size >= 5``, ``n_gen >= 1``, ``0 <= seed <= MAX_SEED``; a population whose search
        cannot fit in memory is refused before any work (``memory.require_run_fits``).
    n_samples : int
        Samples per trajectory during optimization.
    clearance : {"auto", "per_obstacle", "worst"}
        Layout of the clearance constraints (see ``WMRProblem``).
    refine : {"full", "retime", "none"}
        ``full`` (default): re-time and polish the search's front to a near-optimal front;
        ``retime``: re-time its paths only; ``none``: the paper's pure evolutionary result.
    refine_options : RefineOptions, optional
        Settings of the refinement (``mode`` is taken from ``refine``).
    progress : callable, optional
        Called with one line of text per refinement step.
    """
    require_int("pop_size", pop_size, 5)
    require_int("n_gen", n_gen, 1)
    require_int("seed", seed, 0, MAX_SEED)
    if not isinstance(refine, str) or refine not in REFINE_MODES:
        raise ValueError(f"refine: expected one of {', '.join(REFINE_MODES)}, got {plain(refine)}")
    problem = WMRProblem(scenario, n_samples=n_samples, clearance=clearance)
    require_run_fits(pop_size, n_samples, len(problem.scene.obstacles),
                     evaluated_samples=problem.model.m * problem.scene.segments)
    if sampling is None:  # the scene's own initial population (routes; the shipped applications: corridor)
        sampling = problem.default_sampling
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
    result = PlanResult(problem, feasible, front_X, front_F, best_x, best_F, best_G, summary, res)
    _finish(result, refine, refine_options, progress)
    return result


def _finish(result: PlanResult, mode: str, options: RefineOptions | None, progress) -> None:
    """The final front of a searched ``PlanResult``: refined (or the search's), densely re-checked,
    with its compromise, and the stages' facts in the summary."""
    problem, summary = result.problem, result.summary
    search = {"time": summary["exec_time"], "n_feasible": int(len(result.front_F)),
              "front": result.front_F.tolist()}
    summary["stages"] = {"search": search}
    trajectories, F = [problem.trajectory(x) for x in result.front_X], result.front_F
    info = {"mode": mode}
    if mode != "none":
        options = RefineOptions(mode=mode) if options is None else RefineOptions(**{**options.__dict__, "mode": mode})
        starts_X = result.front_X if len(result.front_X) else result.best_x[None]
        starts_F = result.front_F if len(result.front_F) else result.best_F[None]
        t0 = time.perf_counter()
        result.refined = refine_front(problem, starts_X, starts_F, options, progress=progress)
        summary["stages"]["refine"] = {"time": time.perf_counter() - t0, "front": result.refined.F.tolist(),
                                       "options": {k: v for k, v in options.__dict__.items() if k != "stop"},
                                       **{k: v for k, v in result.refined.info.items() if k != "time"}}
        if result.refined.trajectories:
            trajectories, F = result.refined.trajectories, result.refined.F
        else:
            info["fallback"] = "the refinement found no trajectory that passed the dense re-check; the search's front is kept"
    # every member of the final front passes the dense re-check, or is dropped (the refinement's
    # members passed it in the refinement, which took its front again without those that failed)
    refined = (result.refined is not None and trajectories is result.refined.trajectories
               and len(result.refined.checks) == len(trajectories))
    checks = list(result.refined.checks) if refined else [verify(t) for t in trajectories]
    keep = [i for i, c in enumerate(checks) if c["feasible"]]
    info.update({"n_front": len(trajectories), "n_dropped_by_verification": len(trajectories) - len(keep)})
    summary["refine"] = info
    result.trajectories = [trajectories[i] for i in keep]
    result.F = np.asarray(F, dtype=float).reshape(-1, 2)[keep]
    if len(result.F):
        result.feasible = True
        result.best = int(afmf(result.F).index)
        best = result.trajectories[result.best]
        result.summary["verification"] = checks[keep[result.best]]
        result.summary["best"] = {"T": float(result.F[result.best, 0]), "effort": float(result.F[result.best, 1]),
                                  "feasible": True, "constraints": result.summary["verification"]["constraints"],
                                  "margins": margins(best)}
        summary["feasible"] = True
        summary["n_feasible"] = int(len(result.F))
        bound = route_time_bound(problem.scene)
        if bound is not None:  # the run's own optimality gap on its fastest trajectory
            fastest = float(result.F[:, 0].min())
            summary["route_bound"] = {**bound, "fastest_T": fastest, "gap": fastest / bound["time"] - 1.0}
        del best
    else:
        result.feasible = False
        summary["feasible"] = False
        summary["verification"] = verify(problem.trajectory(result.best_x))
        summary["best"]["margins"] = margins(problem.trajectory(result.best_x))


def _settings(name, algo, pop_size, n_gen, n_samples, sampling) -> dict:
    s = {"pop_size": pop_size, "n_gen": n_gen, "n_samples": n_samples,
         "sampling": sampling if isinstance(sampling, str) else type(sampling).__name__}
    if name == "nsga2":
        s.update(NSGA2_PAPER)
    else:
        for key in ("CR", "variants", "node_assignment", "F_range", "max_retries"):
            if hasattr(algo, key):
                s[key] = getattr(algo, key)
        if getattr(algo, "adaptive", False):  # HMODE(adaptive=...): its Adaptation settings
            s["adaptive"] = dataclasses.asdict(algo.adaptive)
    return s


def front_table(result: PlanResult) -> tuple[list, np.ndarray, dict]:
    """Header, rows and layout of ``front.csv``: the final front, one member per row in order of T.

    With ``refine="none"`` a row is T, effort and the decision vector x0 ... x{n-1} (the paper's time
    law on the scene's ``n_spans`` segments and ``weights``, in ``layout``); otherwise T,
    effort and ``Trajectory.parameters()`` (free control points, span durations, time-law
    coefficients), which with ``layout`` (spans, weights, degree; written to summary.json) rebuild
    every member exactly (``Trajectory.from_parameters``).
    """
    problem, F, front = result.problem, result.F, result.trajectories
    if all(t.x is not None for t in front):  # the search's front (refine "none", or its fallback)
        header = ["T", "effort"] + [f"x{i}" for i in range(problem.n_var)]
        X = np.array([t.x for t in front]).reshape(len(F), problem.n_var)
        scene = problem.scene
        return header, np.column_stack([F, X]), {"kind": "decision_vector", "n_var": problem.n_var,
                                                 "n_spans": scene.segments, "weights": list(scene.weights)}
    model, degree = front[0].model, front[0].law.degree
    header = ["T", "effort"] + Trajectory.parameter_names(model.curve.n_spans, degree)
    P = np.array([t.parameters() for t in front])
    layout = {"kind": "piecewise", "n_spans": model.curve.n_spans, "weights": list(model.curve.weights),
              "degree": degree}
    return header, np.column_stack([F, P]), layout


def write_outputs(result: PlanResult, out_dir, export_samples: int = 2000, export_front: bool = False,
                  animate: bool = False, figures: bool = True) -> dict:
    """Write scene.json, front.csv, best.csv, summary.json and the three figures (not with
    ``figures=False``) into ``out_dir``;
    with refinement also search_front.csv (the search's front), with ``export_front`` every member
    of the final front sampled like best.csv in front_samples/K.csv (K in the order of front.csv),
    with ``animate`` animation.gif of the compromise.

    The files form one set (``wmr_pymoo.output.rundir``): they are written into a staging folder beside
    ``out_dir`` and swapped in at the end, under a lock against another run into the same folder
    (``FolderBusy``); files an earlier run left there are replaced, files of the user's kept.
    Returns the written paths by role.
    """
    from wmr_pymoo.output.rundir import run_folder

    require_int("export_samples", export_samples, 2)
    with run_folder(out_dir, option="out_dir") as folder, folder.transaction() as staging:
        files = _write_files(result, staging, export_samples, export_front, animate, figures)
    return {key: folder.final(path, staging) for key, path in files.items()}


def _write_files(result: PlanResult, out: Path, export_samples: int, export_front: bool, animate: bool,
                 draw: bool = True) -> dict:
    problem = result.problem
    scene = problem.scene
    traj = result.best_trajectory
    samples: TrajectorySamples = traj.sample(n=export_samples)
    header, rows, layout = front_table(result)
    result.summary["front_layout"] = layout
    result.summary["best_index"] = int(result.best) if len(result.F) else None
    files = {"scene": write_json(out / "scene.json", scene.to_json()),
             "front": write_csv(out / "front.csv", header, rows.reshape(-1, len(header)))}
    if layout["kind"] != "decision_vector":
        files["search_front"] = write_csv(out / "search_front.csv",
                                          ["T", "effort"] + [f"x{i}" for i in range(problem.n_var)],
                                          np.column_stack([result.front_F, result.front_X]).reshape(-1, 2 + problem.n_var))
    files["best"] = write_csv(out / "best.csv", list(TrajectorySamples.COLUMNS), samples.table())
    if export_front:
        folder = out / "front_samples"
        folder.mkdir(exist_ok=True)
        for k, t in enumerate(result.trajectories):
            write_csv(folder / f"{k}.csv", list(TrajectorySamples.COLUMNS), t.sample(n=export_samples).table())
        files["front_samples"] = folder
    files["summary"] = write_json(out / "summary.json", result.summary)
    if draw:
        files.update(_write_figures(result, out, samples, traj))
    if animate:
        from wmr_pymoo.viz.animation import animate as animate_samples
        files["animation"] = animate_samples(result.problem.scene, samples, out / "animation.gif")
    return files


def _write_figures(result: PlanResult, out: Path, samples, traj) -> dict:
    from wmr_pymoo.viz import files as figures  # matplotlib only when figures are wanted

    scene, files = result.problem.scene, {}
    label = result.summary["algorithm"].upper()
    stage = label if result.refine_mode == "none" else f"{label} + refine {result.refine_mode}"
    status = "" if result.feasible else "\nINFEASIBLE: the least-violating solution"
    best_F = result.F[result.best] if len(result.F) else result.best_F
    files["path_png"] = figures.path_figure(scene, samples, out / "path.png",
                                             title=f"{scene.name}, {stage}: T = {traj.T:.2f} s, "
                                                   f"effort = {best_F[1]:.3g} s{status}")
    if result.refine_mode == "none":
        fronts, key = {label: result.F if len(result.F) else best_F[None]}, label
    else:
        key = f"{label} + refine {result.refine_mode}"
        fronts = {f"{label} (search)": result.front_F, key: result.F if len(result.F) else best_F[None]}
    files["front_png"] = figures.front_figure(fronts, out / "front.png", best={key: best_F},
                                               title=f"{scene.name}: feasible non-dominated solutions")
    files["profiles_png"] = figures.profiles_figure(samples, scene.limits, scene.robot, out / "profiles.png",
                                                     title=f"{scene.name}, {stage}: compromise solution")
    return files
