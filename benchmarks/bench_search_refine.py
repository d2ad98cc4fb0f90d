"""Does a better search still change the refined front?  hmode-adaptive against nsga2, before and after refinement.

For every application (app1 ... app5), algorithm (default ``hmode-adaptive`` and ``nsga2``) and seed,
``plan(app, algorithm=..., seed=s, refine=mode)`` at the planner's budget (population 100, 100
generations = 10,000 evaluations for both), once with ``refine="none"`` (the search alone) and once with
the default refinement (``full``).  Every front is measured as ``bench_optimality.py`` measures it,
against the independent optimal-control reference front of the app
(``benchmarks/reference_fronts_ocp/appN.csv``; ``bench_optimality.compare``):

* **HV ratio**: hypervolume of the front over the reference's (both normalised by the reference's
  ideal and nadir, reference point 1.1);
* **min T ratio**: the front's least travel time over the reference's;
* **effort ratio at equal T** (attained): median over the reference points of our least effort at
  ``T <= T_r`` over ``E_r``;
* **refine time**: wall seconds of the refinement stage (``summary["stages"]["refine"]["time"]``), and
  CPU seconds of the whole ``plan`` call (process CPU plus the C compiler's, as ``bench_optimality.py``).

For each app and mode, the two algorithms are compared per measure by a two-sided Wilcoxon rank-sum
over the seeds (``wmr_pymoo.experiments.statistics.compare_to_reference``, Holm over the 4 measures of
one app and mode; with 3 seeds no p can fall below 0.05: the smallest two-sided p of 3 against 3 is
0.0495 before correction, so the medians are the result and the test only says whether 5 or more seeds
separate them).  The search's own front (``none``) and the refined one (``full``) come from two
``plan`` calls with the same seed, i.e. the same search, so ``full - none`` is the refinement's effect.

Usage::

    python benchmarks/bench_search_refine.py                          # app1..app5, seeds 1..3
    python benchmarks/bench_search_refine.py --apps app1 --seeds 1 --out-name search_refine_try
    python benchmarks/bench_search_refine.py --render benchmarks/results/NAME.json --out-name NAME  # table only

Writes ``benchmarks/results/OUT_NAME.md`` and ``OUT_NAME.json`` (every front, full precision).
"""
from __future__ import annotations

import argparse
from pathlib import Path
import statistics
import sys
import time

import numpy as np

from bench_optimality import _children_cpu, compare, reference_front

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
APPS = ("app1", "app2", "app3", "app4", "app5")
ALGORITHMS = ("hmode-adaptive", "nsga2")
MODES = ("none", "full")
#: Measures compared, and whether higher is better.
MEASURES = (("hv_ratio", True), ("min_T_ratio", False), ("effort_ratio_attained_median", False), ("refine_time", False),
            ("cpu", False))


def run(item) -> dict:
    """One ``plan`` call ``item = (app, algorithm, seed, mode)``: its front, the measures, the times."""
    from wmr_pymoo.planner import plan

    app, algorithm, seed, mode = item
    t0, c0, k0 = time.perf_counter(), time.process_time(), _children_cpu()
    r = plan(app, algorithm=algorithm, seed=seed, refine=mode)
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0 + _children_cpu() - k0
    info = r.summary["stages"].get("refine", {})
    rec = {"app": app, "algorithm": algorithm, "seed": seed, "mode": mode, "wall": wall, "cpu": cpu,
           "n_eval": r.summary["n_eval"], "n_front": len(r.F), "front": np.asarray(r.F).tolist(),
           "search_time": r.summary["stages"]["search"]["time"], "refine_time": float(info.get("time", 0.0))}
    ref = reference_front(app)
    if ref is not None and len(r.F):
        rec.update(compare(np.asarray(r.F), ref))
    return rec


