"""The adaptive HMODE against the paper preset and NSGA-II: a reduced benchmark grid, the suite's code.

Algorithms (registry names): ``hmode-adaptive`` (``HMODE(adaptive=True)``), ``hmode`` (the paper
preset) and ``nsga2`` (pymoo's NSGA-II with its defaults, the suite's ``nsga2``).  Problems: app1 ...
app5 and five standard problems of the suite (ZDT1, ZDT4, DTLZ2, MW1, C1-DTLZ1: a separable one, a
multimodal one, a three-variable-group one, two constrained ones).  Every run is the benchmark
suite's ``run_one`` (``wmr_pymoo.experiments.benchmark.runner``: population 100, ``("n_eval",
budget)``, the corridor sampling on the apps and pymoo's uniform sampling elsewhere), every metric
the suite's (``analysis.reference_front``: pymoo's true front, or for an app the non-dominated union
of the final fronts of the runs here; ``fronts.front_indicators``: HV of the normalised front,
reference point 1.1), every test the suite's (``statistics.compare_to_reference``: two-sided
Wilcoxon rank-sum, Holm-corrected over the two comparisons of a problem, alpha 0.05), with
``hmode-adaptive`` as the reference.  The app HV values are relative to the best found here, so they
are not comparable with REPORT.md's, whose union is over 14 algorithms.

Usage::

    nice -n 19 python benchmarks/bench_hmode_adaptive.py               # seeds 1..5, serial
    python benchmarks/bench_hmode_adaptive.py --seeds 1 --out-name hmode_adaptive_try

Writes ``benchmarks/results/OUT_NAME.md`` and ``OUT_NAME.json`` (every run's final front and metrics,
the git HEAD and the sha256 of every package file), atomically.
"""
from __future__ import annotations

import argparse
import datetime as _dt
from pathlib import Path
import platform
import shlex
import sys
import time

import numpy as np

from bench_wmr_hv import git_state, source_hashes  # the code that was measured, as bench_wmr_hv.py records it

ALGORITHMS = ("hmode-adaptive", "hmode", "nsga2")
REFERENCE = "hmode-adaptive"
APPS = ("app1", "app2", "app3", "app4", "app5")
STANDARD = ("zdt1", "zdt4", "dtlz2", "mw1", "c1dtlz1")
#: Problems this script runs beyond the suite's grid (``--problems``), registered in the suite's table
#: for this process only: DTLZ1 with 6 variables and 2 objectives, the unconstrained C1-DTLZ1.
EXTRA = {"dtlz1": (("n_var", 6), ("n_obj", 2))}


def register_extra() -> None:
    from wmr_pymoo.experiments.benchmark.suite import PROBLEMS, ProblemSpec

    for name, kw in EXTRA.items():
        PROBLEMS.setdefault(name, ProblemSpec(name, name, kw, note="bench_hmode_adaptive.py only"))


def run(job, budget: int) -> dict:
    """One run ``job = (problem, algorithm, seed)`` through the suite's ``run_one``; its front and times."""
    from wmr_pymoo.experiments.benchmark.runner import run_one
    from wmr_pymoo.experiments.benchmark.suite import RunSpec

    problem, algorithm, seed = job
    register_extra()  # also in a Dask worker
    rec = run_one(RunSpec(problem, algorithm, int(seed), int(budget)))
    return {"problem": problem, "algorithm": algorithm, "seed": int(seed), "front_F": rec["front_F"],
            "n_front": rec["n_front"], "n_eval": rec["n_eval"], "wall_s": rec["wall_s"],
            "feasible_fraction": rec["feasible_fraction"]}


