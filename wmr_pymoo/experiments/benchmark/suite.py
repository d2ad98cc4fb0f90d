"""The benchmark suite: problems, algorithms, which pairs apply, and the (problem x algorithm x seed) grid.

Every algorithm is given population size ``POP_SIZE`` (100) and ``budget`` evaluations; all of them
create ``POP_SIZE`` offspring per generation, so a budget of 10,000 is 100 generations each.  On the
WMR applications every algorithm starts from the same corridor sampling (``operators/sampling.py``: uniform
sampling in the bounds almost never finds a feasible trajectory); on the standard problems every
algorithm uses pymoo's uniform ``FloatRandomSampling``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wmr_pymoo.algorithms.registry import ALGORITHMS, missing_requirement
from wmr_pymoo.algorithms.registry import make_algorithm as registry_make_algorithm

POP_SIZE = 100
DEFAULT_BUDGET = 10_000
DEFAULT_SEEDS = 11
FULL_SEEDS = 31

APPS = ("app1", "app2", "app3", "app4", "app5")


@dataclass(frozen=True)
class ProblemSpec:
    name: str
    factory: str  # "wmr" or the pymoo get_problem name
    kwargs: tuple = ()
    constrained: bool = False
    true_front: bool = True  # pymoo computes the Pareto front locally
    note: str = ""

    @property
    def is_app(self) -> bool:
        return self.factory == "wmr"


PROBLEMS: dict[str, ProblemSpec] = {}
for _a in APPS:
    PROBLEMS[_a] = ProblemSpec(_a, "wmr", (("scenario", _a),), constrained=True, true_front=False,
                               note="WMR application; reference front = non-dominated union of all runs")
for _z in ("zdt1", "zdt2", "zdt3", "zdt4", "zdt6"):
    PROBLEMS[_z] = ProblemSpec(_z, _z)
PROBLEMS["dtlz2"] = ProblemSpec("dtlz2", "dtlz2", (("n_var", 11), ("n_obj", 2)), note="2 objectives, 11 variables")
PROBLEMS["bnh"] = ProblemSpec("bnh", "bnh", constrained=True)
PROBLEMS["srn"] = ProblemSpec("srn", "srn", constrained=True)
PROBLEMS["mw1"] = ProblemSpec("mw1", "mw1", constrained=True)
PROBLEMS["c1dtlz1"] = ProblemSpec("c1dtlz1", "c1dtlz1", (("n_var", 6), ("n_obj", 2)), constrained=True,
                                  note="2 objectives, 6 variables")

# how many points of pymoo's true front are used for IGD+ and the normalisation
PF_POINTS = 500




def applicable(algorithm: str, problem: str) -> tuple[bool, str]:
    """``(True, "")`` if the algorithm is run on the problem, else ``(False, reason)``."""
    a, p = ALGORITHMS[algorithm], PROBLEMS[problem]
    if p.constrained and not a.handles_constraints:
        return False, a.reason
    missing = missing_requirement(algorithm)
    if missing:
        return False, missing
    return True, ""


def termination(algorithm: str, budget: int, pop_size: int = POP_SIZE):
    """pymoo termination giving ``budget`` evaluations.

    ``("n_eval", budget)`` for all but RVEA: pymoo's RVEA turns an ``n_eval`` termination into
    ``ceil((budget - pop) / pop)`` generations and so stops one generation short (9,900 of 10,000);
    it gets ``("n_gen", ceil(budget / pop))``, which is ``budget`` evaluations for a multiple of pop.
    """
    if algorithm == "rvea":
        return ("n_gen", int(np.ceil(budget / pop_size)))
    return ("n_eval", int(budget))


@dataclass(frozen=True)
class RunSpec:
    problem: str
    algorithm: str
    seed: int
    budget: int

    @property
    def key(self) -> str:
        return f"{self.problem}__{self.algorithm}__seed{self.seed}"

    @property
    def relpath(self) -> str:
        """Result file of the run, relative to the runs folder."""
        return f"{self.problem}/{self.algorithm}/seed{self.seed:03d}.json"

    def to_dict(self) -> dict:
        return {"problem": self.problem, "algorithm": self.algorithm, "seed": self.seed, "budget": self.budget}


def parse_list(text, valid, what):
    """Comma-separated names -> tuple, checked against ``valid`` (``"all"`` = every one)."""
    if text is None or text == "all":
        return tuple(valid)
    names = tuple(dict.fromkeys(t.strip().lower() for t in text.split(",") if t.strip()))
    bad = [n for n in names if n not in valid]
    if bad or not names:
        raise ValueError(f"--{what}: unknown {', '.join(map(repr, bad)) or 'empty list'}; "
                         f"valid names are {', '.join(valid)}")
    return names


def build_grid(problems, algorithms, seeds, budget):
    """The runs to make and the skipped (algorithm, problem, reason) pairs.

    Runs are ordered seed-major, then problem, then algorithm, so that a partial benchmark covers
    every pair with its first seeds and machine load affects all algorithms alike.
    """
    runs, skipped = [], []
    for p in problems:
        for a in algorithms:
            ok, why = applicable(a, p)
            if not ok:
                skipped.append((a, p, why))
    skip = {(a, p) for a, p, _ in skipped}
    for s in seeds:
        for p in problems:
            for a in algorithms:
                if (a, p) not in skip:
                    runs.append(RunSpec(p, a, int(s), int(budget)))
    return runs, skipped


# ---------------------------------------------------------------------------------------------
# instantiation (done on the workers)
# ---------------------------------------------------------------------------------------------


def make_problem(name: str):
    spec = PROBLEMS[name]
    if spec.is_app:
        from wmr_pymoo.problems.wmr import WMRProblem
        return WMRProblem(dict(spec.kwargs)["scenario"])
    from pymoo.problems import get_problem
    return get_problem(spec.factory, **dict(spec.kwargs))


def true_front(name: str):
    """pymoo's Pareto front of a standard problem (``PF_POINTS`` points where pymoo takes n), else None."""
    spec = PROBLEMS[name]
    if spec.is_app or not spec.true_front:
        return None
    p = make_problem(name)
    try:
        pf = p.pareto_front(n_pareto_points=PF_POINTS)
    except TypeError:
        pf = p.pareto_front()
    return None if pf is None else np.asarray(pf, dtype=float)


def make_algorithm(name: str, problem_name: str, pop_size: int = POP_SIZE):
    """A fresh algorithm of the registry with the sampling the suite uses for ``problem_name``: the
    corridor sampling on the WMR applications, pymoo's uniform ``FloatRandomSampling`` elsewhere."""
    from pymoo.operators.sampling.rnd import FloatRandomSampling

    sampling = "corridor" if PROBLEMS[problem_name].is_app else FloatRandomSampling()
    return registry_make_algorithm(name, pop_size, sampling)
