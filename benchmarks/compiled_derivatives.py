"""The refinement NLP's derivatives: CasADi's expanded NLP against the span-assembled ones, compiled.

For the NLP of a scene's starts (as ``refine`` builds it), this times, side by side, one evaluation
of the Lagrangian's Hessian and of the constraint Jacobian three ways: CasADi's own derivatives of
the expanded NLP (what the solvers used before), the span-assembled functions
(``TrajectoryNLP.hessian_function`` / ``jacobian_function``) evaluated by CasADi's virtual machine
(what runs without a C compiler), and the same compiled (``refine/native.py``; the compile time is
measured in a fresh cache directory).  Medians of 5 repeats of 20 evaluations each.

Usage::

    python benchmarks/compiled_derivatives.py app4
"""
from __future__ import annotations

import os
import statistics
import sys
import tempfile
import time
import timeit

import casadi as ca
import numpy as np

from wmr_pymoo import WMRProblem
from wmr_pymoo.refine import RefineOptions
from wmr_pymoo.refine.sweep import Sweep


def _median_ms(f, args) -> float:
    return 1e3 * statistics.median(timeit.repeat(lambda: f(*args), number=20, repeat=5)) / 20


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    problem = WMRProblem(argv[0] if argv else "app4")
    sweep = Sweep(problem, RefineOptions())
    starts = sweep.starts(np.empty((0, problem.n_var)), np.empty((0, 2)))
    with tempfile.TemporaryDirectory() as cache:
        os.environ["WMR_PYMOO_CACHE"] = cache
        os.environ["WMR_PYMOO_COMPILE"] = "1"
        t0 = time.perf_counter()
        sweep.build_nlp(starts)
        nlp = sweep.nlp
        compiled = nlp.derivatives()
        build = time.perf_counter() - t0
        prob = nlp.problem()
        t0 = time.perf_counter()
        own = ca.nlpsol("own", "ipopt", prob, {"expand": True, "print_time": 0, "ipopt.print_level": 0, "ipopt.sb": "yes"})
        own_H, own_J = own.get_function("nlp_hess_l"), own.get_function("nlp_jac_g")
        own_build = time.perf_counter() - t0
        vm = (nlp.hessian_function(), nlp.jacobian_function())
        start = starts[0]
        rng = np.random.default_rng(1)
        x = nlp.pack(start.ctrl, start.law)
        from wmr_pymoo.refine.nlp.formulation import scene_parameters
        p = np.concatenate([[start.law.T], start.ctrl[1:-1].T.ravel(), scene_parameters(nlp.scene), [0.01] * 4 + [0.0],
                            [0.0, 1.0]])
        lam = rng.standard_normal(prob["g"].shape[0])
        print(f"{problem.scene.name}: {prob['x'].shape[0]} variables, {prob['g'].shape[0]} rows, "
              f"compiled: {nlp.compiled} (built and compiled in {build:.1f} s, compile {nlp.compile_time:.1f} s; "
              f"CasADi's own derivatives built in {own_build:.1f} s)")
        for label, (H, J) in (("CasADi, expanded NLP", (own_H, own_J)), ("span-assembled, CasADi VM", vm),
                              ("span-assembled, compiled", compiled)):
            print(f"  {label:28s} Hessian {_median_ms(H, (x, p, 1.0, lam)):6.2f} ms, "
                  f"Jacobian {_median_ms(J, (x, p)):6.2f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
