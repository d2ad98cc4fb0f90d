"""Reproduce the paper's Tables I, II, IV-X and Figures 7-16 with our NSGA-II and HMODE.

``reproduce(Settings(...))`` runs both paper presets on the applications for several seeds in a
process pool, measures the Section 4 metrics (``wmr_pymoo.metrics``), and writes ``REPORT.md``,
``results.json`` (every number at full precision) and the figures.  ``wmr-plan reproduce`` is the
command-line front end.  See ``docs/reproduction.md`` for a committed report.

Per run (application, algorithm, seed):

* the main run: ``minimize(TimedProblem(WMRProblem(app)), preset, ("n_gen", n_gen), seed=seed)``;
  T_total is the wall time of ``minimize``, T_PFP the time inside the problem's ``_evaluate``;
  RNI over ``res.pop``; the front is the feasible part of ``res.opt``, sorted by F1;
* the effort run: the same preset and seed with ``("time", t_run)``; N_eval is the evaluator's
  count when pymoo stops (pymoo checks the time after each generation, so the run overshoots
  ``t_run`` by up to one generation; the actual elapsed time is recorded too).

Per application: the reference front is the non-dominated union of the fronts of all runs of
both algorithms; its two extreme points are SSM's ``extremes`` and it is IGD+'s reference set.
HV and IGD+ use the fixed normalisation of ``wmr_pymoo.reference``.  Per (application, seed):
F_min, F_max = ``union_bounds`` of the two algorithms' fronts of that seed (the paper prints one
shared row per table), and each algorithm's compromise is the AFMF maximum under those bounds.
"""
from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field
import datetime
import os
from pathlib import Path
import platform
import subprocess
import time

import numpy as np
from pymoo.optimize import minimize

from .export import atomic_write_text, write_json
from .problems.wrapper import TimedProblem
from .indicators import (afmf, algorithm_effort, hypervolume, igd_plus, non_dominated_mask,
                      optimizer_overhead, rni, ssm, union_bounds)
from .algorithms.presets import hmode_paper, nsga2_paper
from .algorithms.registry import make_preset
from .operators.sampling import make_sampling
from .problems.wmr import WMRProblem
from .indicators.reference import normalization
from .validation import require_int

APPS = ("app1", "app2", "app3", "app4", "app5")
ALGOS = ("nsga2", "hmode")
LABEL = {"nsga2": "NSGA-II", "hmode": "HMODE"}

# ----------------------------------------------------------------------------------------------
# the paper's numbers (Jeyaraj et al., Section 5), quoted
# ----------------------------------------------------------------------------------------------

#: Tables IV-VIII: F_max, F_min and each algorithm's compromise (F1 s, F2 "J", mu_avg as printed).
PAPER_AFMF = {
    "app1": {"F_max": (24.8, 105.6), "F_min": (20.7, 88.15), "nsga2": (22.4, 98.8, 0.4917),
             "hmode": (21.2, 93.4, 0.79575)},
    "app2": {"F_max": (136.5, 608.25), "F_min": (121.2, 538.4), "nsga2": (130.4, 581.8, 0.3887),
             "hmode": (124.6, 554.7, 0.77225)},
    "app3": {"F_max": (142.3, 636.35), "F_min": (126.5, 562.25), "nsga2": (135.8, 606.1, 0.4098),
             "hmode": (128.1, 569.5, 0.90045)},
    "app4": {"F_max": (43.8, 189.1), "F_min": (36.4, 158.8), "nsga2": (39.5, 171.75, 0.57685),
             "hmode": (37.4, 162.3, 0.8747)},
    "app5": {"F_max": (27.9, 118.5), "F_min": (20.2, 82.9), "nsga2": (24.4, 102.8, 0.44775),
             "hmode": (22.6, 94.7, 0.6784)},
}
PAPER_TABLE = {"app1": "IV", "app2": "V", "app3": "VI", "app4": "VII", "app5": "VIII"}

#: Table IX: (T_run, N_eval, AE, SSM, RNI, OO).
PAPER_IX = {
    "nsga2": {"app1": (2, 105, 0.019, 0.815, 0.23, 0.165), "app2": (2, 108, 0.0185, 0.824, 0.26, 0.176),
              "app3": (2, 112, 0.0178, 0.861, 0.22, 0.181), "app4": (2, 117, 0.017, 0.872, 0.21, 0.182),
              "app5": (2, 122, 0.0164, 0.804, 0.25, 0.179)},
    "hmode": {"app1": (2, 135, 0.0148, 0.973, 0.28, 0.0653), "app2": (2, 141, 0.0142, 0.981, 0.29, 0.0671),
              "app3": (2, 147, 0.0136, 0.984, 0.31, 0.0712), "app4": (2, 154, 0.0129, 0.986, 0.28, 0.0725),
              "app5": (2, 161, 0.0124, 0.978, 0.33, 0.0721)},
}
IX_KEYS = ("T_run", "N_eval", "AE", "SSM", "RNI", "OO")

#: Table X: optimal travel time (s), Patle et al.'s FL, ANN, ACO, MGA and the paper's two.
PAPER_X = {"app1": {"FL": 25.96, "ANN": 25.17, "ACO": 24.4, "MGA": 23.62, "NSGA-II": 22.4, "HMODE": 21.2},
           "app5": {"FL": 26.95, "ANN": 28.95, "ACO": 29.45, "MGA": 25.9, "NSGA-II": 24.4, "HMODE": 22.6}}

