"""Every algorithm by name: the one registry behind ``wmr-plan run``, ``plan()``, the benchmark suite
and the reproduction.

``ALGORITHMS`` maps a name to an ``AlgorithmSpec``: a label, a factory ``(pop_size, sampling) ->``
pymoo ``Algorithm``, whether the algorithm handles constraints (and why not), and an optional
module it needs.  ``make_algorithm(name, pop_size, sampling)`` builds a fresh one.  The benchmark
suite runs every name; ``wmr-plan run``, ``plan()`` and the reproduction run the paper's two
presets, which they call ``"nsga2"`` and ``"hmode"`` (``PRESETS`` says which registry entries those
are: the suite's ``"nsga2"`` is pymoo's NSGA-II with its own defaults, the paper's is
``"nsga2_paper"``).  pymoo's algorithm modules are imported when an algorithm is built.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from wmr_pymoo.algorithms.hmode import HMODE
from wmr_pymoo.algorithms.presets import (HMODE_PAPER_CR, MIN_POP_SIZE, NSGA2_PAPER, PAPER_POP_SIZE, hmode_paper,
                                          nsga2_paper)
from wmr_pymoo.extras import missing_extra
from wmr_pymoo.operators.choice import make_sampling
from wmr_pymoo.validation import plain, require_int
from wmr_pymoo.memory import require_population_fits

__all__ = ["ALGORITHMS", "PRESETS", "RUN_ALGORITHMS", "AlgorithmSpec", "make_algorithm", "make_preset", "missing_requirement"]


@dataclass(frozen=True)
class AlgorithmSpec:
    """One algorithm of the registry.

    Attributes
    ----------
    name, label : str
        Registry name (command lines, result files) and the label of reports and figures.
    factory : callable
        ``factory(pop_size, sampling)`` -> a fresh pymoo ``Algorithm``; ``sampling`` is a pymoo
        ``Sampling`` instance.
    handles_constraints : bool
        False for algorithms that ignore constraint violation; ``reason`` says why.
    description : str
        Its settings, one line (the benchmark report's algorithm table).
    requires : str or None
        An optional module the algorithm needs (a key of ``wmr_pymoo.extras.EXTRA_OF``).
    """

    name: str
    label: str
    factory: Callable
    handles_constraints: bool = True
    reason: str = ""
    description: str = ""
    requires: str | None = None


def _ref_dirs(pop_size: int):
    """``pop_size`` Das-Dennis directions for two objectives (the suite's problems all have two)."""
    from pymoo.util.ref_dirs import get_reference_directions
    return get_reference_directions("das-dennis", 2, n_partitions=pop_size - 1)


def _nsga2(pop_size, sampling):
    from pymoo.algorithms.moo.nsga2 import NSGA2
    return NSGA2(pop_size=pop_size, sampling=sampling)


def _nsga3(pop_size, sampling):
    from pymoo.algorithms.moo.nsga3 import NSGA3
    return NSGA3(ref_dirs=_ref_dirs(pop_size), pop_size=pop_size, sampling=sampling)


def _unsga3(pop_size, sampling):
    from pymoo.algorithms.moo.unsga3 import UNSGA3
    return UNSGA3(ref_dirs=_ref_dirs(pop_size), pop_size=pop_size, sampling=sampling)


def _smsemoa(pop_size, sampling):
    from pymoo.algorithms.moo.sms import SMSEMOA
    return SMSEMOA(pop_size=pop_size, sampling=sampling)


def _agemoea(pop_size, sampling):
    from pymoo.algorithms.moo.age import AGEMOEA
    return AGEMOEA(pop_size=pop_size, sampling=sampling)


def _agemoea2(pop_size, sampling):
    # pymoo's AGE-MOEA2 with its survival's division by zero at the ideal point mended (age2.py)
    from wmr_pymoo.algorithms.age2 import guarded_agemoea2
    return guarded_agemoea2(pop_size=pop_size, sampling=sampling)


def _spea2(pop_size, sampling):
    # a survival of its own: pymoo's default argument is one SPEA2Survival for every SPEA2 of the
    # process, and it keeps the ideal and nadir points it has seen (its ``norm``), so a run's result
    # depended on the runs made before it in the same process (a benchmark worker's)
    from pymoo.algorithms.moo.spea2 import SPEA2, SPEA2Survival
    return SPEA2(pop_size=pop_size, sampling=sampling, survival=SPEA2Survival(normalize=True))


def _ctaea(pop_size, sampling):
    from pymoo.algorithms.moo.ctaea import CTAEA
    return CTAEA(ref_dirs=_ref_dirs(pop_size), sampling=sampling)


def _rvea(pop_size, sampling):
    from wmr_pymoo.algorithms.penalty import PenaltyRVEA
    return PenaltyRVEA(ref_dirs=_ref_dirs(pop_size), sampling=sampling)


def _moead(pop_size, sampling):
    from wmr_pymoo.algorithms.penalty import PenaltyMOEAD
    return PenaltyMOEAD(ref_dirs=_ref_dirs(pop_size), n_neighbors=15, prob_neighbor_mating=0.7, sampling=sampling)


#: GDE3's setting as proposed by Kukkonen and Lampinen (and pymoo.experimental's GDE3 default).
GDE3_F, GDE3_CR = 0.1, 0.9


def _gde3(pop_size, sampling):
    # pymoo.algorithms.moo.gde3, not pymoo.experimental's GDE3: that one draws from NumPy's global
    # random state, so a seed did not reproduce its runs
    from pymoo.algorithms.moo.gde3 import GDE3
    return GDE3(pop_size=pop_size, variant="DE/rand/1/bin", CR=GDE3_CR, F=GDE3_F, sampling=sampling)


ALGORITHMS: dict[str, AlgorithmSpec] = {a.name: a for a in (
    AlgorithmSpec("hmode", "HMODE", lambda n, s: hmode_paper(pop_size=n, sampling=s),
                  description=f"paper preset: HMODE(pop 100, CR={HMODE_PAPER_CR}), five DE variants"),
    AlgorithmSpec("hmode-adaptive", "HMODE adaptive", lambda n, s: HMODE(pop_size=n, adaptive=True, sampling=s),
                  description="HMODE(adaptive=True): the five DE islands and an SBX island re-sized by their "
                              "survivors (floor 2 %), SHADE memories of CR and F per island, JADE archive, p-best "
                              "20 %; on trajectory problems a time-scaling island (20 %) running rejected trials' paths at their "
                              "fastest feasible speed"),
    AlgorithmSpec("mode", "MODE", lambda n, s: hmode_paper(pop_size=n, variants=("rand/1",), sampling=s),
                  description=f"HMODE(pop 100, CR={HMODE_PAPER_CR}, variants=('rand/1',)): DE/rand/1/bin"),
    AlgorithmSpec("nsga2_paper", "NSGA-II (paper)", lambda n, s: nsga2_paper(pop_size=n, sampling=s),
                  description=(f"paper preset: SBX p={NSGA2_PAPER['crossover_prob']} "
                               f"eta={NSGA2_PAPER['crossover_eta']}, PM p_var={NSGA2_PAPER['mutation_prob_var']} "
                               f"eta={NSGA2_PAPER['mutation_eta']}")),
    AlgorithmSpec("nsga2", "NSGA-II", _nsga2, description="pymoo defaults (SBX eta=15, PM eta=20)"),
    AlgorithmSpec("nsga3", "NSGA-III", _nsga3, description="100 Das-Dennis directions"),
    AlgorithmSpec("unsga3", "U-NSGA-III", _unsga3, description="100 Das-Dennis directions, pop 100"),
    AlgorithmSpec("smsemoa", "SMS-EMOA", _smsemoa, description="pymoo defaults, 100 offspring per generation"),
    AlgorithmSpec("agemoea", "AGE-MOEA", _agemoea, requires="numba"),
    AlgorithmSpec("agemoea2", "AGE-MOEA2", _agemoea2, requires="numba",
                  description="pymoo defaults; a front point at the ideal point projected on the diagonal "
                              "(pymoo 0.6.2 divides by zero there)"),
    AlgorithmSpec("spea2", "SPEA2", _spea2, description="pymoo defaults, a fresh normalising survival per run"),
    AlgorithmSpec("ctaea", "C-TAEA", _ctaea, description="100 Das-Dennis directions"),
    # pymoo's RVEA ignores the violation and its MOEAD asserts 'This implementation of MOEAD does not
    # support any constraints.': both search on pymoo's ConstraintsAsPenalty (algorithms/penalty.py)
    AlgorithmSpec("rvea", "RVEA", _rvea,
                  description="100 Das-Dennis directions; constraints as penalty (pymoo ConstraintsAsPenalty, "
                              "F + 1e6 CV)"),
    AlgorithmSpec("moead", "MOEA/D", _moead,
                  description="100 Das-Dennis directions, 15 neighbours, PBI decomposition (pymoo default); "
                              "constraints as penalty (pymoo ConstraintsAsPenalty, F + 1e6 CV)"),
    AlgorithmSpec("gde3", "GDE3", _gde3,
                  description=f"pymoo.algorithms.moo.gde3: DE/rand/1/bin F={GDE3_F} CR={GDE3_CR}, bounce-back "
                              "repair, one-to-one replacement by constrained domination"),
)}

#: The paper's two presets under the names of ``wmr-plan run``, ``plan()`` and the reproduction.
PRESETS = {"nsga2": "nsga2_paper", "hmode": "hmode"}
#: What ``wmr-plan run --algorithm`` and ``plan(algorithm=...)`` accept: the paper's presets and the
#: adaptive HMODE (the reproduction runs ``PRESETS`` only).
RUN_ALGORITHMS = {**PRESETS, "hmode-adaptive": "hmode-adaptive"}


def missing_requirement(name: str) -> str:
    """Why algorithm ``name`` cannot be built here (an optional package is missing: one line naming the
    extra that brings it), or ``""``."""
    spec = ALGORITHMS[name]
    return missing_extra(spec.requires, f"pymoo's {spec.label}") if spec.requires else ""


def make_algorithm(name: str, pop_size: int = PAPER_POP_SIZE, sampling=None):
    """A fresh pymoo algorithm by registry name.

    Parameters
    ----------
    name : str
        A key of ``ALGORITHMS``.
    pop_size : int >= 2
    sampling : {"corridor", "uniform"}, pymoo Sampling or None
        Initial population (``make_sampling``; None: ``DefaultSampling``, the problem's own).
    """
    if not isinstance(name, str) or name not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {plain(name)}; valid names are {', '.join(ALGORITHMS)}")
    pop_size = require_int("pop_size", pop_size, MIN_POP_SIZE)
    require_population_fits("pop_size", pop_size)
    return ALGORITHMS[name].factory(pop_size, make_sampling(sampling))


def make_preset(name: str, pop_size: int = PAPER_POP_SIZE, sampling=None):
    """The paper preset ``"nsga2"`` or ``"hmode"`` (``PRESETS``), or ``"hmode-adaptive"``
    (``RUN_ALGORITHMS``), as ``wmr-plan run`` builds it."""
    if not isinstance(name, str) or name not in RUN_ALGORITHMS:
        raise ValueError(f"algorithm: expected one of {', '.join(RUN_ALGORITHMS)}, got {plain(name)}")
    return make_algorithm(RUN_ALGORITHMS[name], pop_size, sampling)
