"""The benchmark report: figures, ``REPORT.md``, ``analysis.json`` and ``runs_summary.csv`` from
``analysis.analyse``; the speed section from ``benchmarks/bench_scaling.py``'s ``scaling.json``."""
from __future__ import annotations

import datetime as _dt
import json
import math
import os
from pathlib import Path
import platform

import numpy as np

from wmr_pymoo.algorithms.registry import ALGORITHMS
from wmr_pymoo.experiments import statistics as stats
from wmr_pymoo.experiments.statistics import min_holm_p
from wmr_pymoo.experiments.benchmark.analysis import PAIR, REFERENCE, analyse
from wmr_pymoo.output.atomic import atomic_write_text, write_json

__all__ = ["machine_meta", "make_figures", "pair_section", "render_markdown", "scaling_section", "write_report",
           "write_summary_csv"]


def make_figures(analysis, out) -> dict:
    from wmr_pymoo.viz.benchmark import (benchmark_attainment_figure, benchmark_boxplot_figure,
                                         benchmark_convergence_figure)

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
    return f"{fmt(med, spec)} ({fmt(q3 - q1 if np.isfinite(q3 - q1) else float('inf'), '.2g')})"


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
    L += pair_section(analysis.get("pair_hv") or {}, labels)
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
                return f"{ {'win': 'W', 'tie': 'T', 'loss': 'L'}[c['verdict']]} ({fmt(c['p_holm'], '.2g')})"
            L.append(f"| {labels[a]} | {_cell(v['hv'])} | {vs(d['vs_hmode_hv'])} | {_cell(v['igd_plus'])} | "
                     f"{vs(d['vs_hmode_igd_plus'])} | {_cell([s for s in v['ssm'] if s is not None], '.3f')} | "
                     f"{_cell(v['rni'], '.2f')} | {_cell(v['feasible_fraction'], '.2f')} | "
                     f"{int(np.median(v['n_eval']))} | {fmt(float(np.median(v['wall_s'])), '.2f')} |")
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


def pair_section(rows: dict, labels: dict) -> list[str]:
    """The table of ``PAIR[0]`` against ``PAIR[1]`` problem by problem (``analysis.pair_comparison``)."""
    if not rows:
        return []
    a, b = (labels.get(n, n) for n in PAIR)
    L = ["", f"## {a} against {b} (hypervolume)", "",
         f"Per problem: median HV of each, their ratio, the two-sided rank-sum p of {a}'s seeds against {b}'s, "
         "Holm-corrected over the WMR applications and, apart, over the standard problems; the verdict from "
         f"{a}'s side (W better, L worse, T no significant difference at α = {stats.ALPHA}).", ""]
    for family, what in (("apps", "WMR applications"), ("standard", "standard problems")):
        fam = {p: r for p, r in rows.items() if r["family"] == family}
        if not fam:
            continue
        v = [r["verdict"] for r in fam.values()]
        ratios = [r["ratio"] for r in fam.values() if r["ratio"] is not None]
        L.append(f"* {what}: W {v.count('win')}, T {v.count('tie')}, L {v.count('loss')} of {len(v)}"
                 + (f"; the smallest ratio of the median HVs {min(ratios):.3f}, {sum(x >= 0.9 for x in ratios)} of "
                    f"{len(ratios)} at 0.9 or more" if ratios else "") + ".")
    L += ["", f"| problem | {a} HV | {b} HV | ratio | p | p Holm | verdict |", "|---|--:|--:|--:|--:|--:|:-:|"]
    mark = {"win": "W", "tie": "T", "loss": "L"}
    for p, r in rows.items():
        ratio = "—" if r["ratio"] is None else f"{r['ratio']:.3f}"
        L.append(f"| {p} | {r['median_a']:.4g} | {r['median_b']:.4g} | {ratio} | {r['p']:.3g} | {r['p_holm']:.3g} | "
                 f"{mark[r['verdict']]} |")
    return L


def scaling_section(sc) -> list[str]:
    """Markdown of ``benchmarks/bench_scaling.py``'s ``scaling.json`` (if it is in the output folder)."""
    if not sc:
        return []
    L = ["## Speed and scale", "", f"From `scaling.json`, made by `{sc.get('command', 'benchmarks/bench_scaling.py')}` "
         f"({sc.get('cpu_count')} cores, population {sc.get('pop')}; shared machine).", ""]
    if "eval" in sc:
        L += ["Evaluations per second of `WMRProblem` (one vectorized evaluation of the population, fcl clearance "
              "included), one core. Target: 10,000/s on app3.", "",
              "| app | obstacles | evals/s | share in clearance |", "|---|--:|--:|--:|"]
        for app, r in sc["eval"].items():
            L.append(f"| {app} | {r['n_obstacles']} | {r['evals_per_s']:.0f} | {r['clearance_share']:.0%} |")
        if "app3" in sc["eval"]:
            r3 = sc["eval"]["app3"]["evals_per_s"]
            L += ["", f"app3: {r3:.0f} evaluations/s, the 10,000/s bar is **{'met' if r3 >= 10_000 else 'missed'}**."]
        L.append("")
    if "obstacles" in sc:
        L += ["Generated scenes (app3's robot, limits, start and goal; 0.3-0.6 m squares and discs on a jittered "
              "grid), one core, the scenes timed in turn. Target: 1,000 obstacles at most 3× the cost of "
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


def fmt(x, spec=".4g"):
    """A number for a markdown cell: "—" for None, "inf" for infinity, else ``format(x, spec)``."""
    if x is None:
        return "—"
    if isinstance(x, float) and math.isinf(x):
        return "inf"
    return format(x, spec)