def analyse(runs: list, problems: list) -> dict:
    """Per problem: the suite's reference front and normalisation, HV of every run, the Holm-corrected
    rank-sum of ``REFERENCE`` against each other algorithm, and HV medians and ratios to NSGA-II's."""
    from wmr_pymoo.experiments import statistics as stats
    from wmr_pymoo.experiments.benchmark.analysis import reference_front
    from wmr_pymoo.experiments.fronts import front_indicators, normalization_of

    out = {}
    for p in problems:
        recs = [r for r in runs if r["problem"] == p]
        pf, info = reference_front(p, [{"front_F": r["front_F"], "spec": {"algorithm": r["algorithm"],
                                        "seed": r["seed"], "budget": r["n_eval"]}} for r in recs])
        norm = normalization_of(pf) if pf is not None else None
        hv = {}
        for a in ALGORITHMS:
            ra = sorted((r for r in recs if r["algorithm"] == a), key=lambda r: r["seed"])
            F = [np.asarray(r["front_F"], float).reshape(-1, 2) for r in ra]
            hv[a] = [front_indicators(f, pf, norm)["hv"] if norm is not None else 0.0 for f in F]
            for r, h in zip(ra, hv[a]):
                r["hv"] = h
        med = {a: stats.median_iqr(v)[0] for a, v in hv.items()}
        out[p] = {"reference_front": {k: v for k, v in info.items() if k != "algorithms"}, "hv": hv, "median_hv": med,
                  "ratio_to_nsga2": {a: (med[a] / med["nsga2"] if med["nsga2"] else None) for a in ALGORITHMS},
                  "vs_reference": stats.compare_to_reference(hv, REFERENCE, True),
                  "median_n_front": {a: float(np.median([r["n_front"] for r in recs if r["algorithm"] == a]))
                                     for a in ALGORITHMS},
                  "median_wall_s": {a: float(np.median([r["wall_s"] for r in recs if r["algorithm"] == a]))
                                    for a in ALGORITHMS}}
    return out