def analyse(records: list, apps: list, algorithms: list) -> dict:
    """Per app and mode: each measure's median per algorithm, and the rank-sum of the first algorithm
    against the others (Holm over the measures x other algorithms of that app and mode)."""
    from wmr_pymoo.experiments.statistics import holm, ranksum

    out = {}
    for app in apps:
        for mode in MODES:
            rs = [r for r in records if r["app"] == app and r["mode"] == mode]
            if not rs:
                continue
            d = {"median": {}, "values": {}, "tests": {}}
            tests = []
            for key, higher in MEASURES:
                vals = {a: [r.get(key) for r in sorted(rs, key=lambda r: r["seed"]) if r["algorithm"] == a]
                        for a in algorithms}
                # a run without a feasible front has no measure: the worst value
                worst = 0.0 if higher else float("inf")
                vals = {a: [worst if v is None else float(v) for v in vs] for a, vs in vals.items()}
                d["values"][key] = vals
                d["median"][key] = {a: (statistics.median(v) if v else None) for a, v in vals.items()}
                if key == "refine_time" and mode == "none":
                    continue
                for a in algorithms[1:]:
                    s, p = ranksum(vals[algorithms[0]], vals[a])
                    tests.append((key, a, s, p, higher))
            adj = holm([t[3] for t in tests])
            for (key, a, s, p, higher), pa in zip(tests, adj):
                verdict = "tie"
                if pa is not None and pa < 0.05 and s:
                    verdict = "better" if (s > 0) == higher else "worse"
                d["tests"].setdefault(key, {})[a] = {"statistic": s, "p": p, "p_holm": pa, "verdict": verdict}
            out[f"{app}/{mode}"] = d
    return out


