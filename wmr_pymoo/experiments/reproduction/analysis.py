"""The reproduction's analysis: per application the reference front, each run's indicators, each
seed's shared AFMF bounds and compromises, the statistics of every table, and the check of each of
the paper's claims.

Per application: the reference front is the non-dominated union of the fronts of all runs of
both algorithms; its two extreme points are SSM's ``extremes`` and it is IGD+'s reference set.
HV and IGD+ use the fixed normalisation of ``wmr_pymoo.indicators.reference``.  Per (application,
seed): F_min, F_max = ``union_bounds`` of the two algorithms' fronts of that seed (the paper prints
one shared row per table), and each algorithm's compromise is the AFMF maximum under those bounds.
"""
from __future__ import annotations

import numpy as np

from wmr_pymoo.experiments.fronts import front_indicators, nondominated_union
from wmr_pymoo.experiments.reproduction.runs import ALGOS
from wmr_pymoo.experiments.statistics import summary
from wmr_pymoo.indicators import afmf, union_bounds
from wmr_pymoo.indicators.reference import normalization


def reference_front(fronts) -> np.ndarray:
    """Non-dominated union of fronts, unique rows sorted by (F1, F2); (0, 2) if all are empty."""
    return nondominated_union(fronts)


def run_metrics(run: dict, R: np.ndarray, norm) -> dict:
    """SSM (raw objectives, extremes = R's ends), HV and IGD+ (fixed normalisation, IGD+ against R)
    of one main run; NaN where undefined (no feasible point, no reference front)."""
    F = run["front_F"]
    feasible = len(F) > 0
    ind = front_indicators(F, R, norm, ssm_normalized=False)
    return {"seed": run["seed"], "feasible": feasible, "n_front": int(len(F)),
            "ssm": ind["ssm"] if ind["ssm"] is not None else float("nan"),
            "hv": ind["hv"],
            "igd_plus": ind["igd_plus"] if len(R) else float("nan"),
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


def _pair_values(a: dict, key: str, alg: str, idx: int) -> list:
    return [p[key][idx] if p.get(key) is not None else None for p in a["pairs"].values()] if alg is None else \
        [p[alg]["F"][idx] if alg in p else None for p in a["pairs"].values()]


def afmf_rows(a: dict) -> dict:
    """Stats of one application's Table IV-VIII rows: F_max, F_min, per algorithm F1, F2, mu_avg."""
    rows = {"F_max": [summary(_pair_values(a, "F_max", None, i)) for i in (0, 1)],
            "F_min": [summary(_pair_values(a, "F_min", None, i)) for i in (0, 1)]}
    for g in ALGOS:
        mu = [p[g]["mu_avg"] if g in p else None for p in a["pairs"].values()]
        rows[g] = [summary(_pair_values(a, None, g, 0)), summary(_pair_values(a, None, g, 1)), summary(mu)]
    return rows


def ix_stats(a: dict, alg: str) -> dict:
    """Stats of our Table IX quantities for one (application, algorithm)."""
    m, e = a["metrics"][alg], a["effort"][alg]
    col = lambda k, src: summary([x[k] for x in src])  # noqa: E731
    return {"T_run": col("t_run", e), "N_eval": col("n_eval", e), "AE": col("ae", e), "SSM": col("ssm", m),
            "RNI": col("rni", m), "OO": col("oo", m), "HV": col("hv", m), "IGD+": col("igd_plus", m),
            "N_front": col("n_front", m), "T_1stgen": col("t_first_gen", e), "elapsed": col("elapsed", e),
            "T_total": col("t_total", m), "T_PFP": col("t_pfp", m)}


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
        med = {g: summary(v[g].values())["median"] for g in ALGOS}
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


def median_over(analyses: list, alg: str, key: str, src: str = "metrics") -> float:
    """Median of one quantity of one algorithm over every application and seed (``src``: "metrics" or "effort")."""
    return summary([x[key] for a in analyses for x in a[src][alg]])["median"]
