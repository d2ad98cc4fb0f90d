"""wmr_pymoo: multi-objective trajectory planning of differential-drive mobile robots on pymoo.

>>> from pymoo.optimize import minimize
>>> from wmr_pymoo import WMRProblem, HMODE
>>> res = minimize(WMRProblem("app1"), HMODE(), ("n_gen", 100), seed=1)   # doctest: +SKIP

The package is layered: ``model`` (the physics of one path) and ``world`` (scenes, geometry,
clearance) below ``problems`` (the pymoo adapters), ``operators`` and ``indicators``; then
``algorithms``, ``viz``, the ``planner`` and the ``experiments``; ``cli`` on top.  See
``docs/architecture.md``.
"""
from wmr_pymoo.algorithms.hmode import HMODE
from wmr_pymoo.algorithms.presets import hmode_paper, nsga2_paper
from wmr_pymoo.model.robot import Limits, RobotParams
from wmr_pymoo.operators.sampling import CorridorSampling
from wmr_pymoo.planner import plan
from wmr_pymoo.problems.wmr import WMRProblem
from wmr_pymoo.world.scenario import ScenarioError, list_scenarios, load_scenario
from wmr_pymoo.world.scene import Scene

__all__ = ["WMRProblem", "HMODE", "hmode_paper", "nsga2_paper", "CorridorSampling", "RobotParams", "Limits",
           "Scene", "ScenarioError", "load_scenario", "list_scenarios", "plan"]
__version__ = "0.1.0"