def render(meta: dict, res: dict, problems: list) -> str:
    from wmr_pymoo.experiments.statistics import min_holm_p

    seeds = meta["seeds"]
    L = ["# The adaptive HMODE against the paper preset and NSGA-II", "",
         f"`{meta['command']}` — {meta['started']}, {meta['machine']}; git {meta['git']['head']}"
         + (f" (+ uncommitted: {', '.join(meta['git']['dirty_package_files'])})" if meta['git']['dirty_package_files'] else "")
         + f"; {len(meta['runs_done'])} runs, total {meta['total_wall_s']:.0f} s (serial, under `nice -n 19` on a "
           "shared 2-core machine: wall times are inflated).", "",
         f"Budget {meta['budget']} evaluations, population 100, seeds {seeds[0]}..{seeds[-1]} ({len(seeds)}); the "
         "benchmark suite's runs, HV and Holm-corrected rank-sum (see the script's docstring). "
         f"With {len(seeds)} seeds and 2 comparisons per problem the smallest attainable Holm-adjusted p is "
         f"{min_holm_p(len(seeds), 2):.3f}.", "",
         "**vs**: `hmode-adaptive` against the algorithm: **W** significantly better (Holm p < 0.05), **L** "
         "significantly worse, **T** no significant difference. *ratio*: median HV / NSGA-II's median HV.", "",
         "| problem | hmode-adaptive | hmode (paper) | nsga2 | vs hmode | vs nsga2 | ratio adaptive | ratio paper | "
         "front size (adaptive / paper / nsga2) |",
         "|---|---:|---:|---:|:-:|:-:|---:|---:|---|"]
    tally = {"hmode": {"win": 0, "tie": 0, "loss": 0}, "nsga2": {"win": 0, "tie": 0, "loss": 0}}
    for p in problems:
        d = res[p]
        med, v = d["median_hv"], d["vs_reference"]
        for a in tally:
            tally[a][v[a]["verdict"]] += 1
        letter = {"win": "W", "tie": "T", "loss": "L"}
        ratio = d["ratio_to_nsga2"]
        fmt = lambda x: "—" if x is None else f"{x:.3f}"
        nf = d["median_n_front"]
        L.append(f"| {p} | {med['hmode-adaptive']:.3f} | {med['hmode']:.3f} | {med['nsga2']:.3f} | "
                 f"{letter[v['hmode']['verdict']]} (p {v['hmode']['p_holm']:.3g}) | "
                 f"{letter[v['nsga2']['verdict']]} (p {v['nsga2']['p_holm']:.3g}) | {fmt(ratio['hmode-adaptive'])} | "
                 f"{fmt(ratio['hmode'])} | {nf['hmode-adaptive']:.0f} / {nf['hmode']:.0f} / {nf['nsga2']:.0f} |")
    L += ["", "Cells: median HV over the seeds; front size: median number of feasible non-dominated points.", ""]
    apps = [p for p in problems if p in APPS]
    std = [p for p in problems if p not in APPS]
    w_apps = sum(res[p]["vs_reference"]["nsga2"]["verdict"] == "win" for p in apps)
    below = [p for p in std if res[p]["ratio_to_nsga2"]["hmode-adaptive"] is not None
             and res[p]["ratio_to_nsga2"]["hmode-adaptive"] < 0.9]
    L += ["## Against the issue's targets", "",
          f"* significantly better than NSGA-II (Holm) on {w_apps} of {len(apps)} apps (target: at least 3), "
          "before any refinement;",
          f"* at least 0.9 x NSGA-II's median HV on {len(std) - len(below)} of {len(std)} standard problems"
          + (f" (below: {', '.join(below)})" if below else "") + " (target: all).", "",
          "Over all problems, W/T/L of `hmode-adaptive`: against the paper preset "
          f"{tally['hmode']['win']}/{tally['hmode']['tie']}/{tally['hmode']['loss']}, against NSGA-II "
          f"{tally['nsga2']['win']}/{tally['nsga2']['tie']}/{tally['nsga2']['loss']}.", "",
          "## Median wall time per run (s)", "", "| problem | " + " | ".join(ALGORITHMS) + " |",
          "|---|" + "---:|" * len(ALGORITHMS)]
    for p in problems:
        L.append(f"| {p} | " + " | ".join(f"{res[p]['median_wall_s'][a]:.1f}" for a in ALGORITHMS) + " |")
    return "\n".join(L) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5, help="seeds 1..N (default 5)")
    ap.add_argument("--budget", type=int, default=10_000)
    ap.add_argument("--problems", default=",".join(APPS + STANDARD),
                    help="comma-separated suite problem names, or dtlz1 (EXTRA); default the apps and " + ", ".join(STANDARD))
    ap.add_argument("--workers", type=int, default=0, help="Dask worker processes (default 0: serial, no Dask)")
    ap.add_argument("--out-dir", default=str(Path(__file__).resolve().parent / "results"))
    ap.add_argument("--out-name", default="hmode_adaptive", help="file names OUT_NAME.md and OUT_NAME.json")
    args = ap.parse_args(argv)
    if args.seeds < 1 or args.workers < 0 or args.budget < 200:
        ap.error("--seeds must be >= 1, --workers >= 0, --budget >= 200")
    problems = [p.strip() for p in args.problems.split(",") if p.strip()]
    seeds = list(range(1, args.seeds + 1))

    from wmr_pymoo.experiments.executor import limit_threads, run_tasks
    from wmr_pymoo.output.atomic import atomic_write_text, write_json

    limit_threads()
    register_extra()
    grid = [(p, a, s) for s in seeds for p in problems for a in ALGORITHMS]  # seed-major, algorithms interleaved
    meta = {"command": "python benchmarks/bench_hmode_adaptive.py"
                       + "".join(" " + shlex.quote(a) for a in (sys.argv[1:] if argv is None else argv)),
            "started": _dt.datetime.now().astimezone().isoformat(timespec="seconds"),
            "machine": f"{platform.node()}, {platform.processor() or platform.machine()}, Python {platform.python_version()}",
            "git": git_state(), "sources": source_hashes(), "budget": args.budget, "seeds": seeds}
    runs, t0 = [], time.perf_counter()
    for k, (job, r, err) in enumerate(run_tasks(run, grid, workers=args.workers, budget=args.budget), 1):
        if err is not None:
            raise RuntimeError(f"run {job} failed") from err
        runs.append(r)
        print(f"[{k:>3}/{len(grid)}] {r['problem']:<8} {r['algorithm']:<15} seed {r['seed']:>2}: front {r['n_front']:>3}, "
              f"{r['wall_s']:.1f} s", flush=True)
    meta["total_wall_s"] = time.perf_counter() - t0
    meta["runs_done"] = [[r["problem"], r["algorithm"], r["seed"]] for r in runs]
    if source_hashes() != meta["sources"]:
        raise RuntimeError("package files changed during the run; results not written")
    res = analyse(runs, problems)
    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / f"{args.out_name}.json", {"meta": meta, "results": res, "runs": runs})
    atomic_write_text(out / f"{args.out_name}.md", render(meta, res, problems))
    print(f"wrote {out / (args.out_name + '.md')} and {out / (args.out_name + '.json')}")


if __name__ == "__main__":
    main()
