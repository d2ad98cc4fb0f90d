"""ProblemWrapper and TimedProblem: the wrapped problem's results, counts and attributes."""
import pickle

import numpy as np
import pytest

from wmr_pymoo.problems.wrapper import TimedProblem


def test_timed_problem_identical_results_and_counts():
    from pymoo.problems import get_problem

    zdt = get_problem("zdt1", n_var=5)
    tp = TimedProblem(zdt)
    assert (tp.n_var, tp.n_obj, tp.n_ieq_constr) == (5, 2, 0)
    np.testing.assert_array_equal(tp.xl, zdt.xl)
    np.testing.assert_array_equal(tp.xu, zdt.xu)
    X = np.random.default_rng(0).random((7, 5))
    np.testing.assert_array_equal(tp.evaluate(X), zdt.evaluate(X))
    assert tp.n_eval == 7  # one batch of 7 individuals
    assert tp.eval_time > 0.0
    tp.reset()
    assert tp.n_eval == 0 and tp.eval_time == 0.0


def test_timed_problem_counts_match_evaluator_nsga2():
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.optimize import minimize
    from pymoo.problems import get_problem

    tp = TimedProblem(get_problem("zdt1", n_var=5))
    res = minimize(tp, NSGA2(pop_size=20), ("n_gen", 4), seed=1, verbose=False)
    # the wrapper counts individuals reaching _evaluate; the evaluator counts
    # individuals it sent to the problem: both must agree
    assert tp.n_eval == res.algorithm.evaluator.n_eval
    assert tp.n_eval > 20  # initial population plus some offspring
    assert 0.0 < tp.eval_time < res.exec_time


def test_timed_problem_constrained_and_elementwise():
    from pymoo.core.problem import ElementwiseProblem

    class Circle(ElementwiseProblem):
        def __init__(self):
            super().__init__(n_var=2, n_obj=2, n_ieq_constr=1, xl=-1.0, xu=1.0)

        def _evaluate(self, x, out, *args, **kwargs):
            out["F"] = [x[0], x[1]]
            out["G"] = [x[0] ** 2 + x[1] ** 2 - 0.25]

    tp = TimedProblem(Circle())
    assert tp.n_ieq_constr == 1
    X = np.array([[0.0, 0.0], [1.0, 0.0], [0.3, 0.4]])
    F, G = tp.evaluate(X)
    np.testing.assert_allclose(F, X)
    # G = r^2 - 0.25 -> -0.25, 0.75, 0.0
    np.testing.assert_allclose(G[:, 0], [-0.25, 0.75, 0.0], atol=1e-12)
    assert tp.n_eval == 3


def test_timed_problem_pickle():
    from pymoo.problems import get_problem

    tp = TimedProblem(get_problem("zdt1", n_var=4))
    X = np.random.default_rng(1).random((3, 4))
    F = tp.evaluate(X)
    tp2 = pickle.loads(pickle.dumps(tp))
    assert tp2.n_eval == 3 and tp2.eval_time == tp.eval_time
    np.testing.assert_array_equal(tp2.evaluate(X), F)
    assert tp2.n_eval == 6


def test_timed_problem_rejects_non_problem():
    with pytest.raises(ValueError, match="problem"):
        TimedProblem(object())


def test_timed_problem_reads_through_to_the_wrapped_problem():
    # CorridorSampling reads problem.scene and problem.model: a wrapped WMRProblem must expose them
    from pymoo.optimize import minimize
    from wmr_pymoo import WMRProblem, nsga2_paper
    inner = WMRProblem("app5")
    timed = TimedProblem(inner)
    assert timed.scene is inner.scene and timed.model is inner.model
    res = minimize(timed, nsga2_paper(pop_size=10), ("n_gen", 2), seed=1)
    assert timed.n_eval == 20 and res.algorithm.evaluator.n_eval == 20
    assert pickle.loads(pickle.dumps(timed)).scene.name == "app5"


def test_paper_presets_run_on_a_dask_problem_without_a_client():
    # DaskProblem is a ProblemWrapper: the corridor sampling (the preset's default for a WMRProblem)
    # reads scene and model through it; without a client it evaluates in this process, so the run is
    # the run on the bare problem
    from pymoo.optimize import minimize
    from wmr_pymoo import WMRProblem, hmode_paper, nsga2_paper
    from wmr_pymoo.problems.distributed import DaskProblem
    p = WMRProblem("app1")
    for make in (lambda: nsga2_paper(pop_size=12), lambda: hmode_paper(pop_size=12)):
        wrapped = minimize(DaskProblem(p, None), make(), ("n_gen", 3), seed=4)
        bare = minimize(p, make(), ("n_gen", 3), seed=4)
        np.testing.assert_array_equal(wrapped.pop.get("X"), bare.pop.get("X"))
        np.testing.assert_array_equal(wrapped.pop.get("F"), bare.pop.get("F"))


def test_paper_presets_on_a_problem_that_is_not_a_wmr_problem():
    # no scene: the presets start from pymoo's uniform sampling, i.e. exactly pymoo's NSGA-II with the
    # paper's operators and FloatRandomSampling; asking for the corridor sampling is one clear error
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.operators.crossover.sbx import SBX
    from pymoo.operators.mutation.pm import PM
    from pymoo.operators.sampling.rnd import FloatRandomSampling
    from pymoo.optimize import minimize
    from pymoo.problems import get_problem
    from wmr_pymoo import nsga2_paper
    from wmr_pymoo.problems.distributed import DaskProblem
    zdt = get_problem("zdt1", n_var=8)
    ours = minimize(DaskProblem(zdt, None), nsga2_paper(pop_size=16), ("n_gen", 4), seed=2)
    plain = minimize(zdt, NSGA2(pop_size=16, sampling=FloatRandomSampling(), crossover=SBX(prob=0.7, eta=10),
                                mutation=PM(prob_var=0.01, eta=100)), ("n_gen", 4), seed=2)
    np.testing.assert_array_equal(ours.pop.get("X"), plain.pop.get("X"))
    with pytest.raises(ValueError, match="CorridorSampling samples paths of a WMRProblem"):
        minimize(zdt, nsga2_paper(pop_size=16, sampling="corridor"), ("n_gen", 2), seed=2)
