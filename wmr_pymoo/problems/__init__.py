"""The pymoo adapters: decision vectors -> trajectories -> objectives and constraints.

* ``trajectory``  -- ``TrajectoryModel`` (decode, sample, objectives, graded constraints) and the
  callable ``Trajectory``: joins the path physics (``model``) and the clearance (``world``);
* ``wmr``         -- ``WMRProblem``, the vectorized pymoo ``Problem``;
* ``wrapper``     -- ``ProblemWrapper``, the base of the problems that wrap another, and
  ``TimedProblem`` (evaluation time T_PFP);
* ``distributed`` -- ``DaskProblem``: one population's evaluation in chunks on Dask workers.
"""
