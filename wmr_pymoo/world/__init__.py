"""The world the robot moves in: scenes, scenario files, obstacle geometry and the clearance.

* ``scene``      -- ``Scene``: robot, limits, workspace, start, (moving) goal, obstacles, in SI;
* ``scenario``   -- TOML scenario files and ``scene.json``: loading and validation (``ScenarioError``);
* ``geometry``   -- obstacle shapes and their exact planar signed distances (NumPy);
* ``broadphase`` -- ``GridIndex``: which (point, obstacle) pairs can come within a reach;
* ``clearance``  -- ``ClearanceModel``: batched python-fcl clearance queries (the only fcl import);
* ``polygons``   -- simple polygons with holes: validation, exact convex parts (the only shapely import);
* ``meshes``     -- trimesh prisms and exact mesh footprints per component (the only trimesh import);
* ``maps``       -- ROS map_server occupancy grids turned into obstacles (the only Pillow import);
* ``generate``   -- seeded fields of many small obstacles (benchmarks and tests).
"""
