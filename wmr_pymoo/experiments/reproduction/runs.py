"""The reproduction's runs: what to run (``Settings``, the jobs), one main run (fixed generations,
T_PFP measured), one effort run (fixed time), and their execution on the executor.  Each run
returns a plain dict of numbers and arrays.

Per run (application, algorithm, seed):

* the main run: ``minimize(TimedProblem(WMRProblem(app)), preset, ("n_gen", n_gen), seed=seed)``;
  T_total is the wall time of ``minimize``, T_PFP the time inside the problem's ``_evaluate``;
  RNI over ``res.pop``; the front is the feasible part of ``res.opt``, sorted by F1;
* the effort run: the same preset and seed with ``("time", t_run)``; N_eval is the evaluator's
  count when pymoo stops (pymoo checks the time after each generation, so the run overshoots
  ``t_run`` by up to one generation; the actual elapsed time is recorded too).
"""
from __future__ import annotations

from dataclasses import dataclass
import time

import numpy as np
from pymoo.optimize import minimize

from wmr_pymoo.algorithms.presets import PAPER_N_GEN, PAPER_POP_SIZE, hmode_paper, nsga2_paper
from wmr_pymoo.algorithms.registry import PRESETS, make_preset
from wmr_pymoo.experiments.executor import run_tasks
from wmr_pymoo.experiments.reproduction.paper import PAPER_II, TABLE_I_CP, TABLE_I_MP
from wmr_pymoo.indicators import algorithm_effort, optimizer_overhead, rni
from wmr_pymoo.problems.wmr import WMRProblem
from wmr_pymoo.problems.wrapper import TimedProblem

APPS = ("app1", "app2", "app3", "app4", "app5")
ALGOS = tuple(PRESETS)  # ("nsga2", "hmode"): the paper's two presets of the registry
LABEL = {"nsga2": "NSGA-II", "hmode": "HMODE"}


@dataclass(frozen=True)
class Settings:
    """What to run.  The defaults are the paper's budget; tests shrink ``pop_size``/``n_gen``.

    Attributes
    ----------
    apps : tuple of str
        Shipped applications (``wmr_pymoo.indicators.reference`` must know them).
    seeds : int
        Seeds 1 ... ``seeds`` per (application, algorithm).
    pop_size, n_gen : int
        Budget of the main runs (paper: 100 x 100).
    t_run : float
        Fixed wall-clock budget of the effort runs (s; Table IX: 2).
    workers : int
        Worker processes of a local Dask cluster (1: run in this process).
    param_study : bool
        Also run Tables I and II (app1).
    param_seeds : int
        Seeds per cell of Tables I and II.
    """

    apps: tuple = APPS
    seeds: int = 5
    pop_size: int = PAPER_POP_SIZE
    n_gen: int = PAPER_N_GEN
    t_run: float = 2.0
    workers: int = 2
    param_study: bool = False
    param_seeds: int = 3


def build_algorithm(algorithm: str, pop_size: int, params: dict | None = None):
    """The paper preset of ``algorithm``, or a variant with ``params`` (cp/mp for NSGA-II, CR for HMODE).

    Parameters
    ----------
    algorithm : {"nsga2", "hmode"}
    pop_size : int
    params : dict, optional
        ``{"cp": .., "mp": ..}`` (SBX probability, PM probability per variable) or ``{"CR": ..}``.
    """
    if not params:
        return make_preset(algorithm, pop_size)
    if algorithm == "nsga2":
        return nsga2_paper(pop_size=pop_size, crossover_prob=params["cp"], mutation_prob_var=params["mp"])
    return hmode_paper(pop_size=pop_size, CR=params["CR"])  # the problem's own sampling: corridor paths


def _feasible_front(res, n_var: int):
    """Feasible rows of ``res.opt`` sorted by (F1, F2): (F, X); empty arrays if none."""
    if res.opt is None or len(res.opt) == 0:
        return np.empty((0, 2)), np.empty((0, n_var))
    F, G, X = res.opt.get("F"), res.opt.get("G"), res.opt.get("X")
    feas = np.all(G <= 0, axis=1)
    F, X = F[feas], X[feas]
    order = np.lexsort((F[:, 1], F[:, 0]))
    return F[order], X[order]


def run_main(app: str, algorithm: str, seed: int, pop_size: int, n_gen: int, params: dict | None = None) -> dict:
    """One run at a fixed generation budget with T_PFP measured; returns the front and the metrics.

    Returns
    -------
    dict
        ``t_total`` (wall time of ``minimize``), ``t_pfp``, ``oo``, ``n_eval``, ``rni`` (final
        population), ``n_feasible_pop``, ``front_F``, ``front_X`` and the inputs.
    """
    problem = TimedProblem(WMRProblem(app))
    algo = build_algorithm(algorithm, pop_size, params)
    t0 = time.perf_counter()
    res = minimize(problem, algo, ("n_gen", n_gen), seed=seed)
    t_total = time.perf_counter() - t0
    timed = res.algorithm.problem
    popF, popG = res.pop.get("F"), res.pop.get("G")
    front_F, front_X = _feasible_front(res, problem.n_var)
    return {"kind": "main", "app": app, "algorithm": algorithm, "seed": seed, "pop_size": pop_size,
            "n_gen": n_gen, "params": params or {}, "t_total": t_total, "t_pfp": timed.eval_time,
            "oo": optimizer_overhead(t_total, timed.eval_time), "n_eval": int(res.algorithm.evaluator.n_eval),
            "n_eval_timed": int(timed.n_eval), "rni": rni(popF, popG, pop_size),
            "n_feasible_pop": int(np.all(popG <= 0, axis=1).sum()), "front_F": front_F, "front_X": front_X}


