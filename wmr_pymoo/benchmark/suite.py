"""The benchmark suite: problems, algorithms, which pairs apply, and the (problem x algorithm x seed) grid.

Every algorithm is given population size ``POP_SIZE`` (100) and ``budget`` evaluations; all of them
create ``POP_SIZE`` offspring per generation, so a budget of 10,000 is 100 generations each.  On the
WMR applications every algorithm starts from the same corridor sampling (``sampling.py``: uniform
sampling in the bounds almost never finds a feasible trajectory); on the standard problems every
algorithm uses pymoo's uniform ``FloatRandomSampling``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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


@dataclass(frozen=True)
class AlgorithmSpec:
    name: str
    label: str
    handles_constraints: bool = True
    reason: str = ""  # why it cannot handle constraints
    description: str = ""


ALGORITHMS: dict[str, AlgorithmSpec] = {a.name: a for a in (
    AlgorithmSpec("hmode", "HMODE", description="paper preset: HMODE(pop 100, CR=0.95), five DE variants"),
    AlgorithmSpec("mode", "MODE", description="HMODE(pop 100, CR=0.95, variants=('rand/1',)): DE/rand/1/bin"),
    AlgorithmSpec("nsga2_paper", "NSGA-II (paper)",
                  description="paper preset: SBX p=0.7 eta=10, PM p_var=0.01 eta=100"),
    AlgorithmSpec("nsga2", "NSGA-II", description="pymoo defaults (SBX eta=15, PM eta=20)"),
    AlgorithmSpec("nsga3", "NSGA-III", description="100 Das-Dennis directions"),
    AlgorithmSpec("unsga3", "U-NSGA-III", description="100 Das-Dennis directions, pop 100"),
    AlgorithmSpec("smsemoa", "SMS-EMOA", description="pymoo defaults, 100 offspring per generation"),
    AlgorithmSpec("agemoea", "AGE-MOEA"),
    AlgorithmSpec("agemoea2", "AGE-MOEA2"),
    AlgorithmSpec("spea2", "SPEA2"),
    AlgorithmSpec("ctaea", "C-TAEA", description="100 Das-Dennis directions"),
    AlgorithmSpec("rvea", "RVEA", handles_constraints=False,
                  reason="pymoo's RVEA is an unconstrained algorithm: its angle-penalised selection and "
                         "reference-vector adaptation ignore constraint violation (only the generic "
                         "feasible-first split of pymoo's Survival applies)",
                  description="100 Das-Dennis directions"),
    AlgorithmSpec("moead", "MOEA/D", handles_constraints=False,
                  reason="pymoo's MOEAD asserts 'This implementation of MOEAD does not support any constraints.'",
                  description="100 Das-Dennis directions, 15 neighbours, PBI decomposition (pymoo default)"),
    AlgorithmSpec("gde3", "GDE3", description="pymoo.experimental GDE3: DE/rand/1/bin F=0.1 CR=0.9, constrained domination"),
)}

DEFAULT_PROBLEMS = tuple(PROBLEMS)
DEFAULT_ALGORITHMS = tuple(ALGORITHMS)


#: algorithms that need an optional package: name -> (module, reason if it is missing)
REQUIRES = {
    "agemoea": ("numba", "pymoo's AGE-MOEA needs numba, which is not installed "
                         "(pip install 'wmr_pymoo[benchmark]' or pip install numba)"),
    "agemoea2": ("numba", "pymoo's AGE-MOEA2 needs numba, which is not installed "
                          "(pip install 'wmr_pymoo[benchmark]' or pip install numba)"),
}


def _module_available(module: str) -> bool:
    import importlib.util
    return importlib.util.find_spec(module) is not None


def applicable(algorithm: str, problem: str) -> tuple[bool, str]:
    """``(True, "")`` if the algorithm is run on the problem, else ``(False, reason)``."""
    a, p = ALGORITHMS[algorithm], PROBLEMS[problem]
    if p.constrained and not a.handles_constraints:
        return False, a.reason
    if algorithm in REQUIRES and not _module_available(REQUIRES[algorithm][0]):
        return False, REQUIRES[algorithm][1]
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
        from ..problems.wmr import WMRProblem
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


def _ref_dirs(n_obj: int, n: int = POP_SIZE):
    from pymoo.util.ref_dirs import get_reference_directions
    if n_obj != 2:
        raise ValueError(f"the suite's reference directions are for 2 objectives, got n_obj={n_obj}")
    return get_reference_directions("das-dennis", 2, n_partitions=n - 1)


def make_algorithm(name: str, problem_name: str, pop_size: int = POP_SIZE):
    """A fresh pymoo algorithm by suite name, with the sampling the suite uses for ``problem_name``."""
    from pymoo.operators.sampling.rnd import FloatRandomSampling

    from ..presets import make_sampling

    spec = PROBLEMS[problem_name]
    sampling = make_sampling("corridor") if spec.is_app else FloatRandomSampling()
    n_obj = 2
    if name == "hmode":
        from ..algorithms.hmode import HMODE
        return HMODE(pop_size=pop_size, CR=0.95, sampling=sampling)
    if name == "mode":
        from ..algorithms.hmode import HMODE
        return HMODE(pop_size=pop_size, CR=0.95, variants=("rand/1",), sampling=sampling)
    if name == "nsga2_paper":
        from ..presets import nsga2_paper
        return nsga2_paper(pop_size=pop_size, sampling=sampling)
    if name == "nsga2":
        from pymoo.algorithms.moo.nsga2 import NSGA2
        return NSGA2(pop_size=pop_size, sampling=sampling)
    if name == "nsga3":
        from pymoo.algorithms.moo.nsga3 import NSGA3
        return NSGA3(ref_dirs=_ref_dirs(n_obj, pop_size), pop_size=pop_size, sampling=sampling)
    if name == "unsga3":
        from pymoo.algorithms.moo.unsga3 import UNSGA3
        return UNSGA3(ref_dirs=_ref_dirs(n_obj, pop_size), pop_size=pop_size, sampling=sampling)
    if name == "smsemoa":
        from pymoo.algorithms.moo.sms import SMSEMOA
        return SMSEMOA(pop_size=pop_size, sampling=sampling)
    if name == "agemoea":
        from pymoo.algorithms.moo.age import AGEMOEA
        return AGEMOEA(pop_size=pop_size, sampling=sampling)
    if name == "agemoea2":
        from pymoo.algorithms.moo.age2 import AGEMOEA2
        return AGEMOEA2(pop_size=pop_size, sampling=sampling)
    if name == "spea2":
        from pymoo.algorithms.moo.spea2 import SPEA2
        return SPEA2(pop_size=pop_size, sampling=sampling)
    if name == "ctaea":
        from pymoo.algorithms.moo.ctaea import CTAEA
        return CTAEA(ref_dirs=_ref_dirs(n_obj, pop_size), sampling=sampling)
    if name == "rvea":
        from pymoo.algorithms.moo.rvea import RVEA
        return RVEA(ref_dirs=_ref_dirs(n_obj, pop_size), sampling=sampling)
    if name == "moead":
        from pymoo.algorithms.moo.moead import MOEAD
        return MOEAD(ref_dirs=_ref_dirs(n_obj, pop_size), n_neighbors=15, prob_neighbor_mating=0.7,
                     sampling=sampling)
    if name == "gde3":
        from pymoo.experimental.algorithms.gde3 import GDE3
        return GDE3(pop_size=pop_size, sampling=sampling)
    raise ValueError(f"unknown algorithm {name!r}; valid names are {', '.join(ALGORITHMS)}")