#: Table I: NSGA-II F1 on app1, rows mutation probability, columns crossover probability.
TABLE_I_CP = (0.5, 0.6, 0.7, 0.8, 0.9)
TABLE_I_MP = (0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.1)
PAPER_I = {0.01: (22.6, 22.5, 22.4, 22.5, 22.6), 0.02: (22.6, 22.5, 22.5, 22.6, 22.6),
           0.03: (22.7, 22.6, 22.5, 22.6, 22.6), 0.04: (22.7, 22.6, 22.5, 22.6, 22.7),
           0.05: (22.8, 22.6, 22.5, 22.6, 22.7), 0.06: (22.9, 22.7, 22.5, 22.7, 22.7),
           0.07: (23.0, 22.7, 22.5, 22.7, 22.7), 0.08: (23.1, 22.7, 22.6, 22.7, 22.7),
           0.09: (23.1, 22.7, 22.6, 22.7, 22.8), 0.1: (23.1, 22.8, 22.6, 22.7, 22.8)}
#: Table II: HMODE F1 on app1 against the crossover constant CR.
PAPER_II = {0.1: 25.4, 0.15: 24.5, 0.2: 23.2, 0.25: 23.1, 0.3: 22.8, 0.35: 22.6, 0.4: 22.3, 0.45: 21.8,
            0.5: 21.8, 0.55: 21.8, 0.6: 21.7, 0.65: 21.7, 0.7: 21.5, 0.75: 21.4, 0.8: 21.4, 0.85: 21.3,
            0.9: 21.3, 0.95: 21.2}


@dataclass(frozen=True)
class Settings:
    """What to run.  The defaults are the paper's budget; tests shrink ``pop_size``/``n_gen``.

    Attributes
    ----------
    apps : tuple of str
        Shipped applications (``wmr_pymoo.reference`` must know them).
    seeds : int
        Seeds 1 ... ``seeds`` per (application, algorithm).
    pop_size, n_gen : int
        Budget of the main runs (paper: 100 x 100).
    t_run : float
        Fixed wall-clock budget of the effort runs (s; Table IX: 2).
    workers : int
        Processes (1: run in this process).
    param_study : bool
        Also run Tables I and II (app1).
    param_seeds : int
        Seeds per cell of Tables I and II.
    """

    apps: tuple = APPS
    seeds: int = 5
    pop_size: int = 100
    n_gen: int = 100
    t_run: float = 2.0
    workers: int = 2
    param_study: bool = False
    param_seeds: int = 3


# ----------------------------------------------------------------------------------------------
# single runs (executed in worker processes; they return plain dicts of arrays)
# ----------------------------------------------------------------------------------------------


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
    return hmode_paper(pop_size=pop_size, CR=params["CR"], sampling=make_sampling("corridor"))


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
    """Run ``jobs`` ((kind, kwargs) pairs) on ``workers`` processes; results in job order."""
    out = [None] * len(jobs)
    if workers <= 1:
        for i, job in enumerate(jobs):
            out[i] = _run_job(job)
            progress(f"[{i + 1}/{len(jobs)}] {_describe(out[i])}")
        return out
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(_run_job, job): i for i, job in enumerate(jobs)}
        for n, fut in enumerate(as_completed(futures), 1):
            out[futures[fut]] = fut.result()
            progress(f"[{n}/{len(jobs)}] {_describe(out[futures[fut]])}")
    return out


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


# ----------------------------------------------------------------------------------------------
# analysis
# ----------------------------------------------------------------------------------------------


def stats(values) -> dict:
    """Median, min, max and count of the finite values (NaN if none)."""
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], dtype=float)
    if v.size == 0:
        return {"median": float("nan"), "min": float("nan"), "max": float("nan"), "n": 0}
    return {"median": float(np.median(v)), "min": float(v.min()), "max": float(v.max()), "n": int(v.size)}


def reference_front(fronts) -> np.ndarray:
    """Non-dominated union of fronts, unique rows sorted by (F1, F2); (0, 2) if all are empty."""
    U = np.vstack([np.reshape(F, (-1, 2)) for F in fronts] or [np.empty((0, 2))])
    if len(U) == 0:
        return U
    U = np.unique(U[non_dominated_mask(U)], axis=0)
    return U[np.lexsort((U[:, 1], U[:, 0]))]


def run_metrics(run: dict, R: np.ndarray, norm) -> dict:
    """SSM (extremes = R's ends), HV and IGD+ (fixed normalisation, IGD+ against R) of one main run."""
    F = run["front_F"]
    feasible = len(F) > 0
    return {"seed": run["seed"], "feasible": feasible, "n_front": int(len(F)),
            "ssm": ssm(F, extremes=R[[0, -1]]) if feasible else float("nan"),
            "hv": hypervolume(F, norm.ideal, norm.nadir),
            "igd_plus": igd_plus(F, R, norm.ideal, norm.nadir) if len(R) else float("nan"),
            "rni": run["rni"], "oo": run["oo"], "t_total": run["t_total"], "t_pfp": run["t_pfp"],
            "n_eval": run["n_eval"], "min_F1": float(F[:, 0].min()) if feasible else float("nan")}