def render(meta: dict, res: dict, apps: list, algorithms: list) -> str:
    a0 = algorithms[0]
    fmt = lambda x, spec=".3f": "–" if x is None or (isinstance(x, float) and not np.isfinite(x)) else format(x, spec)
    L = ["# Search and refinement: does a better search still change the refined front?", "",
         f"`{meta['command']}` — {meta['started']}; git {meta['git']}; {meta['n_runs']} `plan` calls, "
         f"{meta['total_wall_s']:.0f} s (serial, on a shared 2-core machine: times are inflated and noisy).", "",
         f"Seeds 1..{meta['seeds']}, the planner's budget (population 100, 100 generations = 10,000 evaluations) "
         "for every algorithm; `none`: the search alone, `full`: the default refinement of that same search "
         "(same seed). Measures against the optimal-control reference front (`bench_optimality.compare`): "
         "HV ratio (higher is better), min T / reference, effort / reference at equal T (attained, median over "
         "the reference points), the refinement's wall time, the CPU time of the whole `plan` call (process "
         "plus C compiler; `full - none` is the refinement's). Cells: medians over the seeds, "
         f"`{a0}` / " + " / ".join(f"`{a}`" for a in algorithms[1:]) + "; in brackets the rank-sum p "
         "(Holm over the measures of one app and mode) when it is below 0.05.", "",
         "| app | refine | HV ratio | min T / ref | effort / ref | refine wall s | plan CPU s | front size |",
         "|---|---|--:|--:|--:|--:|--:|--:|"]
    for app in apps:
        for mode in MODES:
            d = res.get(f"{app}/{mode}")
            if d is None:
                continue
            cells = []
            for key, _ in MEASURES:
                med = d["median"][key]
                c = " / ".join(fmt(med[a], ".2f" if key in ("refine_time", "cpu") else ".3f") for a in algorithms)
                for a, t in d["tests"].get(key, {}).items():
                    if t["p_holm"] is not None and t["p_holm"] < 0.05:
                        c += f" ({t['verdict']}, p {t['p_holm']:.3f})"
                cells.append(c)
            nf = " / ".join(str(int(statistics.median([r["n_front"] for r in meta["_records"] if r["app"] == app
                                                            and r["mode"] == mode and r["algorithm"] == a])))
                            for a in algorithms)
            L.append(f"| {app} | {mode} | " + " | ".join(cells) + f" | {nf} |")
    L += ["", "## Per seed (HV ratio, none -> full)", "", "| app | algorithm | " +
          " | ".join(f"seed {s}" for s in range(1, meta["seeds"] + 1)) + " |",
          "|---|---|" + "--:|" * meta["seeds"]]
    for app in apps:
        for a in algorithms:
            row = []
            for s in range(1, meta["seeds"] + 1):
                hv = {r["mode"]: r.get("hv_ratio") for r in meta["_records"]
                      if r["app"] == app and r["algorithm"] == a and r["seed"] == s}
                row.append(f"{fmt(hv.get('none'))} -> {fmt(hv.get('full'))}")
            L.append(f"| {app} | {a} | " + " | ".join(row) + " |")
    return "\n".join(L) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--apps", default=",".join(APPS))
    ap.add_argument("--algorithms", default=",".join(ALGORITHMS),
                    help="comma-separated planner algorithms; the first is compared with the others "
                         "(default hmode-adaptive,nsga2)")
    ap.add_argument("--seeds", type=int, default=3, help="seeds 1..N (default 3)")
    ap.add_argument("--out-name", default="search_refine")
    ap.add_argument("--render", metavar="JSON", default=None,
                    help="no runs: write OUT_NAME.md again from an OUT_NAME.json of this script")
    args = ap.parse_args(argv)
    if args.render is not None:
        from wmr_pymoo.output.atomic import atomic_write_text

        try:
            import json
            data = json.loads(Path(args.render).read_text())
            meta, records = data["meta"], data["records"]
        except (OSError, ValueError, KeyError) as exc:
            ap.error(f"--render: {args.render} is not a JSON of this script ({exc})")
        apps = list(dict.fromkeys(r["app"] for r in records))
        algorithms = list(dict.fromkeys(r["algorithm"] for r in records))
        atomic_write_text(RESULTS / f"{args.out_name}.md",
                          render({**meta, "_records": records}, analyse(records, apps, algorithms), apps, algorithms))
        print(f"wrote {RESULTS / (args.out_name + '.md')}")
        return 0
    from wmr_pymoo.algorithms.registry import RUN_ALGORITHMS

    apps = [a for a in args.apps.split(",") if a]
    algorithms = [a for a in args.algorithms.split(",") if a]
    bad = [a for a in algorithms if a not in RUN_ALGORITHMS]
    if bad or len(algorithms) < 2:
        ap.error(f"--algorithms: need two or more of {', '.join(RUN_ALGORITHMS)}, got {args.algorithms!r}")
    bad = [a for a in apps if reference_front(a) is None]
    if bad:
        ap.error(f"--apps: no optimal-control reference front for {', '.join(bad)}")
    if args.seeds < 1:
        ap.error(f"--seeds must be >= 1, got {args.seeds}")
    from bench_wmr_hv import git_state
    from wmr_pymoo.output.atomic import atomic_write_text, write_json

    command = "python benchmarks/bench_search_refine.py " + " ".join(argv if argv is not None else sys.argv[1:])
    meta = {"command": command.strip(), "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "git": git_state()["head"], "seeds": args.seeds}
    items = [(app, a, s, m) for s in range(1, args.seeds + 1) for app in apps for a in algorithms for m in MODES]
    records, t0 = [], time.perf_counter()
    for k, item in enumerate(items, 1):
        rec = run(item)
        records.append(rec)
        print(f"[{k:>3}/{len(items)}] {rec['app']} {rec['algorithm']:<15} seed {rec['seed']} {rec['mode']:<4}: "
              f"HV {fmt3(rec.get('hv_ratio'))} min T {fmt3(rec.get('min_T_ratio'))} "
              f"effort {fmt3(rec.get('effort_ratio_attained_median'))} refine {rec['refine_time']:.1f} s", flush=True)
    meta["total_wall_s"] = time.perf_counter() - t0
    meta["n_runs"] = len(records)
    res = analyse(records, apps, algorithms)
    RESULTS.mkdir(exist_ok=True)
    write_json(RESULTS / f"{args.out_name}.json", {"meta": meta, "results": res, "records": records})
    atomic_write_text(RESULTS / f"{args.out_name}.md", render({**meta, "_records": records}, res, apps, algorithms))
    print(f"wrote {RESULTS / (args.out_name + '.md')}")
    return 0


def fmt3(x):
    return "–" if x is None else f"{x:.3f}"


if __name__ == "__main__":
    sys.exit(main())
