"""Two versions of the planner on the same scenes, front against front: where no reference front exists.

``run`` plans each scene and seed with the default settings (``bench_optimality.run``: ``plan(scene,
seed=s, refine="full")``, its CPU with the C compiler's, every front member re-checked densely) and
writes every run's record (CPU time, solve count, front); run it once per version, with that
version's package first on ``PYTHONPATH``::

    PYTHONPATH=/path/to/old python benchmarks/fronts_side_by_side.py run old.json benchmarks/scenes_unreferenced/*.toml
    PYTHONPATH=/path/to/new python benchmarks/fronts_side_by_side.py run new.json benchmarks/scenes_unreferenced/*.toml

``compare old.json new.json`` prints, per scene and seed, both CPU times and solve counts, the fronts'
sizes and their hypervolumes, both normalized by the ideal and nadir of the two fronts together
(reference point 1.1, as ``bench_optimality``'s HV ratio), and the largest difference between the
two fronts' points where they have as many (0: the same front).  Where the scene has a reference
front (``bench_optimality.reference_front``: ``benchmarks/scenes/NAME.csv``), ``compare`` also prints
both fronts against it (``bench_optimality.compare``): the HV ratio and the effort at equal T,
attained, median over the reference's points (worst).
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys

import numpy as np

from wmr_pymoo.indicators import hypervolume


def run(out: str, scenes: list[str], seeds: int) -> None:
    from bench_optimality import run as plan_once  # (beside this script) one plan, timed and re-checked

    records = []
    for scene in scenes:
        for seed in range(1, seeds + 1):
            rec = plan_once(scene, seed, "full")
            records.append(rec)
            print(f"{scene} seed {seed}: cpu {rec['cpu']:.1f} s, {rec['n_front']} members", flush=True)
    with open(out, "w") as f:
        json.dump({"command": " ".join(sys.argv), "records": records}, f, indent=1)


def against_reference(a: str, b: str, A: dict, B: dict) -> None:
    """Both versions' fronts against each scene's reference front, where one exists."""
    from bench_optimality import compare as to_reference, reference_front

    rows = []
    for key in A:
        ref = reference_front(Path(key[0]).stem)
        if key not in B or ref is None:
            continue
        ca, cb = (to_reference(np.array(X[key]["front"]), ref) for X in (A, B))
        eff = lambda c: f"{c['effort_ratio_attained_median']:.3f} ({c['effort_ratio_attained_max']:.2f})"
        rows.append(f"| {Path(key[0]).stem} | {key[1]} | {ca['min_T_ratio']:.4f} → {cb['min_T_ratio']:.4f} "
                    f"| {ca['hv_ratio']:.4f} → {cb['hv_ratio']:.4f} | {eff(ca)} → {eff(cb)} |")
    if rows:
        print(f"\nAgainst the reference fronts (A = {a}, B = {b}):\n")
        print("| scene | seed | min T / ref, A → B | HV ratio, A → B | effort / ref at equal T, median (worst), A → B |")
        print("|---|--:|--:|--:|--:|")
        print("\n".join(rows))


def compare(a: str, b: str) -> None:
    # by the scene file's stem: one scene run from two worktrees is one scene
    A = {(Path(r["scene"]).stem, r["seed"]): r for r in json.load(open(a))["records"]}
    B = {(Path(r["scene"]).stem, r["seed"]): r for r in json.load(open(b))["records"]}
    print("| scene | seed | CPU s, A → B | solves, A → B | members (checked), A → B | HV A → B | largest difference |")
    print("|---|--:|--:|--:|--:|--:|--:|")
    for key in A:
        if key not in B:
            continue
        FA, FB = np.array(A[key]["front"]), np.array(B[key]["front"])
        both = np.vstack([FA, FB])
        ideal, nadir = both.min(axis=0), both.max(axis=0)
        ha, hb = hypervolume(FA, ideal, nadir), hypervolume(FB, ideal, nadir)
        diff = f"{np.max(np.abs(FA - FB)):.3g}" if FA.shape == FB.shape else "—"
        name = key[0].rsplit("/", 1)[-1]
        print(f"| {name} | {key[1]} | {A[key]['cpu']:.1f} → {B[key]['cpu']:.1f} | {A[key]['n_solves']} → "
              f"{B[key]['n_solves']} | {len(FA)} ({A[key]['n_checked']}) → {len(FB)} ({B[key]['n_checked']}) | {ha:.4f} → {hb:.4f} | {diff} |")
    against_reference(a, b, A, B)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("out")
    r.add_argument("scenes", nargs="+")
    r.add_argument("--seeds", type=int, default=3)
    c = sub.add_parser("compare")
    c.add_argument("a")
    c.add_argument("b")
    args = ap.parse_args(argv)
    if args.cmd == "run":
        run(args.out, args.scenes, args.seeds)
    else:
        compare(args.a, args.b)


if __name__ == "__main__":
    main()
