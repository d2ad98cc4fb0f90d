"""The paper's algorithm settings as ready-made pymoo algorithms.

NSGA-II (Section 3.1.1): population 100, 100 generations, SBX crossover with probability 0.7 and
distribution index 10, polynomial mutation with distribution index 100 and probability 0.01 per
variable.  Both presets start from ``CorridorSampling`` (see ``sampling.py``) unless told
otherwise; ``sampling="uniform"`` gives the paper's uniform random initialization.
"""
from __future__ import annotations

from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.operators.crossover.sbx import SBX
from pymoo.operators.mutation.pm import PM
from pymoo.operators.sampling.rnd import FloatRandomSampling

from .sampling import CorridorSampling

PAPER_N_GEN = 100
PAPER_POP_SIZE = 100


def make_sampling(sampling="corridor"):
    """A pymoo Sampling from a name ("corridor" or "uniform") or a Sampling instance."""
    if sampling == "corridor":
        return CorridorSampling()
    if sampling == "uniform":
        return FloatRandomSampling()
    if isinstance(sampling, str):
        raise ValueError(f"sampling: expected 'corridor' or 'uniform', got {sampling!r}")
    return sampling


def nsga2_paper(pop_size: int = PAPER_POP_SIZE, sampling="corridor") -> NSGA2:
    """pymoo NSGA-II with the paper's operators (run it for ``PAPER_N_GEN`` generations)."""
    return NSGA2(pop_size=pop_size, sampling=make_sampling(sampling),
                 crossover=SBX(prob=0.7, eta=10), mutation=PM(prob_var=0.01, eta=100))
