"""From the per-run result files to metrics, statistics, figures and ``REPORT.md``.

Metrics of a run (its final feasible non-dominated front ``front_F``):

* **HV**: ``metrics.hypervolume`` after normalising with the problem's ``ideal``/``nadir`` (column
  min/max of the reference front), reference point 1.1 in every coordinate (max 1.21).
* **IGD+**: ``metrics.igd_plus`` to the reference front, same normalisation (inf: no feasible point).
* **SSM**: ``metrics.ssm`` (Deb's Delta, eq. 25 of the paper) on the normalised front, extremes = the
  reference front's end points; lower is better; undefined without a feasible point.
* **RNI**, **feasible fraction** of the final population, **evaluations**, **wall time** (from the run).

Reference front: pymoo's true front for the standard problems (``suite.PF_POINTS`` points); for the
WMR applications the non-dominated union of the final fronts of *all* runs of that application in
the output folder (every algorithm and seed), written to ``reference_fronts/<app>.csv`` with a JSON
sidecar saying how it was made.
"""
from __future__ import annotations

import datetime as _dt
import json
import os
from pathlib import Path
import platform

import numpy as np

from ..export import atomic_write_text, write_csv, write_json
from ..indicators import Normalization, hypervolume, igd_plus, non_dominated_mask, ssm
from . import stats
from .runner import load_result
from .suite import ALGORITHMS, PROBLEMS, true_front

REFERENCE = "hmode"
REF_FACTOR = 1.1


def load_results(runs_dir, runs=None) -> list[dict]:
    """Every valid result in the runs folder (or only those of ``runs``)."""
    runs_dir = Path(runs_dir)
    if runs is not None:
        recs = [load_result(runs_dir / r.relpath) for r in runs]
    else:
        recs = [load_result(p) for p in sorted(runs_dir.glob("*/*/seed*.json"))]
    return [r for r in recs if r is not None]


def _F(x):
    a = np.asarray(x, dtype=float)
    return a.reshape(-1, 2) if a.size else np.empty((0, 2))


def reference_front(problem: str, records: list[dict]):
    """(front, info): pymoo's true front, or the non-dominated union of the runs' final fronts."""
    spec = PROBLEMS[problem]
    if not spec.is_app:
        pf = true_front(problem)
        return pf, {"source": f"pymoo {spec.factory} pareto_front(), {len(pf)} points"}
    U = np.vstack([_F(r["front_F"]) for r in records] + [np.empty((0, 2))])
    if len(U) == 0:
        return None, {"source": "no feasible point in any run"}
    ND = np.unique(U[non_dominated_mask(U)], axis=0)
    ND = ND[np.argsort(ND[:, 0])]
    algos = sorted({r["spec"]["algorithm"] for r in records})
    seeds = sorted({r["spec"]["seed"] for r in records})
    budgets = sorted({r["spec"]["budget"] for r in records})
    return ND, {"source": "non-dominated union of the final feasible fronts of all runs of this problem",
                "n_runs": len(records), "algorithms": algos, "seeds": seeds, "budgets": budgets,
                "n_union_points": int(len(U)), "n_points": int(len(ND))}


def normalization_of(pf):
    ideal, nadir = pf.min(axis=0), pf.max(axis=0)
    nadir = np.where(nadir > ideal, nadir, ideal + 1.0)  # degenerate objective
    return Normalization(ideal, nadir)


def run_metrics(rec, pf, norm) -> dict:
    F = _F(rec["front_F"])
    if pf is None:
        return {"hv": 0.0, "igd_plus": float("inf"), "ssm": None}
    ends = pf[[np.argmin(pf[:, 0]), np.argmax(pf[:, 0])]]
    return {
        "hv": hypervolume(F, norm.ideal, norm.nadir, REF_FACTOR),
        "igd_plus": igd_plus(F, pf, norm.ideal, norm.nadir),
        "ssm": ssm(F, extremes=ends, normalization=norm) if len(F) else None,
    }


def convergence(rec, norm):
    """(n_eval, HV) after every generation of a run."""
    if norm is None:
        return [h["n_eval"] for h in rec["history"]], [0.0] * len(rec["history"])
    return ([h["n_eval"] for h in rec["history"]],
            [hypervolume(_F(h["F"]), norm.ideal, norm.nadir, REF_FACTOR) for h in rec["history"]])


