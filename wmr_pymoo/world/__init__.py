"""The world the robot moves in: scenes, scenario files, obstacle geometry and the clearance.

* ``scene``      -- ``Scene``: robot, limits, workspace, start, (moving) goal, obstacles, in SI;
* ``scenario``   -- TOML scenario files and ``scene.json``: loading and validation (``ScenarioError``);
* ``geometry``   -- obstacle shapes and their exact planar signed distances (NumPy);
* ``broadphase`` -- ``GridIndex``: which (point, obstacle) pairs can come within a reach;
* ``clearance``  -- ``ClearanceModel``: batched python-fcl clearance queries (the only fcl import);
* ``meshes``     -- trimesh prisms and mesh footprints (the only trimesh import);
* ``generate``   -- seeded fields of many small obstacles (benchmarks and tests).
"""