def seed_compromises(fronts: dict) -> dict:
    """Shared bounds of one seed's fronts (label -> F) and each algorithm's AFMF compromise."""
    present = [F for F in fronts.values() if len(F)]
    if not present:
        return {"F_min": None, "F_max": None}
    lo, hi = union_bounds(*present)
    out = {"F_min": lo, "F_max": hi}
    for alg, F in fronts.items():
        if len(F):
            c = afmf(F, lo, hi)
            out[alg] = {"index": c.index, "F": F[c.index], "mu": c.mu, "mu_avg": float(c.mu_avg[c.index])}
    return out


def analyse_app(app: str, mains: list, efforts: list) -> dict:
    """Everything the report needs for one application, from its main and effort runs."""
    norm = normalization(app)
    R = reference_front([r["front_F"] for r in mains])
    by = {g: sorted([r for r in mains if r["algorithm"] == g], key=lambda r: r["seed"]) for g in ALGOS}
    seeds = sorted({r["seed"] for r in mains})
    pairs = {k: seed_compromises({g: next(r["front_F"] for r in by[g] if r["seed"] == k) for g in ALGOS})
             for k in seeds}
    metrics = {g: [run_metrics(r, R, norm) for r in by[g]] for g in ALGOS}
    for g in ALGOS:
        for m in metrics[g]:
            c = pairs[m["seed"]].get(g)
            m["mu_avg"] = c["mu_avg"] if c else float("nan")
            m["F1_compromise"] = float(c["F"][0]) if c else float("nan")
            m["F2_compromise"] = float(c["F"][1]) if c else float("nan")
    eff = {g: sorted([e for e in efforts if e["algorithm"] == g], key=lambda e: e["seed"]) for g in ALGOS}
    return {"app": app, "normalization": {"ideal": norm.ideal, "nadir": norm.nadir}, "reference_front": R,
            "seeds": seeds, "pairs": pairs, "metrics": metrics, "effort": eff}


def analyse_params(params: list) -> dict:
    """Tables I and II: min F1 (and compromise F1 over the run's own front) per cell, over seeds."""
    cells = {}
    for r in params:
        key = (r["algorithm"],) + tuple(sorted(r["params"].items()))
        F = r["front_F"]
        cells.setdefault(key, []).append(
            {"seed": r["seed"], "min_F1": float(F[:, 0].min()) if len(F) else float("nan"),
             "F1_compromise": float(F[afmf(F).index, 0]) if len(F) else float("nan")})
    return cells


# ----------------------------------------------------------------------------------------------
# report
# ----------------------------------------------------------------------------------------------


def _fmt(x, digits=4) -> str:
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "n/a"
    return f"{x:.{digits}g}"


def _cell(st: dict, digits=4) -> str:
    """'median (min–max)' of a stats dict."""
    if st["n"] == 0:
        return "n/a"
    if st["n"] == 1 or st["min"] == st["max"]:
        return _fmt(st["median"], digits)
    return f"{_fmt(st['median'], digits)} ({_fmt(st['min'], digits)}–{_fmt(st['max'], digits)})"


def _pair_values(a: dict, key: str, alg: str, idx: int) -> list:
    return [p[key][idx] if p.get(key) is not None else None for p in a["pairs"].values()] if alg is None else \
        [p[alg]["F"][idx] if alg in p else None for p in a["pairs"].values()]


def afmf_rows(a: dict) -> dict:
    """Stats of one application's Table IV-VIII rows: F_max, F_min, per algorithm F1, F2, mu_avg."""
    rows = {"F_max": [stats(_pair_values(a, "F_max", None, i)) for i in (0, 1)],
            "F_min": [stats(_pair_values(a, "F_min", None, i)) for i in (0, 1)]}
    for g in ALGOS:
        mu = [p[g]["mu_avg"] if g in p else None for p in a["pairs"].values()]
        rows[g] = [stats(_pair_values(a, None, g, 0)), stats(_pair_values(a, None, g, 1)), stats(mu)]
    return rows


def eq23(paper: dict, alg: str) -> float:
    """mu_avg recomputed with eq. 23 from the paper's own printed F_min, F_max and compromise."""
    lo, hi, F = np.array(paper["F_min"]), np.array(paper["F_max"]), np.array(paper[alg][:2])
    return float(np.mean((hi - F) / (hi - lo)))


def table_afmf(a: dict) -> list:
    """Markdown of Table IV-VIII for one application."""
    app, P, rows = a["app"], PAPER_AFMF[a["app"]], afmf_rows(a)
    n = {g: sum(g in p for p in a["pairs"].values()) for g in ALGOS}
    lines = [f"### Table {PAPER_TABLE[app]}: {app}", "",
             f"Seeds with a feasible front: NSGA-II {n['nsga2']}/{len(a['seeds'])}, "
             f"HMODE {n['hmode']}/{len(a['seeds'])}.", "",
             "| row | F1 (s) ours | F1 paper | F2 ours | F2 paper | mu_avg ours | mu_avg paper | eq. 23 on paper's values |",
             "|---|---|---|---|---|---|---|---|"]
    for key in ("F_max", "F_min"):
        lines.append(f"| {key} | {_cell(rows[key][0])} | {P[key][0]} | {_cell(rows[key][1])} | {P[key][1]} | | | |")
    for g in ALGOS:
        r = rows[g]
        lines.append(f"| {LABEL[g]} | {_cell(r[0])} | {P[g][0]} | {_cell(r[1])} | {P[g][1]} | {_cell(r[2])} | "
                     f"{P[g][2]} | {eq23(P, g):.4f} |")
    return lines + [""]


