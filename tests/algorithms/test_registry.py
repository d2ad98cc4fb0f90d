"""The registry of algorithm names: presets equal the paper's settings, GDE3 is seeded, names checked."""
import numpy as np
import pytest
from pymoo.optimize import minimize
from pymoo.problems import get_problem

from wmr_pymoo.algorithms import HMODE
from wmr_pymoo.algorithms.presets import NSGA2_PAPER
from wmr_pymoo.algorithms.registry import ALGORITHMS, PRESETS, make_algorithm, make_preset
from wmr_pymoo.operators.choice import DefaultSampling
from wmr_pymoo.operators.sampling import CorridorSampling

#: Tests that run pymoo's numba kernels (AGE-MOEA, AGE-MOEA2): numba compiles them in each process
#: that first calls them (3-8 s), so these are slow and share one xdist worker, compiling once.
NUMBA = (pytest.mark.slow, pytest.mark.xdist_group("numba"))


def numba_kernels(test):
    """Mark a test ``NUMBA``."""
    for mark in NUMBA:
        test = mark(test)
    return test


def test_presets_are_the_paper_settings():
    assert PRESETS == {"nsga2": "nsga2_paper", "hmode": "hmode"} and set(PRESETS.values()) <= set(ALGORITHMS)
    nsga = make_preset("nsga2", 40)
    # the problem's own sampling: corridor paths on a WMRProblem (tests/operators/test_sampling.py)
    assert nsga.pop_size == 40 and isinstance(nsga.initialization.sampling, DefaultSampling)
    assert isinstance(make_preset("nsga2", 40, "corridor").initialization.sampling, CorridorSampling)
    assert nsga.mating.crossover.prob.value == NSGA2_PAPER["crossover_prob"] == 0.7
    assert nsga.mating.crossover.eta.value == NSGA2_PAPER["crossover_eta"] == 10
    assert nsga.mating.mutation.prob_var.value == NSGA2_PAPER["mutation_prob_var"] == 0.01
    assert nsga.mating.mutation.eta.value == NSGA2_PAPER["mutation_eta"] == 100
    h = make_preset("hmode", 50, sampling="uniform")
    assert isinstance(h, HMODE) and h.pop_size == 50 and h.CR == 0.95
    assert make_algorithm("mode").variants == ("rand/1",)
    assert make_preset("hmode-adaptive", 30).adaptive  # wmr-plan run --algorithm hmode-adaptive


def test_unknown_names():
    with pytest.raises(ValueError, match="expected one of nsga2, hmode, hmode-adaptive, got 'gde3'"):
        make_preset("gde3")
    with pytest.raises(ValueError, match="unknown algorithm 'nope'"):
        make_algorithm("nope")


def test_gde3_is_pymoos_seeded_gde3():
    from pymoo.algorithms.moo.gde3 import GDE3

    assert isinstance(make_algorithm("gde3", sampling="uniform"), GDE3)
    runs = [minimize(get_problem("zdt1"), make_algorithm("gde3", 20, "uniform"), ("n_eval", 200), seed=3)
            for _ in range(2)]
    assert runs[0].algorithm.evaluator.n_eval == 200
    assert np.array_equal(runs[0].pop.get("X"), runs[1].pop.get("X"))  # a seed reproduces the run


@pytest.mark.parametrize("name", [n for n in ALGORITHMS if ALGORITHMS[n].requires != "numba"])
def test_a_seed_reproduces_a_run_whatever_ran_before_in_the_process(name):
    # pymoo's SPEA2 shares one survival (and the ideal and nadir points it keeps) between all its
    # instances: where minimize does not copy the algorithm (the benchmark's runner), the second run
    # of a seed started from the first one's normalisation and was another run.  (AGE-MOEA's and
    # AGE-MOEA2's survivals keep no state; their numba kernels would cost 3-8 s to compile here.)
    def run(problem):
        return minimize(get_problem(problem), make_algorithm(name, 20, "uniform"), ("n_eval", 600), seed=3,
                        copy_algorithm=False).pop.get("X")

    first = run("zdt1")
    run("bnh")
    assert np.array_equal(first, run("zdt1"))


@pytest.mark.parametrize("name", list(ALGORITHMS))
def test_every_registry_algorithm_runs_on_a_wmr_problem_with_honest_feasibility(name):
    # MOEAD asserted "does not support any constraints" and RVEA ignored them: the registry now runs
    # both on pymoo's ConstraintsAsPenalty and reports in the problem's own terms
    from pymoo.core.individual import calc_cv
    from wmr_pymoo import WMRProblem
    from wmr_pymoo.algorithms.registry import missing_requirement

    if missing_requirement(name):
        pytest.skip(missing_requirement(name))
    problem = WMRProblem("app1")
    res = minimize(problem, make_algorithm(name, 20), ("n_eval", 120), seed=2)
    assert res.problem is problem and res.algorithm.evaluator.n_eval >= 100
    X = res.pop.get("X")
    out = problem.evaluate(X, return_as_dictionary=True)  # an independent evaluation of the final population
    cv = calc_cv(G=out["G"], H=out.get("H"))
    np.testing.assert_allclose(res.pop.get("F"), out["F"], rtol=1e-12)  # the objectives, not penalised ones
    np.testing.assert_allclose(res.pop.get("CV")[:, 0], cv, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(res.pop.get("feas"), cv <= 0.0)
    if res.F is None:  # nothing feasible: then no member of the population is
        assert res.opt is None and not np.any(cv <= 0.0)
    else:
        assert np.all(res.opt.get("feas")) and np.all(res.opt.get("CV") <= 0.0)


@numba_kernels
def test_agemoea2_survival_projects_a_point_at_the_ideal_point_on_the_diagonal():
    # pymoo 0.6.2's AGE-MOEA2 divides by zero projecting a normalised front point with no positive
    # coordinate (ZDT2 seed 5 of the benchmark left (0, -1e-12) there); the guarded survival projects
    # it to the diagonal.  At p = 1 the projection is x / sum(x): by hand, (0.5, 0.5), (1, 0), (0.25, 0.75)
    pytest.importorskip("numba")
    from wmr_pymoo.algorithms.age2 import GuardedAGEMOEA2Survival

    front = np.array([[0.0, -1e-12], [1.0, 0.0], [0.2, 0.6]])
    D = GuardedAGEMOEA2Survival.pairwise_distances(front, 1.0)
    P = np.array([[0.5, 0.5], [1.0, 0.0], [0.25, 0.75]])
    expected = np.linalg.norm(P[:, None, :] - P[None, :, :], axis=2)
    assert np.all(np.isfinite(D))
    np.testing.assert_allclose(D + D.T if np.allclose(np.tril(D), 0) else D, expected, rtol=1e-12, atol=1e-12)
    assert np.array_equal(front[0], [0.0, -1e-12])  # the caller's front is left alone


@numba_kernels
def test_agemoea2_survival_passes_an_ordinary_front_to_pymoo_unchanged():
    pytest.importorskip("numba")
    from pymoo.algorithms.moo.age2 import AGEMOEA2Survival

    from wmr_pymoo.algorithms.age2 import GuardedAGEMOEA2Survival

    rng = np.random.default_rng(3)
    front = rng.uniform(0.01, 1.0, size=(12, 2))
    for p in (0.5, 1.0, 2.0):
        assert np.array_equal(GuardedAGEMOEA2Survival.pairwise_distances(front, p),
                              AGEMOEA2Survival.pairwise_distances(front, p))
    assert isinstance(make_algorithm("agemoea2").survival, GuardedAGEMOEA2Survival)
