"""Optimization algorithms that plug into pymoo, the paper's presets and the one registry of names.

* ``hmode``    -- ``HMODE``, the heterogeneous multi-objective differential evolution of the paper
  (Section 3.2 and Appendix), assembled from ``wmr_pymoo.operators``;
* ``presets``  -- the paper's settings: ``nsga2_paper``, ``hmode_paper``, ``PAPER_N_GEN``;
* ``registry`` -- every algorithm by name (``wmr-plan run``, ``plan()``, the benchmark suite and
  the reproduction build theirs there).
"""

from wmr_pymoo.algorithms.hmode import HMODE
from wmr_pymoo.algorithms.presets import PAPER_N_GEN, PAPER_POP_SIZE, hmode_paper, nsga2_paper
from wmr_pymoo.operators.mutation import DEFAULT_VARIANTS, VARIANTS

__all__ = ["HMODE", "VARIANTS", "DEFAULT_VARIANTS", "PAPER_N_GEN", "PAPER_POP_SIZE", "hmode_paper", "nsga2_paper"]
