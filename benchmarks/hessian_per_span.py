"""The refinement NLP's exact Hessian: the expanded global one against one built per span.

Each span's constraint rows and effort depend on 14 local inputs only (the 8 power coefficients of
its path, which are linear in 4 control points, its 4 free Bernstein coefficients, its duration h
and its start time t0), so the Hessian of the Lagrangian could be assembled from the 14 x 14
Hessians of the spans through that linear map.  This script counts the SX instructions of both and
times their evaluation (the per-span one mapped over the spans, assembly not included), on the NLP
of the straight-line start of a scene.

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
    nlp, start = ref.nlp, starts[0]
    nlp.solve("min_effort", start.ctrl, start.law, T=start.law.T * 1.5)  # builds the solver
    H = nlp._solvers[False].get_function("nlp_hess_l")

    span = nlp._span_function()
    a, wd, b = ca.SX.sym("a", 4, 2), ca.SX.sym("wd", 4), ca.SX.sym("b", nlp.d + 1)
    h, t0, margins = ca.SX.sym("h"), ca.SX.sym("t0"), ca.SX.sym("margins", 5)
    rows, effort = span(a, wd, b, h, t0, margins)
    lam, sigma = ca.SX.sym("lam", rows.shape[0]), ca.SX.sym("sigma")
    z = ca.vertcat(ca.vec(a), b[1:-1], h, t0)
    local = ca.Function("hess_span", [z, wd, b[[0, -1]], margins, lam, sigma],
                        [ca.hessian(ca.dot(lam, rows) + sigma * effort, z)[0]])
    mapped = local.map(nlp.S)

    rng = np.random.default_rng(1)
    inputs = lambda f: [rng.random((f.size1_in(i), f.size2_in(i))) for i in range(f.n_in())]
    args_g, args_m = inputs(H), inputs(mapped)
    best = lambda f, args: min(timeit.repeat(lambda: f(*args), number=20, repeat=3)) / 20
    print(f"{problem.scene.name}: {nlp.S} spans, {z.shape[0]} local inputs per span")
    print(f"global Hessian: {H.n_instructions()} instructions, {1e3 * best(H, args_g):.2f} ms per evaluation")
    print(f"per span: {local.n_instructions()} instructions x {nlp.S} = {local.n_instructions() * nlp.S}, "
          f"{1e3 * best(mapped, args_m):.2f} ms per evaluation of all spans (assembly not included)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