def _median_curve(curves):
    """Median HV over seeds on the evaluations grid of the first run (all runs share it)."""
    if not curves:
        return [], []
    grid = np.unique(np.concatenate([np.asarray(c[0], dtype=float) for c in curves]))
    vals = []
    for x, y in curves:
        x, y = np.asarray(x, float), np.asarray(y, float)
        idx = np.searchsorted(x, grid, side="right") - 1  # HV of the last generation done at <= grid
        vals.append(np.where(idx >= 0, y[np.clip(idx, 0, None)], np.nan))
    with np.errstate(all="ignore"):
        med = np.nanmedian(np.vstack(vals), axis=0)
    return grid.tolist(), med.tolist()


def attainment(recs, level=50.0):
    """The ``level``% empirical attainment surface of a set of runs (moocore), or None."""
    try:
        import moocore
    except ImportError:  # optional
        return None
    pts, sets = [], []
    for k, r in enumerate(recs):
        F = _F(r["front_F"])
        if len(F):
            pts.append(F)
            sets.append(np.full(len(F), k + 1))
    if not pts:
        return None
    # runs without a feasible point attain nothing: they count in the denominator
    n_runs = len(recs)
    n_with = len(pts)
    need = level / 100.0 * n_runs  # runs that must attain a point
    if n_with < need:
        return np.empty((0, 2))
    pct = min(100.0, level * n_runs / n_with)
    E = moocore.eaf(np.vstack(pts), np.concatenate(sets), percentiles=[pct])
    S = E[:, :2]
    return S[np.argsort(S[:, 0])]


def analyse(out, runs, skipped, runs_dir=None) -> dict:
    """Metrics, statistics and curves of every problem present in ``runs``."""
    out = Path(out)
    records = load_results(runs_dir or out / "runs", runs)
    problems = list(dict.fromkeys(r.problem for r in runs))
    algorithms = list(dict.fromkeys(r.algorithm for r in runs))
    by_prob = {p: [r for r in records if r["spec"]["problem"] == p] for p in problems}
    have = {(r["spec"]["problem"], r["spec"]["algorithm"], r["spec"]["seed"]) for r in records}
    missing = []
    for r in runs:
        if (r.problem, r.algorithm, r.seed) not in have:
            e = Path(runs_dir or out / "runs") / r.relpath.replace(".json", ".error.json")
            try:
                why = json.loads(e.read_text())["error"]
            except (OSError, ValueError, KeyError):
                why = "no result file (not run yet or interrupted)"
            missing.append([r.problem, r.algorithm, r.seed, why])
    result = {"problems": {}, "skipped": [list(s) for s in skipped], "n_runs": len(records),
              "n_planned": len(runs), "missing": missing}
    refdir = out / "reference_fronts"
    for p in problems:
        recs = by_prob[p]
        pf, info = reference_front(p, recs)
        if PROBLEMS[p].is_app and pf is not None:
            refdir.mkdir(parents=True, exist_ok=True)
            write_csv(refdir / f"{p}.csv", ["T_s", "effort"], pf)
            write_json(refdir / f"{p}.json", info)
        norm = normalization_of(pf) if pf is not None else None
        per_alg = {}
        for a in algorithms:
            ra = sorted((r for r in recs if r["spec"]["algorithm"] == a), key=lambda r: r["spec"]["seed"])
            if not ra:
                continue
            ms = [run_metrics(r, pf, norm) for r in ra]
            curves = [convergence(r, norm) for r in ra]
            per_alg[a] = {
                "seeds": [r["spec"]["seed"] for r in ra],
                "hv": [m["hv"] for m in ms],
                "igd_plus": [m["igd_plus"] for m in ms],
                "ssm": [m["ssm"] for m in ms],
                "rni": [r["rni"] for r in ra],
                "feasible_fraction": [r["feasible_fraction"] for r in ra],
                "n_front": [r["n_front"] for r in ra],
                "n_eval": [r["n_eval"] for r in ra],
                "wall_s": [r["wall_s"] for r in ra],
                "eval_s": [r["eval_s"] for r in ra],
                "convergence_median": _median_curve(curves),
                "attainment_50": attainment(ra),
            }
        cmp_hv = stats.compare_to_reference({a: v["hv"] for a, v in per_alg.items()}, REFERENCE, True)
        cmp_igd = stats.compare_to_reference({a: v["igd_plus"] for a, v in per_alg.items()}, REFERENCE, False)
        result["problems"][p] = {
            "reference_front": info,
            "normalization": None if norm is None else {"ideal": norm.ideal.tolist(), "nadir": norm.nadir.tolist()},
            "reference_front_points": None if pf is None else pf,
            "algorithms": per_alg,
            "vs_hmode_hv": cmp_hv,
            "vs_hmode_igd_plus": cmp_igd,
        }
    med_hv = {p: {a: stats.median_iqr(v["hv"])[0] for a, v in d["algorithms"].items()}
              for p, d in result["problems"].items()}
    med_igd = {p: {a: stats.median_iqr(v["igd_plus"])[0] for a, v in d["algorithms"].items()}
               for p, d in result["problems"].items()}
    result["average_rank_hv"] = stats.average_ranks(med_hv, True)
    result["average_rank_igd_plus"] = stats.average_ranks(med_igd, False)
    return result


