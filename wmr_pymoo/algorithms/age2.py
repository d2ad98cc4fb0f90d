"""pymoo's AGE-MOEA2 with the division by zero of its survival mended.

pymoo 0.6.2's ``AGEMOEA2Survival.pairwise_distances`` projects every point of the normalised first
front onto the front's estimated manifold, ``x / ||x+||_p``, where ``x+`` are the point's positive
coordinates.  A point at the ideal point has none (after pymoo's rounding to 12 digits its
coordinates are 0 and -1e-12, as a front that collapses on ZDT2 and ZDT4 leaves it), the norm is 0 and
the compiled projection raises ``ZeroDivisionError``: the run ends (the benchmark grid lost 6 of
22 AGE-MOEA2 runs on ZDT2 and ZDT4 so).  ``GuardedAGEMOEA2Survival`` gives such a point the coordinates
``TINY`` in every objective before pymoo's computation, so it is projected onto the manifold's point
on the diagonal (the direction of the ideal point is undefined; the diagonal is the neutral one);
every other point is passed as it is, so a run in which no such point occurs is pymoo's run to the bit.
"""
from __future__ import annotations

import numpy as np
from pymoo.algorithms.moo.age2 import AGEMOEA2, AGEMOEA2Survival

__all__ = ["TINY", "GuardedAGEMOEA2Survival", "guarded_agemoea2"]

#: The coordinates given to a point of the normalised front with no positive coordinate.
TINY = 1e-12


class GuardedAGEMOEA2Survival(AGEMOEA2Survival):
    """AGE-MOEA2's survival, defined where the front has a point at its ideal point."""

    @staticmethod
    def pairwise_distances(front, p):
        front = np.asarray(front, dtype=float)
        at_ideal = ~np.any(front > 0.0, axis=1)
        if at_ideal.any():
            front = front.copy()
            front[at_ideal] = TINY
        return AGEMOEA2Survival.pairwise_distances(front, p)


def guarded_agemoea2(**kwargs) -> AGEMOEA2:
    """``pymoo.algorithms.moo.age2.AGEMOEA2(**kwargs)`` with ``GuardedAGEMOEA2Survival``."""
    algorithm = AGEMOEA2(**kwargs)
    algorithm.survival = GuardedAGEMOEA2Survival()
    return algorithm
