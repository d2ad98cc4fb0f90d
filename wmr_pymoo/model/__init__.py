"""The physics of one path, in plain NumPy (SI units): nothing here knows obstacles or pymoo.

* ``robot``   -- ``RobotParams``, ``Limits``, kinematics along a path, wheel torques (eq. 7-11, 19-20);
* ``nurbs``   -- cubic NURBS curves in per-span power form, evaluated for a whole population;
* ``timelaw`` -- the rest-to-rest C2 time law u(t) from the segment durations.
"""