# ---------------------------------------------------------------------------------------------
# figures and markdown
# ---------------------------------------------------------------------------------------------


def make_figures(analysis, out) -> dict:
    from ..viz.benchmark import benchmark_attainment_figure, benchmark_boxplot_figure, benchmark_convergence_figure

    out = Path(out)
    figdir = out / "figures"
    figdir.mkdir(parents=True, exist_ok=True)
    labels = {a: s.label for a, s in ALGORITHMS.items()}
    probs = analysis["problems"]
    files = {}
    curves = {p: {a: v["convergence_median"] for a, v in d["algorithms"].items()} for p, d in probs.items()}
    files["convergence"] = benchmark_convergence_figure(curves, figdir / "convergence_hv.png", labels=labels)
    hv = {p: {a: v["hv"] for a, v in d["algorithms"].items()} for p, d in probs.items()}
    files["boxplot_hv"] = benchmark_boxplot_figure(hv, figdir / "boxplot_hv.png", labels=labels,
                                                   ylabel="hypervolume (normalised, ref 1.1)")
    igd = {p: {a: v["igd_plus"] for a, v in d["algorithms"].items()} for p, d in probs.items()}
    files["boxplot_igd_plus"] = benchmark_boxplot_figure(igd, figdir / "boxplot_igd_plus.png", labels=labels,
                                                         ylabel="IGD+ (normalised; log scale)", log=True)
    eaf = {}
    for p, d in probs.items():
        surf = {a: v["attainment_50"] for a, v in d["algorithms"].items() if v["attainment_50"] is not None}
        if surf:
            pf = d["reference_front_points"]
            eaf[p] = {"surfaces": surf, "reference": pf}
    if eaf:
        files["attainment"] = benchmark_attainment_figure(eaf, figdir / "attainment_50.png", labels=labels)
    return {k: str(Path(v).relative_to(out)) for k, v in files.items()}


def _cell(values, spec=".4g"):
    med, q1, q3 = stats.median_iqr(values)
    if med is None:
        return "—"
    return f"{stats.fmt(med, spec)} ({stats.fmt(q3 - q1 if np.isfinite(q3 - q1) else float('inf'), '.2g')})"


def min_holm_p(n_seeds: int, n_comparisons: int) -> float:
    """Smallest Holm-adjusted p a comparison can reach: complete separation of n vs n values."""
    if n_comparisons < 1:
        return 1.0
    _, p = stats.ranksum(list(range(n_seeds)), list(range(n_seeds, 2 * n_seeds)))
    return min(1.0, n_comparisons * p)


