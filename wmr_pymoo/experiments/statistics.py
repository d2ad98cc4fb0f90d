"""Statistics over seeds: summaries, the Wilcoxon rank-sum test against a reference algorithm with
Holm's correction (win/tie/loss), and average ranks over problems.

The benchmark suite, the reproduction and ``benchmarks/bench_wmr_hv.py`` use them.
"""
from __future__ import annotations

import numpy as np

__all__ = ["ALPHA", "average_ranks", "compare_to_reference", "holm", "holm_rows", "median_iqr", "min_holm_p", "ranks_on_problem",
           "ranksum", "summary", "verdict"]

ALPHA = 0.05


def holm(pvalues):
    """Holm-Bonferroni adjusted p-values (same order as given; None entries stay None)."""
    idx = [i for i, p in enumerate(pvalues) if p is not None]
    m = len(idx)
    out = [None] * len(pvalues)
    running = 0.0
    for rank, i in enumerate(sorted(idx, key=lambda i: pvalues[i])):
        running = max(running, min(1.0, (m - rank) * pvalues[i]))
        out[i] = running
    return out


def verdict(statistic, p_adjusted, higher_is_better: bool = True, alpha: float = ALPHA) -> str:
    """"win" (the first sample significantly better: adjusted p < alpha and the rank-sum statistic on the
    better side), "loss" (significantly worse) or "tie"."""
    if p_adjusted is None or p_adjusted >= alpha or not statistic:
        return "tie"
    return "win" if (statistic > 0) == higher_is_better else "loss"


def holm_rows(rows: dict, names, alpha: float = ALPHA) -> dict:
    """Holm's correction over the rows ``names`` of ``rows`` (each a dict with the rank-sum "statistic" and
    "p" of higher-is-better values): sets each row's "p_holm" and "verdict"; returns ``rows``."""
    names = list(names)
    for name, pa in zip(names, holm([rows[n]["p"] for n in names])):
        rows[name]["p_holm"] = pa
        rows[name]["verdict"] = verdict(rows[name]["statistic"], pa, True, alpha)
    return rows


def _finite_or_big(values, higher_is_better):
    """inf (e.g. IGD+ of an empty front) -> a finite value worse than every finite one, for ranking."""
    v = np.asarray(values, dtype=float)
    fin = v[np.isfinite(v)]
    big = (np.abs(fin).max() + 1.0) * 10.0 if len(fin) else 1.0
    return np.where(np.isfinite(v), v, -big if higher_is_better else big)


def ranksum(a, b):
    """Two-sided Wilcoxon rank-sum test (``scipy.stats.ranksums``); ``(statistic, p)``.

    ``p = 1`` when every value of both samples is equal (no evidence either way).
    """
    from scipy.stats import ranksums

    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if len(a) == 0 or len(b) == 0:
        return None, None
    allv = np.concatenate([a, b])
    if np.all(allv == allv[0]):
        return 0.0, 1.0
    r = ranksums(a, b, alternative="two-sided")
    return float(r.statistic), float(r.pvalue)


def min_holm_p(n_seeds: int, n_comparisons: int) -> float:
    """Smallest Holm-adjusted p a comparison can reach: ``ranksum`` of n against n completely separated
    values, times the number of comparisons (at most 1).  ``n_comparisons=1``: the smallest p at all."""
    if n_comparisons < 1:
        return 1.0
    _, p = ranksum(list(range(n_seeds)), list(range(n_seeds, 2 * n_seeds)))
    return min(1.0, n_comparisons * p)


def compare_to_reference(values: dict, reference: str, higher_is_better: bool, alpha: float = ALPHA) -> dict:
    """Each algorithm against ``reference`` on one problem and indicator.

    Parameters
    ----------
    values : dict name -> list of per-seed values
    reference : the algorithm all others are compared with (HMODE)
    higher_is_better : True for HV, False for IGD+

    Returns
    -------
    dict name -> {"statistic", "p", "p_holm", "verdict"} for every other algorithm; ``verdict`` is
    from the *reference's* point of view: "win" (reference significantly better, Holm-adjusted
    p < alpha), "loss" (significantly worse) or "tie".  The family of Holm's correction is the set
    of comparisons on this problem and indicator.
    """
    if reference not in values:
        return {}
    ref = _finite_or_big(values[reference], higher_is_better)
    names = [n for n in values if n != reference]
    stats, ps = [], []
    for n in names:
        s, p = ranksum(ref, _finite_or_big(values[n], higher_is_better))
        stats.append(s)
        ps.append(p)
    adj = holm(ps)
    out = {}
    for n, s, p, pa in zip(names, stats, ps, adj):
        out[n] = {"statistic": s, "p": p, "p_holm": pa, "verdict": verdict(s, pa, higher_is_better, alpha)}
    return out


def ranks_on_problem(medians: dict, higher_is_better: bool) -> dict:
    """Rank 1 = best median; ties share the average rank."""
    from scipy.stats import rankdata

    names = list(medians)
    v = _finite_or_big([medians[n] for n in names], higher_is_better)
    r = rankdata(-v if higher_is_better else v, method="average")
    return {n: float(x) for n, x in zip(names, r)}


def average_ranks(per_problem_medians: dict, higher_is_better: bool) -> dict:
    """Average rank of each algorithm over the problems it ran on.

    ``per_problem_medians``: problem -> {algorithm: median}.  Returns algorithm ->
    {"mean_rank", "n_problems", "ranks": {problem: rank}}; ranks are among the algorithms that ran on
    that problem (algorithms that cannot handle constraints are absent from constrained problems).
    """
    acc = {}
    for prob, med in per_problem_medians.items():
        for n, r in ranks_on_problem(med, higher_is_better).items():
            acc.setdefault(n, {})[prob] = r
    return {n: {"mean_rank": float(np.mean(list(rs.values()))), "n_problems": len(rs), "ranks": rs}
            for n, rs in acc.items()}


def median_iqr(values):
    """(median, q1, q3) of finite-or-inf values (numpy's linear interpolation); Nones for no data."""
    v = np.asarray([x for x in values if x is not None], dtype=float)
    if len(v) == 0:
        return None, None, None
    with np.errstate(invalid="ignore"):
        q = np.percentile(v, [25, 50, 75])
    if np.any(np.isnan(q)):  # interpolation between two infs
        q = np.where(np.isnan(q), np.percentile(v, [25, 50, 75], method="higher"), q)
    q1, med, q3 = q
    return float(med), float(q1), float(q3)


def summary(values) -> dict:
    """Median, min, max and count of the finite values (``None`` and non-finite ones left out; NaN
    statistics and n = 0 if none is left)."""
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], dtype=float)
    if v.size == 0:
        return {"median": float("nan"), "min": float("nan"), "max": float("nan"), "n": 0}
    return {"median": float(np.median(v)), "min": float(v.min()), "max": float(v.max()), "n": int(v.size)}
