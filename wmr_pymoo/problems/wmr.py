"""``WMRProblem``: the trajectory planning problem as a vectorized pymoo ``Problem``."""
from __future__ import annotations

import numpy as np
from pymoo.core.problem import Problem

from wmr_pymoo.problems.trajectory import CLEARANCE_FLOOR, LIMIT_MARGIN, Trajectory, TrajectoryModel
from wmr_pymoo.world.scenario import load_scenario
from wmr_pymoo.world.scene import Scene


class WMRProblem(Problem):
    """Bi-objective trajectory planning of a differential-drive robot (travel time, effort).

    Parameters
    ----------
    scenario : str, path or Scene
        A shipped scenario name (``"app1"`` ... ``"app5"``), a TOML scenario file or a ``Scene``.
    n_samples : int
        Samples per trajectory for the constraints and the effort quadrature (default 100).
    limit_margin : float
        Relative margin kept below the speed, acceleration, jerk and torque limits at the samples
        (default 0.01, so the limits hold between samples too); 0 to check the limits themselves.
    clearance : {"auto", "per_obstacle", "worst"}
        One clearance constraint per obstacle, or one for the worst obstacle; "auto" (default):
        per obstacle for scenes of at most 32 obstacles, the worst beyond.
    clearance_floor : float or None
        The clearance constraints saturate at ``-clearance_floor`` (default 1.0; None: no floor).

    Notes
    -----
    ``F = [T, effort]``; ``G`` holds, in ``constraint_names`` order, the graded speed,
    acceleration, jerk and torque constraints (log of the max ratio to the limit) and the
    clearance constraints (worst clearance shortfall over the robot radius, at least
    ``-clearance_floor``).  ``G <= 0`` is feasible.

    Two attributes tell generic code about the problem: ``default_sampling``, the initial
    population that ``DefaultSampling`` (the default of ``HMODE``, ``hmode_paper``, ``nsga2_paper``
    and ``plan``) uses, since uniform points in the bounds are almost never feasible: the scene's
    ``sampling`` (``"routes"`` for a new scene, ``"corridor"`` for the shipped applications and the
    class default); and
    ``objective_names = ("T", "effort")``, the names of the progress columns (``PlanningOutput``).
    """

    #: The initial population ``DefaultSampling`` draws for this problem (``make_sampling`` name).
    default_sampling = "corridor"
    #: Names of the objectives F[:, 0] (travel time, s) and F[:, 1] (effort).
    objective_names = ("T", "effort")

    def __init__(self, scenario, n_samples: int = 100, limit_margin: float = LIMIT_MARGIN,
                 clearance: str = "auto", clearance_floor: float | None = CLEARANCE_FLOOR, **kwargs):
        scene = scenario if isinstance(scenario, Scene) else load_scenario(scenario)
        self.scene = scene
        self.default_sampling = getattr(scene, "sampling", type(self).default_sampling)  # the scene's choice
        self.model = TrajectoryModel(scene, n_samples, limit_margin, clearance_floor=clearance_floor,
                                     clearance=clearance)
        super().__init__(n_var=self.model.n_var, n_obj=2, n_ieq_constr=len(self.model.constraint_names),
                         xl=self.model.xl, xu=self.model.xu, vtype=float, **kwargs)

    @property
    def constraint_names(self) -> tuple:
        return self.model.constraint_names

    def _evaluate(self, x, out, *args, **kwargs):
        ev = self.model.evaluate(x)
        out["F"], out["G"] = ev.F, ev.G

    def trajectory(self, x) -> Trajectory:
        """The trajectory of one decision vector, to be sampled at any times."""
        return Trajectory(self.model, np.asarray(x, dtype=float))
