"""From the per-run result files to metrics, statistics and curves (``analyse``); ``report.py``
renders them.

Metrics of a run (its final feasible non-dominated front ``front_F``), from
``wmr_pymoo.experiments.fronts.front_indicators``:

* **HV**: ``indicators.hypervolume`` after normalising with the problem's ``ideal``/``nadir`` (column
  min/max of the reference front), reference point 1.1 in every coordinate (max 1.21).
* **IGD+**: ``indicators.igd_plus`` to the reference front, same normalisation (inf: no feasible point).
* **SSM**: ``indicators.ssm`` (Deb's Delta, eq. 25 of the paper) on the normalised front, extremes = the
  reference front's end points; lower is better; undefined without a feasible point.
* **RNI**, **feasible fraction** of the final population, **evaluations**, **wall time** (from the run).

Reference front: pymoo's true front for the standard problems (``suite.PF_POINTS`` points); for the
WMR applications the non-dominated union of the final fronts of *all* runs of that application in
the output folder (every algorithm and seed), written to ``reference_fronts/<app>.csv`` with a JSON
sidecar saying how it was made.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from wmr_pymoo.experiments import statistics as stats
from wmr_pymoo.experiments.benchmark.runner import load_result
from wmr_pymoo.experiments.benchmark.suite import PROBLEMS, true_front
from wmr_pymoo.experiments.fronts import REF_FACTOR, front_indicators, nondominated_union, normalization_of
from wmr_pymoo.output.atomic import write_csv, write_json
from wmr_pymoo.indicators import hypervolume

#: The algorithm every other is compared with.
REFERENCE = "hmode"
#: The pair the report also tests problem by problem (issue 36): the adaptive HMODE against pymoo's
#: NSGA-II, Holm's correction over the WMR applications and, apart, over the standard problems.
PAIR = ("hmode-adaptive", "nsga2")

__all__ = ["PAIR", "REFERENCE", "analyse", "pair_comparison", "attainment", "convergence", "load_results", "reference_front"]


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
    fronts = [_F(r["front_F"]) for r in records]
    ND = nondominated_union(fronts)
    if len(ND) == 0:
        return None, {"source": "no feasible point in any run"}
    algos = sorted({r["spec"]["algorithm"] for r in records})
    seeds = sorted({r["spec"]["seed"] for r in records})
    budgets = sorted({r["spec"]["budget"] for r in records})
    return ND, {"source": "non-dominated union of the final feasible fronts of all runs of this problem",
                "n_runs": len(records), "algorithms": algos, "seeds": seeds, "budgets": budgets,
                "n_union_points": int(sum(len(F) for F in fronts)), "n_points": int(len(ND))}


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
            ms = [front_indicators(_F(r["front_F"]), pf, norm) for r in ra]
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
    result["pair_hv"] = pair_comparison({p: {a: v["hv"] for a, v in d["algorithms"].items()}
                                         for p, d in result["problems"].items()})
    result["average_rank_hv"] = stats.average_ranks(med_hv, True)
    result["average_rank_igd_plus"] = stats.average_ranks(med_igd, False)
    return result


def pair_comparison(hv: dict, pair=PAIR, alpha: float = stats.ALPHA) -> dict:
    """``pair[0]`` against ``pair[1]`` on each problem where both ran.

    ``hv``: problem -> algorithm -> per-seed HV.  Returns problem -> {"family" ("apps" or "standard"),
    "median_a", "median_b", "ratio" (median_a / median_b; None where median_b is 0), "statistic",
    "p" (two-sided rank-sum), "p_holm" (Holm over the problems of the same family), "verdict"} with
    the verdict from ``pair[0]``'s side: "win", "loss" or "tie" at ``alpha``.
    """
    a, b = pair
    rows = {}
    for p, per_alg in hv.items():
        if a not in per_alg or b not in per_alg:
            continue
        ma, mb = stats.median_iqr(per_alg[a])[0], stats.median_iqr(per_alg[b])[0]
        s, pv = stats.ranksum(per_alg[a], per_alg[b])  # HV is finite (0 without a feasible point)
        rows[p] = {"family": "apps" if PROBLEMS[p].is_app else "standard", "median_a": ma, "median_b": mb,
                   "ratio": ma / mb if mb else None, "statistic": s, "p": pv}
    for family in ("apps", "standard"):
        stats.holm_rows(rows, [p for p, r in rows.items() if r["family"] == family], alpha)
    return rows