def ix_stats(a: dict, alg: str) -> dict:
    """Stats of our Table IX quantities for one (application, algorithm)."""
    m, e = a["metrics"][alg], a["effort"][alg]
    col = lambda k, src: stats([x[k] for x in src])  # noqa: E731
    return {"T_run": col("t_run", e), "N_eval": col("n_eval", e), "AE": col("ae", e), "SSM": col("ssm", m),
            "RNI": col("rni", m), "OO": col("oo", m), "HV": col("hv", m), "IGD+": col("igd_plus", m),
            "N_front": col("n_front", m), "T_1stgen": col("t_first_gen", e), "elapsed": col("elapsed", e),
            "T_total": col("t_total", m), "T_PFP": col("t_pfp", m)}


def table_ix(analyses: list) -> list:
    """Markdown of Table IX with HV, IGD+ and the front size added."""
    lines = ["| algorithm | app | T_run (s) | N_eval ours | N_eval paper | AE ours (s) | AE paper | SSM ours | "
             "SSM paper | RNI ours | RNI paper | OO ours | OO paper | HV | IGD+ | front size |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for g in ALGOS:
        for a in analyses:
            s, p = ix_stats(a, g), dict(zip(IX_KEYS, PAPER_IX[g][a["app"]]))
            lines.append(f"| {LABEL[g]} | {a['app']} | {_fmt(s['T_run']['median'])} | {_cell(s['N_eval'], 5)} | "
                         f"{p['N_eval']} | {_cell(s['AE'], 3)} | {p['AE']} | {_cell(s['SSM'], 3)} | {p['SSM']} | "
                         f"{_cell(s['RNI'], 3)} | {p['RNI']} | {_cell(s['OO'], 3)} | {p['OO']} | "
                         f"{_cell(s['HV'], 4)} | {_cell(s['IGD+'], 3)} | {_cell(s['N_front'], 3)} |")
    return lines + [""]


def table_timing(analyses: list) -> list:
    """Measured times behind OO and AE, and the check T_run > T_1stgen."""
    lines = ["| algorithm | app | T_total (s) | T_PFP (s) | effort run: T_1stgen (s) | actual elapsed (s) | "
             "T_run > T_1stgen |", "|---|---|---|---|---|---|---|"]
    for g in ALGOS:
        for a in analyses:
            s = ix_stats(a, g)
            ok = all(e["t_run_exceeds_first_gen"] for e in a["effort"][g])
            lines.append(f"| {LABEL[g]} | {a['app']} | {_cell(s['T_total'], 3)} | {_cell(s['T_PFP'], 3)} | "
                         f"{_cell(s['T_1stgen'], 3)} | {_cell(s['elapsed'], 3)} | "
                         f"{'yes, every seed' if ok else 'NO (AE not computed for those seeds)'} |")
    return lines + [""]


def table_x(analyses: list) -> list:
    """Markdown of Table X for app1 and app5 (when they were run)."""
    lines = ["| app | FL | ANN | ACO | MGA | NSGA-II paper | HMODE paper | NSGA-II ours: compromise F1 | "
             "HMODE ours: compromise F1 | NSGA-II ours: min F1, best seed | HMODE ours: min F1, best seed |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for a in analyses:
        if a["app"] not in PAPER_X:
            continue
        P, m = PAPER_X[a["app"]], a["metrics"]
        c = {g: _cell(stats([x["F1_compromise"] for x in m[g]])) for g in ALGOS}
        lo = {g: _fmt(stats([x["min_F1"] for x in m[g]])["min"]) for g in ALGOS}
        lines.append(f"| {a['app']} | {P['FL']} | {P['ANN']} | {P['ACO']} | {P['MGA']} | {P['NSGA-II']} | "
                     f"{P['HMODE']} | {c['nsga2']} | {c['hmode']} | {lo['nsga2']} | {lo['hmode']} |")
    return lines + [""]


def _param_stat(cells: dict, key, which="min_F1") -> dict:
    return stats([c[which] for c in cells.get(key, [])])


def table_i(cells: dict) -> list:
    """Table I: NSGA-II min F1 on app1 (median over seeds), ours / paper per cell."""
    lines = ["| MP \\ CP | " + " | ".join(str(c) for c in TABLE_I_CP) + " |", "|---" * (len(TABLE_I_CP) + 1) + "|"]
    for mp in TABLE_I_MP:
        row = [f"{_fmt(_param_stat(cells, ('nsga2', ('cp', cp), ('mp', mp)))['median'])} / {p}"
               for cp, p in zip(TABLE_I_CP, PAPER_I[mp])]
        lines.append(f"| {mp} | " + " | ".join(row) + " |")
    return lines + [""]


def table_ii(cells: dict) -> list:
    """Table II: HMODE min F1 on app1 (median over seeds) against CR, ours / paper."""
    lines = ["| CR | min F1 ours (median; min–max) | compromise F1 ours (median) | F1 paper |", "|---|---|---|---|"]
    for cr, p in PAPER_II.items():
        key = ("hmode", ("CR", cr))
        lines.append(f"| {cr} | {_cell(_param_stat(cells, key))} | "
                     f"{_fmt(_param_stat(cells, key, 'F1_compromise')['median'])} | {p} |")
    return lines + [""]


# claims: (name, metric key in run metrics or effort, higher is better, source in the paper)
CLAIMS = (("mu_avg of the compromise", "mu_avg", True, "Tables IV–VIII, conclusion (4)"),
          ("RNI", "rni", True, "Table IX, text (1), conclusion (5)"),
          ("SSM (lower = better, Sec. 4.3)", "ssm", False, "text (2), conclusion (5)"),
          ("AE", "ae", False, "Table IX, text (3), conclusion (4)"),
          ("OO", "oo", False, "Table IX, text (3), conclusion (4)"),
          ("number of non-dominated solutions (front size)", "n_front", True, "Figs. 12–16, conclusion (5)"),
          ("travel time of the compromise (F1)", "F1_compromise", False, "Table X, conclusion (9)"),
          ("hypervolume (not in the paper)", "hv", True, "'best Pareto fronts', conclusion (7)"),
          ("IGD+ (not in the paper)", "igd_plus", False, "'better convergence', text (4)"))


def claim_check(analyses: list, key: str, higher: bool) -> dict:
    """In how many applications HMODE's median is better, and in how many seed pairs."""
    apps_better, pairs_better, pairs, n_apps = 0, 0, 0, 0
    for a in analyses:
        src = a["effort"] if key == "ae" else a["metrics"]
        v = {g: {x["seed"]: x[key] for x in src[g]} for g in ALGOS}
        med = {g: stats(v[g].values())["median"] for g in ALGOS}
        sign = 1 if higher else -1
        n_apps += bool(np.isfinite(med["hmode"]) and np.isfinite(med["nsga2"]))
        apps_better += bool(sign * (med["hmode"] - med["nsga2"]) > 0)
        for k in v["hmode"]:
            h, n = v["hmode"][k], v["nsga2"].get(k)
            if n is not None and np.isfinite(h) and np.isfinite(n):
                pairs += 1
                pairs_better += bool(sign * (h - n) > 0)
    verdict = ("no data" if n_apps == 0 else "supported" if apps_better == n_apps
               else "not supported" if apps_better == 0 else "mixed")
    return {"apps_better": apps_better, "n_apps": n_apps, "pairs_better": pairs_better, "pairs": pairs,
            "verdict": verdict}


def discussion(analyses: list) -> list:
    """The claims table (generated) and the paper's inconsistencies."""
    lines = ["| paper's claim: HMODE better on | where | apps with HMODE's median better | seed pairs with "
             "HMODE better | verdict from our runs |", "|---|---|---|---|---|"]
    for name, key, higher, where in CLAIMS:
        c = claim_check(analyses, key, higher)
        lines.append(f"| {name} | {where} | {c['apps_better']}/{c['n_apps']} | {c['pairs_better']}/{c['pairs']} | "
                     f"{c['verdict']} |")
    return lines + [""] + observations(analyses) + [""] + _inconsistencies()


def _median_over(analyses: list, alg: str, key: str, src: str = "metrics") -> float:
    return stats([x[key] for a in analyses for x in a[src][alg]])["median"]


def observations(analyses: list) -> list:
    """Data-driven remarks that qualify the verdicts above (medians over all apps and seeds)."""
    med = {(g, k): _median_over(analyses, g, k) for g in ALGOS for k in ("n_front", "ssm", "oo", "hv", "rni")}
    ae = {g: _median_over(analyses, g, "ae", "effort") for g in ALGOS}
    return [
        "What qualifies these verdicts (medians over all applications and seeds):",
        "",
        f"* **Front size.** NSGA-II ends with {med[('nsga2', 'n_front')]:.0f} feasible non-dominated solutions, "
        f"HMODE with {med[('hmode', 'n_front')]:.0f}; RNI {med[('nsga2', 'rni')]:.2f} against "
        f"{med[('hmode', 'rni')]:.2f}. SSM (Deb's Δ) measures evenness and reach of the extremes, not how many "
        f"points there are or how good they are: HMODE's SSM is {_cmp(med, 'ssm')} "
        f"({med[('hmode', 'ssm')]:.3f} against {med[('nsga2', 'ssm')]:.3f}) and its HV {_cmp(med, 'hv')} "
        f"({med[('hmode', 'hv')]:.3f} against {med[('nsga2', 'hv')]:.3f}); read them together.",
        f"* **Cost.** OO {med[('hmode', 'oo')]:.3f} (HMODE) against {med[('nsga2', 'oo')]:.3f} (NSGA-II) and AE "
        f"{ae['hmode']:.3g} against {ae['nsga2']:.3g} s per evaluation: HMODE's mating is cheaper per "
        "generation than NSGA-II's tournament and duplicate elimination (`docs/hmode.md`), so it does more "
        "evaluations in the same time. These two are timing measurements, sensitive to machine load.",
        f"* **Convergence.** With the paper's CR = 0.95 and 100 generations HMODE's median HV is {_cmp(med, 'hv')} "
        "than NSGA-II's (see also IGD+ and the compromise travel times above); `docs/hmode.md` found the paper "
        "preset behind pymoo's NSGA-II on ZDT1-3 at this budget too. Nothing was tuned here.",
    ]


def _cmp(med: dict, key: str) -> str:
    h, n = med[("hmode", key)], med[("nsga2", key)]
    return "lower" if h < n else "higher" if h > n else "equal"


def _f2_ratio_text() -> str:
    worst = max((P[g][1] / (2 * P[g][0]), app, g) for app, P in PAPER_AFMF.items() for g in ALGOS)
    best = min(P[g][1] / (2 * P[g][0]) for P in PAPER_AFMF.values() for g in ALGOS)
    return (f"every compromise in Tables IV–VIII has F2 / (2 F1) between {best:.2f} and {worst[0]:.2f} "
            f"(the highest: {worst[1]}, {LABEL[worst[2]]})")


def _inconsistencies() -> list:
    P1 = PAPER_AFMF["app1"]
    return [
        "Where the paper is inconsistent with itself (these are facts about the paper, not about our runs):",
        "",
        "* **SSM direction.** Section 4.3 says a *low* SSM means a good spread and the text after Table IX "
        "says HMODE gives the *minimum* SSM, yet Table IX prints HMODE 0.973–0.986 against NSGA-II 0.804–0.872. "
        "We keep eq. 25 as written (lower is better) and judge the claim by that.",
        f"* **Table IV's mu_avg does not follow eq. 23.** From its own F_min, F_max and compromise rows eq. 23 "
        f"gives {eq23(P1, 'nsga2'):.4f} (NSGA-II) and {eq23(P1, 'hmode'):.4f} (HMODE) for the printed "
        f"{P1['nsga2'][2]} and {P1['hmode'][2]}; Tables V–VIII agree with eq. 23 to about 1e-4 (last column of "
        "each table above).",
        "* **F2 exceeds what the torque limit allows.** With |tau_r|, |tau_l| <= tau_max the integrand of F2 is "
        f"at most 2, so F2 <= 2 T; {_f2_ratio_text()}. The paper's F2 cannot be the same quantity under the "
        "same limits (`docs/formulation.md`), so our F2 column is not comparable with the paper's; only F1 "
        "and the dimensionless indicators are.",
        "* **N_eval in Table IX is not a whole number of generations.** Generational NSGA-II and HMODE with "
        "a population of 100 evaluate 100 individuals per generation, yet the table gives 105–161 evaluations "
        "in 2 s, barely more than the initial population. Either the paper counts differently or its 2 s "
        "ended inside the second generation; at its 0.012–0.019 s per evaluation, 100 evaluations alone take "
        "1.2–1.9 s, so its T_run = 2 s can hardly exceed a T_1stgen that includes the first offspring "
        "generation. Our evaluation is vectorised and orders of magnitude faster, so our N_eval and AE are "
        "not comparable with the paper's in absolute terms; only the ranking of the two algorithms is.",
        "* **Table X's 'optimal travel time' is the compromise's F1** (22.4 and 21.2 for app1 are Table IV's "
        "NSGA-II and HMODE rows, 24.4 and 22.6 for app5 Table VIII's), not the front's minimum F1; Table I's "
        "best cell (22.4) and Table II's CR = 0.95 (21.2) are the same numbers. We give both.",
        "* **app1 does not reach the paper's F_min** with our calibrated scene: with the paper's robot "
        "(angular acceleration <= 1/39 rad/s^2) the detour around obstacle 1 needs >= 14.5 s of turning alone "
        "and the paper's budget finds about 1.5–1.6 times its 20.7 s (`docs/calibration.md`; Table X above has this reproduction's values). Apps 2–5 were "
        "calibrated so that NSGA-II's min F1 is within ±25 % of the paper's F_min; that calibration used "
        "NSGA-II only, which may favour it.",
    ]


def run_facts(s: Settings, command: str, walls: dict, git: str) -> list:
    """The report's header bullets: command, date, wall times, machine, budget."""
    param = f", parameter study {walls['param_study']:.0f} s" if s.param_study else ""
    return [f"* Command: `{command}`",
            f"* Date: {datetime.datetime.now().astimezone().isoformat(timespec='minutes')}; wall time "
            f"{walls['total']:.0f} s in all (main and effort runs {walls['main_and_effort']:.0f} s{param}; "
            f"the rest is analysis and figures) on {s.workers} worker process(es); machine: {platform.platform()}, "
            f"Python {platform.python_version()}, pymoo {_pymoo_version()}; code {git}.",
            f"* Budget: pop {s.pop_size}, {s.n_gen} generations, seeds 1–{s.seeds}, both paper presets "
            "(`make_preset('nsga2' | 'hmode')`, corridor initial sampling); effort runs with "
            f"`(\"time\", {s.t_run})`.",
            "* Timings were taken with the worker processes running side by side (one per core), so OO and AE "
            "include that load; they are comparable between the two algorithms, which ran interleaved. "
            f"Load average (1 min) at the end: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores (other "
            "processes on the machine also perturb the timings; see the T_1stgen column below)."]


def _pymoo_version() -> str:
    import pymoo
    return pymoo.__version__


def git_version() -> str:
    """``git describe --always --dirty`` of the package's repository, or 'unknown'."""
    try:
        out = subprocess.run(["git", "describe", "--always", "--dirty"], cwd=Path(__file__).parent,
                             capture_output=True, text=True, timeout=10)
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


# ----------------------------------------------------------------------------------------------
# figures
# ----------------------------------------------------------------------------------------------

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
    from .viz import files as plotting

    app = a["app"]
    problem = WMRProblem(app)
    paths, best, fronts, highlight, chosen = _figure_inputs(a, mains, problem)
    T = max([s.t[-1] for s in paths.values()] or [problem.scene.duration_bounds[1] * problem.scene.segments])
    times = np.linspace(0.0, T, 5)
    seeds = ", ".join(f"{LABEL[g]} seed {k}" for g, k in chosen.items())
    p = plotting.compromise_paths_figure(
        problem.scene, paths, out_dir / f"fig{FIG_PATHS[app]:02d}_{app}_paths.png", times=times,
        title=f"Fig. {FIG_PATHS[app]}: {app}, compromise paths of the median-HV runs ({seeds})\n"
              f"moving items and robot positions (dots) at t = {', '.join(f'{t:.1f}' for t in times)} s")
    f = plotting.fronts_comparison_figure(
        fronts, out_dir / f"fig{FIG_FRONTS[app]:02d}_{app}_fronts.png", highlight=highlight, best=best,
        title=f"Fig. {FIG_FRONTS[app]}: {app}, feasible fronts of all seeds (thin) and of the median-HV run (bold)")
    return {"paths": p, "fronts": f, "seeds": chosen, "times": times}


# ----------------------------------------------------------------------------------------------
# report assembly and the entry point
# ----------------------------------------------------------------------------------------------


def validate(s: Settings) -> None:
    """Raise ValueError for settings that cannot be run."""
    from .indicators.reference import REFERENCE
    bad = [a for a in s.apps if a not in REFERENCE]
    if not s.apps or bad:
        raise ValueError(f"apps: expected a non-empty subset of {', '.join(REFERENCE)}, got {', '.join(s.apps)}")
    for key in ("seeds", "pop_size", "n_gen", "workers", "param_seeds"):
        require_int(key, getattr(s, key), 1)
    if not s.t_run > 0:
        raise ValueError(f"t_run: expected a positive number of seconds, got {s.t_run!r}")


def default_command(s: Settings, out_dir, report_path) -> str:
    """The ``wmr-plan reproduce`` command line equivalent to the settings (budget options excluded)."""
    cmd = f"wmr-plan reproduce --apps {','.join(s.apps)} --seeds {s.seeds} --workers {s.workers} --out {out_dir}"
    cmd += f" --report {report_path}" if report_path else ""
    cmd += " --param-study" if s.param_study else ""
    if (s.pop_size, s.n_gen, s.t_run) != (100, 100, 2.0):
        cmd += f"  [internal: pop_size={s.pop_size}, n_gen={s.n_gen}, t_run={s.t_run}]"
    return cmd


def _method_section(s: Settings, analyses: list) -> list:
    from .indicators.reference import SOURCE
    lines = ["## How the numbers are obtained", "",
             "* Each cell is **our median over the seeds, with (min–max)**, next to the paper's value.",
             "* **Front** of a run: the feasible members of pymoo's `res.opt`. **F_min, F_max** (Tables IV–VIII): "
             "`union_bounds` of the NSGA-II and HMODE fronts of the *same seed* (the paper prints one shared row); "
             "each algorithm's compromise is the AFMF (eq. 23) maximum of its front under those bounds.",
             "* **RNI** (eq. 24): feasible non-dominated members of the final population `res.pop` / pop size.",
             "* **SSM** (eq. 25, raw objective values as in the paper): `ssm(front, extremes)` with the extremes "
             "taken from the **reference front = non-dominated union of all runs of both algorithms on that "
             "application** (its min-F1 and its min-F2 end points). Lower is better.",
             "* **OO** (eq. 26): T_total = wall time of `minimize` in the main run, T_PFP = time inside the problem's "
             "`_evaluate` measured by `TimedProblem`.",
             f"* **AE** (eq. 27): a separate run per (app, algorithm, seed) with pymoo's `(\"time\", {s.t_run})` "
             "termination; AE = T_run / N_eval, N_eval = the evaluator's count when pymoo stopped. T_1stgen = time "
             "from the call of `minimize` to the end of the first offspring generation (pymoo iteration 2, which "
             "includes the initial population); T_run > T_1stgen is checked per run (table below).",
             "* **HV and IGD+** (not in the paper): fixed normalisation per application from "
             "`wmr_pymoo/reference.py`; HV reference point 1.1 in normalised coordinates; IGD+ against the "
             "reference front above. " + SOURCE, "",
             "| app | ideal (F1, F2) | nadir (F1, F2) | reference front size |", "|---|---|---|---|"]
    for a in analyses:
        n = a["normalization"]
        lines.append(f"| {a['app']} | ({n['ideal'][0]:g}, {n['ideal'][1]:g}) | ({n['nadir'][0]:g}, "
                     f"{n['nadir'][1]:g}) | {len(a['reference_front'])} |")
    return lines + [""]


def _figure_section(analyses: list, figures: dict, rel) -> list:
    lines = ["## Figures 7–11: compromise paths", "",
             "Each application's scene with both algorithms' compromise paths, from each algorithm's median-HV "
             "seed; moving obstacles (and app5's goal) drawn at five times from 0 to the longer T, with the "
             "robot's positions at those times as dots.", ""]
    for a in analyses:
        f = figures[a["app"]]
        lines += [f"![Fig. {FIG_PATHS[a['app']]}, {a['app']}]({rel(f['paths'])})", ""]
    lines += ["## Figures 12–16: fronts", "",
              "Feasible fronts of every seed (thin) with the median-HV seed's front bold and its compromise "
              "starred.", ""]
    for a in analyses:
        f = figures[a["app"]]
        lines += [f"![Fig. {FIG_FRONTS[a['app']]}, {a['app']}]({rel(f['fronts'])})", ""]
    return lines


def _param_section(s: Settings, cells: dict, command: str) -> list:
    if not s.param_study:
        return ["## Tables I and II (parameter study)", "",
                "Not run for this report (add `--param-study`).", ""]
    return (["## Table I: NSGA-II, crossover × mutation probability, min F1 on app1 (s)", "",
             f"Median over seeds 1–{s.param_seeds} (fewer seeds than the main tables) of each run's minimum F1; "
             "cell = ours / paper. Same budget and operators as the preset otherwise.", ""]
            + table_i(cells)
            + ["## Table II: HMODE, crossover constant CR, F1 on app1 (s)", "",
               f"Seeds 1–{s.param_seeds}.", ""] + table_ii(cells))


def build_report(s: Settings, analyses: list, cells: dict, figures: dict, report_path: Path, command: str,
                 walls: dict) -> str:
    """The whole REPORT.md text."""
    rel = lambda p: Path(p).resolve().relative_to(report_path.parent.resolve()).as_posix()  # noqa: E731
    lines = ["# Reproduction of Jeyaraj et al.'s Tables I–X and Figures 7–16 with wmr_pymoo", "",
             "Generated by `wmr_pymoo.reproduce` (`wmr-plan reproduce`); every number here is computed from the "
             "runs of this command, which also writes them all at full precision to `results.json` in its "
             "output folder.", ""]
    lines += run_facts(s, command, walls, git_version()) + [""] + _method_section(s, analyses)
    lines += ["## Tables IV–VIII: extreme values and best compromise", "",
              "F2 is **not comparable** with the paper's (see the discussion); F1 and mu_avg are.", ""]
    for a in analyses:
        lines += table_afmf(a)
    lines += ["## Table IX: performance metrics", "", "HV, IGD+ and the front size are additions.", ""]
    lines += table_ix(analyses) + ["Measured times behind OO and AE:", ""] + table_timing(analyses)
    lines += ["## Table X: travel time against Patle et al.", "",
              "Patle et al.'s and the paper's numbers are quoted from the paper's Table X. Ours: the compromise's "
              "F1 (median (min–max) over seeds, as in Tables IV and VIII) and the lowest F1 on any seed's front.", ""] + table_x(analyses)
    lines += _param_section(s, cells, command) + _figure_section(analyses, figures, rel)
    lines += ["## Discussion", "",
              "Verdicts are mechanical: *supported* if HMODE's median is better in every application where both "
              "medians exist, *not supported* if in none, *mixed* otherwise; ties count as not better. With "
              f"{s.seeds} seed(s) per cell, differences of a few percent are within the seed-to-seed spread "
              "shown as (min–max) above.", ""] + discussion(analyses)
    return "\n".join(lines) + "\n"


def _json_runs(results: list) -> list:
    return [{k: v for k, v in r.items()} for r in results]


def reproduce(settings: Settings, out_dir, report_path=None, command: str | None = None, progress=print) -> dict:
    """Run the reproduction and write REPORT.md (or ``report_path``), results.json and the figures.

    Parameters
    ----------
    settings : Settings
    out_dir : str or Path
        Folder of the figures and ``results.json`` (created if needed).
    report_path : str or Path, optional
        Markdown report (default ``out_dir/REPORT.md``); image links are relative to it, so it must
        lie in ``out_dir`` or above it.
    command : str, optional
        Command line stated in the report (default: the equivalent ``wmr-plan reproduce`` call).
    progress : callable
        Called with one line per finished run.

    Returns
    -------
    dict
        ``report``, ``results_json``, ``analyses``, ``runs``, ``param_cells``, ``figures``, ``wall`` (s:
        ``main_and_effort``, ``param_study``, ``total`` including figures).
    """
    validate(settings)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    report = Path(report_path) if report_path else out / "REPORT.md"
    command = command or default_command(settings, out_dir, report_path)
    t0 = time.perf_counter()
    runs = execute(make_jobs(settings), settings.workers, progress)
    walls = {"main_and_effort": time.perf_counter() - t0}
    runs += execute(param_jobs(settings), settings.workers, progress)
    walls["param_study"] = time.perf_counter() - t0 - walls["main_and_effort"]
    pick = lambda kind, app: [r for r in runs if r["kind"] == kind and r["app"] == app]  # noqa: E731
    analyses = [analyse_app(app, pick("main", app), pick("effort", app)) for app in settings.apps]
    cells = analyse_params([r for r in runs if r["kind"] == "param"])
    figures = {a["app"]: make_figures(a, pick("main", a["app"]), out) for a in analyses}
    walls["total"] = time.perf_counter() - t0
    atomic_write_text(report, build_report(settings, analyses, cells, figures, report, command, walls))
    data = {"settings": asdict(settings), "command": command, "wall_time": walls, "analyses": analyses,
            "param_cells": [{"key": list(k), "runs": v} for k, v in cells.items()], "runs": _json_runs(runs)}
    results_json = write_json(out / "results.json", data)
    return {"report": report, "results_json": results_json, "analyses": analyses, "runs": runs,
            "param_cells": cells, "figures": figures, "wall": walls}