def render_markdown(analysis, meta, figures) -> str:
    labels = {a: s.label for a, s in ALGORITHMS.items()}
    L = ["# Benchmark: HMODE against pymoo's algorithms", ""]
    L.append(f"Command: `{meta['command']}`  ")
    L.append(f"Grid: {len(meta['problems'])} problems × {len(meta['algorithms'])} algorithms × seeds "
             f"{meta['seeds'][0]}..{meta['seeds'][-1]} ({len(meta['seeds'])}), budget {meta['budget']} evaluations "
             f"per run, population {meta['pop_size']}; {analysis['n_runs']} of {analysis['n_planned']} runs have a "
             f"result file.  ")
    L.append(f"Machine: {meta['machine']}; Dask: {meta['dask']}; generated {meta['generated']}.")
    if meta.get("note"):
        L += ["", meta["note"]]
    L += ["", "## How to read this", "",
          "* Every algorithm gets the same number of evaluations (`--budget`) and population 100. On the WMR "
          "applications all start from the same corridor sampling; on the standard problems from pymoo's uniform "
          "random sampling. Algorithm settings: see the table at the end.",
          "* **HV**: hypervolume of the run's final feasible non-dominated front after normalising with the "
          "reference front's ideal and nadir, reference point 1.1 in both objectives (max 1.21); higher is better. "
          "**IGD+** to the reference front, same normalisation; lower is better; inf = no feasible point. "
          "**SSM** (eq. 25, Deb's Δ) on the normalised front; lower is better. **RNI**: feasible non-dominated "
          "share of the final population. Cells give the median over seeds and, in parentheses, the IQR "
          "(q3 − q1).",
          "* Reference fronts: pymoo's true front for the standard problems; for app1–app5 the non-dominated union "
          "of the final fronts of all runs in this report (`reference_fronts/appN.csv`, how it was made in "
          "`reference_fronts/appN.json`). app HV values are therefore relative to the best found by any algorithm.",
          "* **vs HMODE**: two-sided Wilcoxon rank-sum test (`scipy.stats.ranksums`) of each algorithm's per-seed "
          "values against HMODE's, Holm-corrected over the algorithms compared on that problem; α = 0.05. "
          "From HMODE's side: **W** = HMODE significantly better, **L** = significantly worse, **T** = no "
          "significant difference.",
          ""]
    probs = analysis["problems"]
    # summary W/T/L
    L += ["## HMODE against each algorithm (hypervolume)", "",
          "Number of problems on which HMODE wins / ties / loses against the algorithm (HV, Holm-corrected rank-sum "
          "test).", ""]
    n_seeds = len(meta["seeds"])
    n_cmp = max(len(d["vs_hmode_hv"]) for d in probs.values()) if probs else 0
    p_min = min_holm_p(n_seeds, n_cmp)
    if n_cmp and p_min >= stats.ALPHA:
        L += [f"**With {n_seeds} seeds per algorithm no difference can be significant here:** the smallest "
              f"two-sided rank-sum p of {n_seeds} against {n_seeds} values (complete separation) is "
              f"{min_holm_p(n_seeds, 1):.3g}, and Holm's correction over {n_cmp} comparisons makes it at best "
              f"{p_min:.3g} ≥ {stats.ALPHA}. Every verdict is therefore T; use 11 seeds (the default) or more.", ""]
    elif n_cmp:
        L += [f"With {n_seeds} seeds and {n_cmp} comparisons per problem the smallest attainable Holm-adjusted p "
              f"is {p_min:.2g}.", ""]
    L += ["| algorithm | W | T | L | problems |", "|---|--:|--:|--:|--:|"]
    algos = [a for a in meta["algorithms"] if a != REFERENCE]
    for a in algos:
        v = [probs[p]["vs_hmode_hv"][a]["verdict"] for p in probs if a in probs[p]["vs_hmode_hv"]]
        L.append(f"| {labels[a]} | {v.count('win')} | {v.count('tie')} | {v.count('loss')} | {len(v)} |")
    L += ["", "## Average rank over problems", "",
          "Rank of the median HV (and median IGD+) among the algorithms that ran on the problem (1 = best, ties "
          "averaged), averaged over the problems the algorithm ran on.", "",
          "| algorithm | mean rank HV | mean rank IGD+ | problems |", "|---|--:|--:|--:|"]
    rk_hv, rk_igd = analysis["average_rank_hv"], analysis["average_rank_igd_plus"]
    for a in sorted(rk_hv, key=lambda a: rk_hv[a]["mean_rank"]):
        L.append(f"| {labels[a]} | {rk_hv[a]['mean_rank']:.2f} | {rk_igd[a]['mean_rank']:.2f} | "
                 f"{rk_hv[a]['n_problems']} |")
    if analysis["skipped"]:
        L += ["", "## Not run", "", "| algorithm | problems | reason |", "|---|---|---|"]
        groups = {}
        for a, p, why in analysis["skipped"]:
            groups.setdefault((a, why), []).append(p)
        for (a, why), ps in groups.items():
            L.append(f"| {labels[a]} | {', '.join(ps)} | {why} |")
    if analysis.get("missing"):
        L += ["", "## Runs without a result", "",
              "These (problem, algorithm, seed) runs have no result; their medians and tests use the other seeds.",
              "", "| problem | algorithm | seed | error |", "|---|---|--:|---|"]
        for p, a, s, why in analysis["missing"]:
            L.append(f"| {p} | {labels[a]} | {s} | `{why}` |")
    L += ["", "## Per problem", ""]
    for p, d in probs.items():
        ref = d["reference_front"]
        L += [f"### {p}", "", f"Reference front: {ref['source']}" +
              (f" ({ref['n_points']} points from {ref['n_runs']} runs)" if "n_points" in ref else "") + ".", "",
              "| algorithm | HV | vs HMODE (p Holm) | IGD+ | vs HMODE (p Holm) | SSM | RNI | feasible | "
              "evals | wall (s) |", "|---|--:|:-:|--:|:-:|--:|--:|--:|--:|--:|"]
        for a, v in d["algorithms"].items():
            def vs(cmp):
                if a == REFERENCE:
                    return "ref"
                c = cmp.get(a)
                if c is None:
                    return "—"
                return f"{ {'win': 'W', 'tie': 'T', 'loss': 'L'}[c['verdict']]} ({stats.fmt(c['p_holm'], '.2g')})"
            L.append(f"| {labels[a]} | {_cell(v['hv'])} | {vs(d['vs_hmode_hv'])} | {_cell(v['igd_plus'])} | "
                     f"{vs(d['vs_hmode_igd_plus'])} | {_cell([s for s in v['ssm'] if s is not None], '.3f')} | "
                     f"{_cell(v['rni'], '.2f')} | {_cell(v['feasible_fraction'], '.2f')} | "
                     f"{int(np.median(v['n_eval']))} | {stats.fmt(float(np.median(v['wall_s'])), '.2f')} |")
        L.append("")
    if figures:
        L += ["## Figures", ""]
        cap = {"convergence": "Median HV over seeds against evaluations (HV of the feasible non-dominated set "
                              "of `algorithm.opt` after every generation).",
               "boxplot_hv": "Final HV per seed.", "boxplot_igd_plus": "Final IGD+ per seed (runs without a "
                                                                       "feasible point are not drawn).",
               "attainment": "Median (50 %) empirical attainment surfaces (moocore.eaf); a run without a feasible "
                             "point attains nothing. Grey: reference front."}
        for k, f in figures.items():
            L += [f"{cap.get(k, k)}", "", f"![{k}]({f})", ""]
    L += scaling_section(meta.get("scaling"))
    L += ["## Algorithms", "", "| name | algorithm | settings |", "|---|---|---|"]
    for a in meta["algorithms"]:
        s = ALGORITHMS[a]
        L.append(f"| `{a}` | {s.label} | {s.description or 'pymoo defaults, pop 100'} |")
    L += ["", f"Per-run records: `{meta.get('runs_dir', 'runs')}/<problem>/<algorithm>/seedNNN.json` (final front at "
          "full precision, per-generation fronts at 8 significant digits); one line per run with its metrics: "
          "`runs_summary.csv`; every computed value (medians, tests, curves, attainment surfaces): `analysis.json`.",
          ""]
    return "\n".join(L)


