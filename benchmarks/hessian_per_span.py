"""The refinement NLP's exact Hessian: the expanded global one against one built sample by sample.

Each span's constraint rows and effort depend on 14 local inputs only (the 8 power coefficients of
its path, which are linear in 4 control points, its 4 free Bernstein coefficients, its duration h
and its start time t0), so the Hessian of the Lagrangian is assembled from 14 x 14 Hessians
through that linear map; the planner builds them per sample of each span (``TrajectoryNLP.
_sample_hessian``; until 2026-12-22 per span).  This script counts the SX instructions of both and
times their evaluation by CasADi's virtual machine (the per-sample one mapped over the samples,
assembly not included), on the NLP of the straight-line start of a scene.

Usage::

    python benchmarks/hessian_per_span.py app5
"""
from __future__ import annotations

import sys
import timeit

import casadi as ca
import numpy as np

from wmr_pymoo import WMRProblem
from wmr_pymoo.refine import RefineOptions
from wmr_pymoo.refine.sweep import _Refiner


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    problem = WMRProblem(argv[0] if argv else "app5")
    ref = _Refiner(problem, RefineOptions())
    starts = ref.starts(np.empty((0, problem.n_var)), np.empty((0, 2)))
    ref.build_nlp(starts)
    nlp = ref.nlp
    own = ca.nlpsol("own", "ipopt", nlp.problem(), {"expand": True, "print_time": 0, "ipopt.print_level": 0,
                                                     "ipopt.sb": "yes"})
    H = own.get_function("nlp_hess_l")  # CasADi's own Hessian of the expanded NLP

    local = nlp._sample_hessian()  # one sample's Hessian in its span's 14 local inputs
    n = nlp.S * nlp.m
    mapped = local.map(n)

    rng = np.random.default_rng(1)
    inputs = lambda f: [rng.random((f.size1_in(i), f.size2_in(i))) for i in range(f.n_in())]
    args_g, args_m = inputs(H), inputs(mapped)
    best = lambda f, args: min(timeit.repeat(lambda: f(*args), number=20, repeat=3)) / 20
    print(f"{problem.scene.name}: {nlp.S} spans of {nlp.m} samples, {local.size1_in(0)} local inputs per span")
    print(f"global Hessian: {H.n_instructions()} instructions, {1e3 * best(H, args_g):.2f} ms per evaluation")
    print(f"per sample: {local.n_instructions()} instructions x {n} = {local.n_instructions() * n}, "
          f"{1e3 * best(mapped, args_m):.2f} ms per evaluation of all samples by CasADi's virtual machine "
          f"(assembly not included)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
