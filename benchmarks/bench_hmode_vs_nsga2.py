"""The adaptive HMODE against NSGA-II on the five applications, with a fixed reference (issue 36's test).

Reads run files of the benchmark suite (``wmr-plan benchmark``'s ``--runs`` folders:
``<problem>/<algorithm>/seedNNN.json``), so the runs are exactly the suite's (population 100, 10,000
evaluations, corridor sampling, the search alone: no refinement).  Every run is measured against ONE
reference per application: the non-dominated union of the final fronts of every run in the
``--reference`` folders (e.g. the benchmark grid's 15 algorithms plus the candidates' runs), whose
column minimum and maximum normalise every front (``experiments/fronts``: HV with reference point
1.1, at most 1.21).  So a candidate and NSGA-II are normalised alike, and two candidates can be
compared with each other.

The test: two-sided Wilcoxon rank-sum of the candidate's HV against NSGA-II's over the seeds
(``experiments/statistics.ranksum``), Holm-corrected over the applications (the family: one
candidate against NSGA-II on the five apps), alpha 0.05; W (significantly better), L, T.  Also the
median of the least travel time of each front (the fast end, which decides most of the HV).

Usage::

    wmr-plan benchmark --problems app1,app2,app3,app4,app5 --algorithms hmode-adaptive --seeds 11 \\
        --workers 0 --out /tmp/c/out --runs /tmp/c/runs --no-report --quiet
    python benchmarks/bench_hmode_vs_nsga2.py --candidate new=/tmp/c/runs --candidate grid=/work/bench-grid/runs \\
        --baseline /work/bench-grid/runs --reference /work/bench-grid/runs --reference /tmp/c/runs \\
        --seeds 11 --out-name hmode4_apps

Generality on scenes of one's own (``--run-scenes``): the adaptive HMODE, the same without its
time-scaling island (``hmode-adaptive-ts0``) and NSGA-II, each from the scene's own initial population,
run into the ``--baseline`` folder and compared the same way::

    python benchmarks/bench_hmode_vs_nsga2.py --run-scenes benchmarks/scenes/slalom.toml ... --seeds 5 \
        --baseline /tmp/s/runs --candidate adaptive=/tmp/s/runs --candidate ts0=/tmp/s/runs ...

(``--candidate ts0=/tmp/s/runs@hmode-adaptive-ts0``: a candidate's algorithm folder, when not ``--algorithm``).

Writes ``benchmarks/results/OUT_NAME.md`` and ``.json`` (every run's HV and least T, the reference's
size and normalisation, the git HEAD), atomically; without ``--out-name`` prints the table only.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
from pathlib import Path
import shlex
import sys

import numpy as np

APPS = ("app1", "app2", "app3", "app4", "app5")
ALPHA = 0.05


#: ``--run-scenes``: the algorithms run on each scene (registry names, and the adaptive HMODE
#: without its time-scaling island).
SCENE_ALGORITHMS = ("hmode-adaptive", "hmode-adaptive-ts0", "nsga2")


def scene_algorithm(name: str):
    from wmr_pymoo.algorithms import HMODE
    from wmr_pymoo.algorithms.registry import make_algorithm
    from wmr_pymoo.operators.adaptation import Adaptation

    if name == "hmode-adaptive-ts0":
        return HMODE(pop_size=100, adaptive=Adaptation(time_scaling=0))
    return make_algorithm(name, 100)  # the scene's own sampling (DefaultSampling)


def run_scenes(scenes, seeds, budget: int, out: Path) -> None:
    """Each scene x algorithm x seed, the search alone (population 100, ``budget`` evaluations, the
    scene's own initial population), its final feasible front written as a run file of the suite's
    layout: ``out/<scene stem>/<algorithm>/seedNNN.json`` (skipped where it exists)."""
    import time

    from pymoo.optimize import minimize

    from wmr_pymoo import WMRProblem
    from wmr_pymoo.experiments.fronts import nondominated_union
    from wmr_pymoo.output.atomic import write_json

    for scene in scenes:
        problem = WMRProblem(scene)
        for name in SCENE_ALGORITHMS:
            for s in seeds:
                path = Path(out, Path(scene).stem, name, f"seed{s:03d}.json")
                if path.exists():
                    continue
                t0 = time.process_time()
                res = minimize(problem, scene_algorithm(name), ("n_eval", int(budget)), seed=s, verbose=False)
                F, CV = res.pop.get("F"), res.pop.get("CV")
                feas = CV[:, 0] <= 0.0
                front = nondominated_union([F[feas]])
                path.parent.mkdir(parents=True, exist_ok=True)
                write_json(path, {"front_F": front.tolist(), "n_eval": int(res.algorithm.evaluator.n_eval),
                                  "cpu_s": time.process_time() - t0, "scene": str(scene)})
                print(f"{Path(scene).stem} {name} seed {s}: {len(front)} points", flush=True)


def load_front(path: Path):
    """A run file's final feasible front, shape (n, 2), or None if the file is missing or incomplete."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None
    if "front_F" not in data:
        return None
    return np.asarray(data["front_F"], dtype=float).reshape(-1, 2)


def reference_of(problem: str, folders) -> np.ndarray:
    """The non-dominated union of every run's front of ``problem`` in ``folders`` (any algorithm, seed)."""
    from wmr_pymoo.experiments.fronts import nondominated_union

    fronts = [load_front(p) for d in folders for p in sorted(Path(d, problem).glob("*/seed*.json"))]
    return nondominated_union([F for F in fronts if F is not None])


def measure(folder, algorithm: str, problem: str, seeds, U, norm) -> dict:
    """HV (against ``U`` with ``norm``) and least T of each seed's run; missing seeds are left out."""
    from wmr_pymoo.experiments.fronts import front_indicators

    out = {"seed": [], "hv": [], "min_T": [], "n_front": []}
    for s in seeds:
        F = load_front(Path(folder, problem, algorithm, f"seed{s:03d}.json"))
        if F is None:
            continue
        out["seed"].append(s)
        out["hv"].append(float(front_indicators(F, U, norm)["hv"]) if len(F) else 0.0)
        out["min_T"].append(float(F[:, 0].min()) if len(F) else float("inf"))
        out["n_front"].append(int(len(F)))
    return out


def compare(cand: dict, base: dict, problems) -> dict:
    """Per problem: medians, the rank-sum p and the Holm-adjusted p over ``problems``, the verdict."""
    from wmr_pymoo.experiments.statistics import holm_rows, ranksum

    rows = {}
    for p in problems:
        stat, pv = ranksum(cand[p]["hv"], base[p]["hv"])
        rows[p] = {"median": float(np.median(cand[p]["hv"])), "median_base": float(np.median(base[p]["hv"])),
                   "min_T": float(np.median(cand[p]["min_T"])), "min_T_base": float(np.median(base[p]["min_T"])),
                   "worst": float(np.min(cand[p]["hv"])), "worst_base": float(np.min(base[p]["hv"])),
                   "n": len(cand[p]["hv"]), "n_base": len(base[p]["hv"]), "statistic": stat, "p": pv}
    holm_rows(rows, problems, ALPHA)
    for r in rows.values():
        r["verdict"] = {"win": "W", "tie": "T", "loss": "L"}[r["verdict"]]
    return rows


def table(name: str, rows: dict, base: str = "NSGA-II") -> list[str]:
    w = sum(r["verdict"] == "W" for r in rows.values())
    t = sum(r["verdict"] == "T" for r in rows.values())
    lo = sum(r["verdict"] == "L" for r in rows.values())
    lines = [f"### `{name}` against {base}: W/T/L {w}/{t}/{lo}", "",
             f"| problem | HV median | {base} | worst seed | {base} worst | min T median (s) | {base} | p | Holm p | |",
             "|---|--:|--:|--:|--:|--:|--:|--:|--:|:-:|"]
    for p, r in rows.items():
        lines.append(f"| {p} | {r['median']:.3f} | {r['median_base']:.3f} | {r['worst']:.3f} | {r['worst_base']:.3f} "
                     f"| {r['min_T']:.2f} | {r['min_T_base']:.2f} | {r['p']:.3g} | {r['p_holm']:.3g} | {r['verdict']} |")
    return lines


def git_head() -> str:
    import subprocess

    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, check=True,
                              cwd=Path(__file__).parent).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--run-scenes", nargs="+", default=None, metavar="TOML",
                    help="first run SCENE_ALGORITHMS on these scenario files into the --baseline folder")
    ap.add_argument("--budget", type=int, default=10000)
    ap.add_argument("--candidate", action="append", required=True, metavar="NAME=DIR[@ALGORITHM]",
                    help="a runs folder holding ALGORITHM's runs (default --algorithm; repeatable)")
    ap.add_argument("--algorithm", default="hmode-adaptive", help="the candidates' algorithm folder name")
    ap.add_argument("--baseline", required=True, metavar="DIR[@ALGORITHM]",
                    help="runs folder with the baseline's runs (default algorithm nsga2)")
    ap.add_argument("--reference", action="append", default=None,
                    help="runs folders whose runs make the reference front (default: candidates + baseline)")
    ap.add_argument("--problems", default=",".join(APPS))
    ap.add_argument("--seeds", type=int, default=11, help="seeds FIRST..FIRST+SEEDS-1")
    ap.add_argument("--first-seed", type=int, default=1)
    ap.add_argument("--out-name", default=None)
    args = ap.parse_args(argv)
    from wmr_pymoo.experiments.fronts import normalization_of

    cands = []
    for c in args.candidate:
        name, sep, folder = c.partition("=")
        folder, _, algorithm = folder.partition("@")
        if not sep or not (Path(folder).is_dir() or args.run_scenes):
            print(f"--candidate {c!r}: expected NAME=DIR[@ALGORITHM] with an existing folder", file=sys.stderr)
            return 2
        cands.append((name, folder, algorithm or args.algorithm))
    problems = args.problems.split(",")
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    if args.run_scenes:
        run_scenes(args.run_scenes, seeds, args.budget, Path(args.baseline.partition("@")[0]))
        problems = [Path(sc).stem for sc in args.run_scenes]
    base_dir, _, base_algo = args.baseline.partition("@")
    base_algo = base_algo or "nsga2"
    refs = args.reference or sorted({f for _, f, _ in cands} | {base_dir})
    result = {"command": " ".join(["python", "benchmarks/bench_hmode_vs_nsga2.py"] + [shlex.quote(a) for a in
                                                                                          (argv or sys.argv[1:])]),
              "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"), "git": git_head(),
              "reference": {}, "baseline": {}, "candidates": {}}
    base, per = {}, {name: {} for name, _, _ in cands}
    for p in problems:
        U = reference_of(p, refs)
        norm = normalization_of(U)
        result["reference"][p] = {"n_points": int(len(U)), "ideal": norm.ideal.tolist(), "nadir": norm.nadir.tolist(),
                                  "folders": [str(f) for f in refs]}
        base[p] = measure(base_dir, base_algo, p, seeds, U, norm)
        for name, folder, algorithm in cands:
            per[name][p] = measure(folder, algorithm, p, seeds, U, norm)
    result["baseline"] = base
    lines = [f"# {', '.join(f'`{n}`' for n, _, _ in cands)} against `{base_algo}`, fixed reference", "",
             f"`{result['command']}` — {result['date']}, git {result['git']}.", "",
             "HV of each run's final front (the search alone, the suite's runs) normalised by the column min/max "
             "of one reference front per app: the non-dominated union of every run in "
             + ", ".join(f"`{f}`" for f in refs) + f". Two-sided rank-sum against `{base_algo}` over the seeds, Holm over "
             "the apps, alpha 0.05 (W: significantly better).", ""]
    for name, _, _ in cands:
        rows = compare(per[name], base, problems)
        result["candidates"][name] = {"runs": per[name], "comparison": rows}
        lines += table(name, rows, "NSGA-II" if base_algo == "nsga2" else f"`{base_algo}`") + [""]
        lines.append("Per seed HV: " + "; ".join(f"{p} " + " ".join(f"{v:.2f}" for v in per[name][p]["hv"])
                                                 for p in problems))
        lines.append("")
    lines.append(f"{base_algo} per seed HV: " + "; ".join(f"{p} " + " ".join(f"{v:.2f}" for v in base[p]["hv"])
                                                   for p in problems))
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out_name:
        from wmr_pymoo.output.atomic import atomic_write_text, write_json

        res = Path(__file__).parent / "results"
        write_json(res / f"{args.out_name}.json", result)
        atomic_write_text(res / f"{args.out_name}.md", text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
