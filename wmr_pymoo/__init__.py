"""wmr_pymoo: multi-objective trajectory planning of differential-drive mobile robots on pymoo.

>>> from pymoo.optimize import minimize
>>> from wmr_pymoo import WMRProblem, HMODE
>>> res = minimize(WMRProblem("app1"), HMODE(), ("n_gen", 100), seed=1)   # doctest: +SKIP
"""
from wmr_pymoo.algorithms.hmode import HMODE
from wmr_pymoo.algorithms.presets import hmode_paper, nsga2_paper
from wmr_pymoo.problems.wmr import WMRProblem
from wmr_pymoo.model.robot import Limits, RobotParams
from wmr_pymoo.operators.sampling import CorridorSampling
from wmr_pymoo.world.scenario import ScenarioError, list_scenarios, load_scenario
from wmr_pymoo.world.scene import Scene

__all__ = ["WMRProblem", "HMODE", "hmode_paper", "nsga2_paper", "CorridorSampling", "RobotParams", "Limits",
           "Scene", "ScenarioError", "load_scenario", "list_scenarios"]
__version__ = "0.1.0"