def scaling_section(sc) -> list[str]:
    """Markdown of ``benchmarks/bench_scaling.py``'s ``scaling.json`` (if it is in the output folder)."""
    if not sc:
        return []
    L = ["## Speed and scale", "", f"From `scaling.json`, made by `{sc.get('command', 'benchmarks/bench_scaling.py')}` "
         f"({sc.get('cpu_count')} cores, population {sc.get('pop')}; shared machine).", ""]
    if "eval" in sc:
        L += ["Evaluations per second of `WMRProblem` (one vectorized evaluation of the population, fcl clearance "
              "included), one core. Bar of the issue: 10,000/s on app3.", "",
              "| app | obstacles | evals/s | share in clearance |", "|---|--:|--:|--:|"]
        for app, r in sc["eval"].items():
            L.append(f"| {app} | {r['n_obstacles']} | {r['evals_per_s']:.0f} | {r['clearance_share']:.0%} |")
        if "app3" in sc["eval"]:
            r3 = sc["eval"]["app3"]["evals_per_s"]
            L += ["", f"app3: {r3:.0f} evaluations/s, the 10,000/s bar is **{'met' if r3 >= 10_000 else 'missed'}**."]
        L.append("")
    if "obstacles" in sc:
        L += ["Generated scenes (app3's robot, limits, start and goal; 0.3-0.6 m squares and discs on a jittered "
              "grid), one core, the scenes timed in turn. Bar of the issue: 1,000 obstacles at most 3× the cost of "
              "10 per evaluation.", "",
              "| clearance layout | obstacles | evals/s | µs per evaluation | cost vs 10 |", "|---|--:|--:|--:|--:|"]
        layouts = sc["obstacles"]
        for layout, rows in layouts.items():
            for n, r in rows.items():
                L.append(f"| `{layout}` | {n} | {r['evals_per_s']:.0f} | {r['us_per_eval']:.0f} | "
                         f"{r['cost_vs_10']:.2f}× |")
        for layout, rows in layouts.items():
            big = rows.get("1000")
            if big:
                L += ["", f"`{layout}`: 1,000 obstacles cost {big['cost_vs_10']:.2f}× the 10-obstacle scene: the 3× "
                          f"bar is **{'met' if big['cost_vs_10'] <= 3 else 'missed'}**."]
        L += ["", "`worst` (one clearance constraint, what `clearance=\"auto\"` gives above 32 obstacles) makes one fcl "
                  "query per trajectory; `per_obstacle` one per (trajectory, obstacle) within reach, and a trajectory "
                  "through the 1,000-obstacle field comes near tens of obstacles, so its cost grows with the obstacles "
                  "near the paths (docs/formulation.md)."]
        L.append("")
    if "dask" in sc:
        d = sc["dask"]
        L += [f"Dask: a benchmark grid ({d.get('grid', 'see bench_scaling.py')}) took "
              f"{d['grid_wall_s_1_workers']:.1f} s with 1 worker and {d['grid_wall_s_2_workers']:.1f} s with 2 "
              f"(speed-up {d['grid_speedup']:.2f}×, medians of alternated runs on running clusters, their start not timed)."]
        if "population" in d:
            L += ["", "`DaskProblem`, one population of the 1,000-obstacle scene, serial against 2 chunks on 2 workers:",
                  "", "| clearance | samples | population | serial s | 2 workers s | speed-up |", "|---|--:|--:|--:|--:|--:|"]
            for r in d["population"]:
                L.append(f"| `{r['clearance']}` | {r['n_samples']} | {r['pop']} | {r['serial_s']:.3f} | "
                         f"{r['dask2_s']:.3f} | {r['speedup']:.2f}× |")
        L.append("")
    if sc.get("notes"):
        L += [sc["notes"], ""]
    return L


