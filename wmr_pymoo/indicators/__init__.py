"""Performance measures: the paper's Section 4 (AFMF, RNI, SSM, OO, AE) and HV, IGD+ with a fixed
normalization, as plain NumPy functions, one idea per module.

* ``nondominated``  -- ``non_dominated_mask``; ``rni`` (eq. 24);
* ``compromise``    -- ``fuzzy_membership``, ``afmf`` (eq. 23), ``union_bounds``, ``Compromise``, and
  ``AFMFDecision``, the same choice as a pymoo ``DecisionMaking``;
* ``spread``        -- ``ssm`` (eq. 25, Deb's Delta);
* ``cost``          -- ``optimizer_overhead`` (OO, eq. 26), ``algorithm_effort`` (AE, eq. 27);
* ``normalization`` -- ``Normalization`` (ideal -> 0, nadir -> 1);
* ``hv``            -- ``hypervolume``, ``convergence_curve``;
* ``igd``           -- ``igd_plus``;
* ``reference``     -- the fixed normalization of each shipped application (``normalization(app)``).

The functions are re-exported here: ``from wmr_pymoo.indicators import afmf, hypervolume``.
"""
from wmr_pymoo.indicators.compromise import AFMFDecision, Compromise, afmf, fuzzy_membership, union_bounds
from wmr_pymoo.indicators.cost import algorithm_effort, optimizer_overhead
from wmr_pymoo.indicators.hv import convergence_curve, hypervolume
from wmr_pymoo.indicators.igd import igd_plus
from wmr_pymoo.indicators.nondominated import non_dominated_mask, rni
from wmr_pymoo.indicators.normalization import Normalization
from wmr_pymoo.indicators.spread import ssm

__all__ = ["AFMFDecision", "Compromise", "Normalization", "afmf", "algorithm_effort", "convergence_curve", "fuzzy_membership",
           "hypervolume", "igd_plus", "non_dominated_mask", "optimizer_overhead", "rni", "ssm", "union_bounds"]