def run_effort(app: str, algorithm: str, seed: int, pop_size: int, t_run: float) -> dict:
    """One run with pymoo's time termination ``("time", t_run)``; AE = t_run / N_eval.

    ``t_gen`` holds the time from the call of ``minimize`` to the end of each of the first two
    pymoo iterations (1: the initial population evaluated; 2: the first offspring generation).
    ``t_first_gen`` is the larger of the two, and AE requires ``t_run > t_first_gen``.
    """
    problem = WMRProblem(app)
    algo = build_algorithm(algorithm, pop_size)
    marks = []
    t0 = time.perf_counter()

    def callback(algorithm_):
        if len(marks) < 2:
            marks.append(time.perf_counter() - t0)

    res = minimize(problem, algo, ("time", t_run), seed=seed, callback=callback)
    elapsed = time.perf_counter() - t0
    n_eval = int(res.algorithm.evaluator.n_eval)
    t_first = max(marks)
    ok = t_run > t_first
    ae = algorithm_effort(t_run, n_eval, t_first) if ok else float("nan")
    return {"kind": "effort", "app": app, "algorithm": algorithm, "seed": seed, "pop_size": pop_size,
            "t_run": t_run, "n_eval": n_eval, "n_gen": int(res.algorithm.n_gen), "elapsed": elapsed,
            "t_gen": marks, "t_first_gen": t_first, "t_run_exceeds_first_gen": ok, "ae": ae}


def _run_job(job):
    kind, kwargs = job
    result = run_main(**kwargs) if kind in ("main", "param") else run_effort(**kwargs)
    result["kind"] = kind  # a parameter-study run must not count as a main run
    return result


def _describe(r: dict) -> str:
    head = f"{r['app']} {LABEL[r['algorithm']]:7s} seed {r['seed']}"
    if r["kind"] == "effort":
        return f"{head} effort: {r['n_eval']} evaluations in {r['elapsed']:.2f} s (T_run {r['t_run']} s)"
    extra = f" {r['params']}" if r["params"] else ""
    F = r["front_F"]
    best = f"min T {F[:, 0].min():.2f} s, {len(F)} on the front" if len(F) else "no feasible solution"
    return f"{head}{extra}: {r['t_total']:.1f} s, {best}"


def execute(jobs: list, workers: int, progress=print) -> list:
    """Run ``jobs`` ((kind, kwargs) pairs) on the executor; results in job order.

    ``workers`` <= 1 runs them one after the other in this process, more on a local Dask cluster of
    that many worker processes (``wmr_pymoo.experiments.executor.run_tasks``).  The first failed
    job's exception is raised once every job has finished.
    """
    out = [None] * len(jobs)
    error = None
    done = 0
    items = list(enumerate(jobs))
    for (i, _), result, err in run_tasks(_run_indexed, items, workers=0 if workers <= 1 else workers):
        done += 1
        if err is not None:
            error = error or err
            progress(f"[{done}/{len(jobs)}] job {i} FAILED: {err!r}")
            continue
        out[i] = result
        progress(f"[{done}/{len(jobs)}] {_describe(result)}")
    if error is not None:
        raise error
    return out


def _run_indexed(item):
    return _run_job(item[1])


def make_jobs(s: Settings) -> list:
    """The main and effort (kind, kwargs) jobs of a reproduction."""
    seeds = range(1, s.seeds + 1)
    jobs = [("main", dict(app=a, algorithm=g, seed=k, pop_size=s.pop_size, n_gen=s.n_gen))
            for a in s.apps for g in ALGOS for k in seeds]
    jobs += [("effort", dict(app=a, algorithm=g, seed=k, pop_size=s.pop_size, t_run=s.t_run))
             for a in s.apps for g in ALGOS for k in seeds]
    return jobs


def param_jobs(s: Settings) -> list:
    """The jobs of Tables I and II (app1), empty unless ``s.param_study``."""
    jobs = []
    if s.param_study:
        pseeds = range(1, s.param_seeds + 1)
        jobs += [("param", dict(app="app1", algorithm="nsga2", seed=k, pop_size=s.pop_size, n_gen=s.n_gen,
                                params={"cp": cp, "mp": mp}))
                 for mp in TABLE_I_MP for cp in TABLE_I_CP for k in pseeds]
        jobs += [("param", dict(app="app1", algorithm="hmode", seed=k, pop_size=s.pop_size, n_gen=s.n_gen,
                                params={"CR": cr})) for cr in PAPER_II for k in pseeds]
    return jobs