def write_summary_csv(analysis, path) -> Path:
    """One line per run: the computed metrics (the compact record of a benchmark)."""
    lines = ["problem,algorithm,seed,hv,igd_plus,ssm,rni,feasible_fraction,n_front,n_eval,wall_s,eval_s"]
    for p, d in analysis["problems"].items():
        for a, v in d["algorithms"].items():
            for i, s in enumerate(v["seeds"]):
                vals = [v["hv"][i], v["igd_plus"][i], v["ssm"][i], v["rni"][i], v["feasible_fraction"][i],
                        v["n_front"][i], v["n_eval"][i], v["wall_s"][i], v["eval_s"][i]]
                lines.append(",".join([p, a, str(s)] + ["" if x is None else repr(x) for x in vals]))
    return atomic_write_text(path, "\n".join(lines) + "\n")


def write_report(out, runs, skipped, meta, runs_dir=None) -> Path:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    analysis = analyse(out, runs, skipped, runs_dir=runs_dir)
    write_summary_csv(analysis, out / "runs_summary.csv")
    figures = {}
    try:
        figures = make_figures(analysis, out)
    except ImportError as exc:  # plotting unavailable: the report still has the tables
        meta = dict(meta, note=(meta.get("note") or "") + f" Figures not drawn: {exc}.")
    meta = dict(meta, generated=_dt.datetime.now().astimezone().isoformat(timespec="seconds"))
    if (out / "scaling.json").exists():
        meta["scaling"] = json.loads((out / "scaling.json").read_text())
    write_json(out / "analysis.json", {"meta": meta, "analysis": analysis})
    return atomic_write_text(out / "REPORT.md", render_markdown(analysis, meta, figures))


def machine_meta() -> dict:
    return {"machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"}


def dask_version() -> str:
    try:
        import distributed
        return f"distributed {distributed.__version__}"
    except ImportError:
        return "not installed"


__all__ = ["analyse", "load_results", "make_figures", "reference_front", "render_markdown", "write_report",
           ]
