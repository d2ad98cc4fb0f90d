"""Two runs' ``front.csv`` side by side: where there is no reference front (the maps of bench_sdf.py).

Usage::

    python benchmarks/compare_fronts.py A/front.csv B/front.csv [more pairs ...]

For each pair: the members of each front, its least and largest T, the hypervolume of each, both
normalized by the ideal and nadir of the two fronts together (reference point 1.1, as
``bench_optimality``'s HV ratio) and their ratio B / A, and the effort at equal T *attained* (the
least effort of B's members with T <= t over A's at every member time t of A that B reaches):
median and worst.  Where B's front is A's to the bit it says so.
"""
from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

from wmr_pymoo.indicators import hypervolume

from bench_optimality import compare as against  # the effort at equal T attained, as bench_optimality.py has it


def read_front(path) -> np.ndarray:
    """(n, 2): T (s) and effort of a ``front.csv``, sorted by T."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    F = np.array([(float(r["T"]), float(r["effort"])) for r in rows]).reshape(-1, 2)
    return F[np.argsort(F[:, 0], kind="stable")]


def compare(A: np.ndarray, B: np.ndarray) -> dict:
    both = np.vstack([A, B])
    ideal, nadir = both.min(axis=0), both.max(axis=0)
    hv = [float(hypervolume(F, ideal, nadir)) for F in (A, B)]
    ratios = against(B, A)  # B's members against A's as the reference (its HV ratio, in A's box, unused)
    none = lambda v: np.nan if v is None else v
    return {"n": (len(A), len(B)), "T_min": (float(A[0, 0]), float(B[0, 0])),
            "T_max": (float(A[-1, 0]), float(B[-1, 0])),
            "hv": hv, "hv_ratio": hv[1] / hv[0] if hv[0] > 0 else np.nan,
            "effort_ratio_median": none(ratios["effort_ratio_attained_median"]),
            "effort_ratio_max": none(ratios["effort_ratio_attained_max"]),
            "identical": A.shape == B.shape and bool(np.array_equal(A, B))}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("fronts", nargs="+", help="pairs of front.csv files: A B [A B ...]")
    args = ap.parse_args(argv)
    if len(args.fronts) % 2:
        ap.error("expected pairs of front.csv files")
    for a, b in zip(args.fronts[::2], args.fronts[1::2]):
        r = compare(read_front(a), read_front(b))
        print(f"{a} -> {b}: members {r['n'][0]} -> {r['n'][1]}, T {r['T_min'][0]!r}-{r['T_max'][0]:.3f} -> "
              f"{r['T_min'][1]!r}-{r['T_max'][1]:.3f} s, HV {r['hv'][0]:.6f} -> {r['hv'][1]:.6f} "
              f"(ratio {r['hv_ratio']:.6f}), effort at equal T attained B / A: median {r['effort_ratio_median']:.4f}, "
              f"worst {r['effort_ratio_max']:.4f}" + (" (identical)" if r["identical"] else ""))


if __name__ == "__main__":
    main()
