"""Robot presets: makers' published figures for the robots people own, and the paper's robot.

A scenario file names one with ``[robot] preset = "turtlebot3_burger"``; any key of ``[robot]`` or
``[limits]`` it also gives overrides the preset's value.  Every figure below carries its source; what
no maker publishes is marked *estimate* with how it was made.  ``wmr-plan robots`` prints the table.

Sources
-------
``e-manual``  ROBOTIS TurtleBot3 e-manual, "Specifications" (emanual.robotis.com/docs/en/platform/
              turtlebot3/features/): maximum translational / rotational velocity, size, weight.
``OpenCR``    ROBOTIS OpenCR firmware, ``turtlebot3_burger.h`` / ``turtlebot3_waffle.h``:
              ``WHEEL_RADIUS``, ``WHEEL_SEPARATION``, ``ROBOT_RADIUS``.
``nav``       ROBOTIS ``turtlebot3_navigation2/param/*.yaml`` (``acc_lim_x``, ``decel_lim_x``) and
              ``turtlebot3_navigation/param/costmap_common_params_*.yaml`` (``footprint``).
``jackal``    Clearpath ``jackal_description/urdf/jackal.urdf.xacro`` (wheel radius, track, masses,
              chassis inertia), ``jackal_control/config/control.yaml`` (velocity and acceleration
              limits), ``jackal_navigation/params/costmap_common_params.yaml`` (navigation footprint);
              Clearpath's Jackal spec sheet (outer size 508 x 430 mm, 17 kg, 2.0 m/s).
``paper``     Jeyaraj et al., Table III, as ``RobotParams``' defaults (see ``model/robot.py``).

``wheel_speed_max`` (rad/s, per wheel; ``RobotParams.wheel_speed_max``) and ``omega_max`` (rad/s, the
turn-rate limit; ``limits``) are constraints of every scene planned for the preset (issue 33 item 2).
No preset gives ``motor_no_load_speed`` (the DC motor line): the makers' no-load figures are of the
motor alone at one supply voltage (see the TurtleBot3 Burger's ``wheel_speed_max`` source); a scene
sets it when it knows its motors.  ``footprint`` (a polygon in the robot's frame, x forward, m, as ROS
navigation's ``footprint``) is the oriented footprint of issue 33 (item 3) that ``[robot] footprint =
"preset"`` plans with (the disc radius then its circumscribed radius, 0.148 m for the Burger, 0.305 m
for the Waffle Pi); a preset alone plans with its disc ``radius`` (the makers' ROBOT_RADIUS), so that
scenes written before plan as before.
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields

from wmr_pymoo.model.robot import RobotParams


@dataclass(frozen=True)
class RobotPreset:
    """One robot: its ``RobotParams``, its own limits, and where each number comes from.

    Parameters
    ----------
    name : str
        The key a scenario file gives (``[robot] preset = NAME``).
    title : str
        The robot's name as its maker gives it.
    robot : RobotParams
        Mass (kg), wheel radius (m), half track (m), inertia (kg*m^2), wheel torque limit (N*m),
        footprint disc radius (m).
    robot : RobotParams
        ... and the largest wheel angular speed ``wheel_speed_max``, rad/s (None: no limit).
    limits : dict
        Of ``v_max`` (m/s), ``a_max`` (m/s^2), ``j_max`` (m/s^3) and ``omega_max`` (rad/s): those the
        preset gives (the paper's robot gives none; its limits are per application).
    footprint : tuple of (x, y) or None
        Polygon in the robot's frame, m: the oriented footprint of ``[robot] footprint = "preset"``.
    sources : dict
        Each key above (and ``inertia`` ...) -> the source or the estimate, one short phrase.
    """

    name: str
    title: str
    robot: RobotParams
    limits: dict = field(default_factory=dict)
    footprint: tuple | None = None
    sources: dict = field(default_factory=dict)

    @property
    def wheel_speed_max(self) -> float | None:
        """Largest wheel angular speed, rad/s (``robot.wheel_speed_max``)."""
        return self.robot.wheel_speed_max

    def values(self) -> dict:
        """Every value of the preset by its scenario key (``robot.*`` and ``limits.*``), SI; a limit the
        preset does not give (None) is left out."""
        out = {f"robot.{f.name}": getattr(self.robot, f.name) for f in fields(self.robot)
               if getattr(self.robot, f.name) is not None}
        out.update({f"limits.{k}": v for k, v in self.limits.items()})
        return out


def _box_inertia(mass: float, length: float, width: float) -> float:
    """I_z of a uniform box of ``mass`` kg and ``length`` x ``width`` m about its centre, kg*m^2."""
    return mass * (length ** 2 + width ** 2) / 12.0


#: Time to reach a_max from rest, s, for the j_max estimates: no maker publishes a jerk limit.
_JERK_RISE = 0.1

PRESETS = {p.name: p for p in (
    RobotPreset(
        name="paper", title="Jeyaraj et al.'s robot (the package's defaults)",
        robot=RobotParams(),
        sources={"mass": "paper Table III: 5 kg",
                 "wheel_radius": "paper Table III: printed 0.15 cm, read as m (model/robot.py)",
                 "half_track": "paper Table III: 0.1 m between the wheels",
                 "inertia": "paper Table III: 26 kg*m^2", "tau_max": "paper Table III: 1 N*m",
                 "radius": "derived: the disc around the wheels, sqrt(r^2 + b^2) = 0.158 m, rounded up",
                 "limits": "none: each application gives its own [limits]"}),
    RobotPreset(
        name="turtlebot3_burger", title="ROBOTIS TurtleBot3 Burger",
        robot=RobotParams(mass=1.0, wheel_radius=0.033, half_track=0.080,
                          inertia=_box_inertia(1.0, 0.138, 0.178), tau_max=1.4, radius=0.105,
                          wheel_speed_max=0.22 / 0.033),
        limits={"v_max": 0.22, "a_max": 2.5, "j_max": 2.5 / _JERK_RISE, "omega_max": 2.84},
        footprint=((-0.105, -0.105), (-0.105, 0.105), (0.041, 0.105), (0.041, -0.105)),
        sources={"mass": "e-manual: 1 kg", "wheel_radius": "OpenCR: 0.033 m",
                 "half_track": "OpenCR: WHEEL_SEPARATION 0.160 m / 2",
                 "inertia": "estimate: uniform box of 1 kg, 138 x 178 mm (e-manual size)",
                 "tau_max": "estimate: Dynamixel XL430-W250 stall torque 1.4 N*m at 11.1 V (datasheet, "
                            "a peak, not a continuous torque)",
                 "radius": "OpenCR: ROBOT_RADIUS 0.105 m (also nav2 robot_radius); the footprint's corners "
                           "are 0.148 m out: override radius for the enclosing disc",
                 "v_max": "e-manual and OpenCR: 0.22 m/s (rotational 2.84 rad/s)",
                 "a_max": "nav: acc_lim_x 2.5 m/s^2 (burger.yaml)",
                 "omega_max": "e-manual and OpenCR: maximum rotational velocity 2.84 rad/s",
                 "j_max": f"estimate: a_max reached in {_JERK_RISE} s",
                 "wheel_speed_max": "derived: v_max / wheel_radius = 6.67 rad/s (the XL430-W250's "
                                    "no-load 57 rpm = 5.97 rad/s at 11.1 V is lower: uncertain)",
                 "footprint": "nav: costmap_common_params_burger.yaml footprint"}),
    RobotPreset(
        name="turtlebot3_waffle_pi", title="ROBOTIS TurtleBot3 Waffle Pi",
        robot=RobotParams(mass=1.8, wheel_radius=0.033, half_track=0.1435,
                          inertia=_box_inertia(1.8, 0.281, 0.306), tau_max=2.7, radius=0.220,
                          wheel_speed_max=0.26 / 0.033),
        limits={"v_max": 0.26, "a_max": 2.5, "j_max": 2.5 / _JERK_RISE, "omega_max": 1.82},
        footprint=((-0.235, -0.195), (-0.235, 0.195), (0.107, 0.195), (0.107, -0.195)),
        sources={"mass": "e-manual: 1.8 kg", "wheel_radius": "OpenCR: 0.033 m",
                 "half_track": "OpenCR: WHEEL_SEPARATION 0.287 m / 2",
                 "inertia": "estimate: uniform box of 1.8 kg, 281 x 306 mm (e-manual size)",
                 "tau_max": "estimate: Dynamixel XM430-W210 stall torque about 2.7 N*m at 11.1 V "
                            "(datasheet, recalled; a peak, not a continuous torque)",
                 "radius": "OpenCR: ROBOT_RADIUS 0.220 m; the footprint's corners are 0.305 m out: "
                           "override radius for the enclosing disc",
                 "v_max": "e-manual: 0.26 m/s (rotational 1.82 rad/s; one OpenCR version caps at 0.25)",
                 "a_max": "nav: decel_lim_x 2.5 m/s^2 (waffle_pi.yaml; acc_lim_x 3.0)",
                 "omega_max": "e-manual: maximum rotational velocity 1.82 rad/s",
                 "j_max": f"estimate: a_max reached in {_JERK_RISE} s",
                 "wheel_speed_max": "derived: v_max / wheel_radius = 7.88 rad/s",
                 "footprint": "nav: costmap_common_params_waffle_pi.yaml footprint (0.342 x 0.390 m, "
                              "larger than the 281 x 306 mm body)"}),
    RobotPreset(
        name="jackal", title="Clearpath Jackal (skid steer, planned as a differential drive)",
        # URDF: chassis 16.523 kg + four wheels of 0.477 kg; I_z: chassis izz 0.4485 plus each wheel's
        # izz 0.0013 and 0.477 * (0.131^2 + 0.1878^2) (wheelbase 0.262 m, track 0.37559 m).
        robot=RobotParams(mass=16.523 + 4 * 0.477, wheel_radius=0.098, half_track=0.37559 / 2,
                          inertia=0.4485 + 4 * (0.0013 + 0.477 * (0.131 ** 2 + (0.37559 / 2) ** 2)),
                          tau_max=0.5 * 9.81 * (16.523 + 4 * 0.477) / 2 * 0.098,
                          radius=0.333, wheel_speed_max=2.0 / 0.098),
        limits={"v_max": 2.0, "a_max": 20.0, "j_max": 20.0 / _JERK_RISE, "omega_max": 4.0},
        footprint=((-0.254, -0.215), (-0.254, 0.215), (0.254, 0.215), (0.254, -0.215)),
        sources={"mass": "jackal: URDF chassis 16.523 kg + 4 wheels x 0.477 kg (spec sheet: 17 kg)",
                 "wheel_radius": "jackal: URDF 0.098 m",
                 "half_track": "jackal: URDF track 0.37559 m / 2 (the controller's "
                               "wheel_separation_multiplier 1.5 models skid; not applied here)",
                 "inertia": "jackal: URDF chassis izz 0.4485 kg*m^2 plus the wheels (parallel axes)",
                 "tau_max": "estimate: per side, the torque at which the wheels slip (friction 0.5 "
                            "of the URDF's Gazebo tags, half the weight, r = 0.098 m)",
                 "radius": "estimate: the disc around the footprint below, hypot(0.254, 0.215) m",
                 "v_max": "jackal: control.yaml max_velocity 2.0 m/s (spec sheet 2.0 m/s)",
                 "a_max": "jackal: control.yaml max_acceleration 20 m/s^2 (the torque estimate "
                          "binds first: 4.9 m/s^2)",
                 "j_max": f"estimate: a_max reached in {_JERK_RISE} s",
                 "omega_max": "jackal: control.yaml angular max_velocity 4.0 rad/s (github.com/jackal/jackal, "
                              "jackal_control/config/control.yaml, read again in a stored copy)",
                 "wheel_speed_max": "derived: v_max / wheel_radius = 20.4 rad/s",
                 "footprint": "estimate: the spec sheet's outer 508 x 430 mm (recalled), centred on "
                              "the axles' midpoint; the navigation footprint, 0.42 x 0.33 m "
                              "(jackal_navigation/params/costmap_common_params.yaml), is narrower than the "
                              "wheels (track + wheel width 0.416 m) and padded by 0.1 m"}),
)}

#: The preset a scenario without ``[robot]`` plans for.
DEFAULT_PRESET = "paper"


def get_preset(name) -> RobotPreset:
    """The preset called ``name``; else ``ValueError`` naming the known ones (one line)."""
    if not isinstance(name, str) or name not in PRESETS:
        from wmr_pymoo.validation import plain
        raise ValueError(f"robot.preset: unknown robot preset (known: {', '.join(PRESETS)}) (got {plain(name)})")
    return PRESETS[name]


def describe_robot(robot: RobotParams, limits=None, preset: str | None = None) -> str:
    """One line: the preset (or "custom") and the values the planner uses, SI."""
    head = f"robot: {preset}" if preset else "robot: custom"
    if preset in PRESETS:
        p = PRESETS[preset]
        given = {} if limits is None else {k: getattr(limits, k) for k in p.limits}
        if p.robot != robot or any(given[k] != v for k, v in p.limits.items() if k in given):
            head += " with overrides"
    text = (f"{head} (mass {robot.mass:.4g} kg, wheel radius {robot.wheel_radius:.4g} m, half track "
            f"{robot.half_track:.4g} m, inertia {robot.inertia:.4g} kg*m^2, tau_max {robot.tau_max:.4g} N*m, "
            f"footprint radius {robot.radius:.4g} m")
    if robot.footprint is not None:
        text += f", oriented footprint of {len(robot.footprint)} vertices (circumscribed radius {robot.footprint_radius:.4g} m)"
    if robot.wheel_speed_max is not None:
        text += f", wheel_speed_max {robot.wheel_speed_max:.4g} rad/s"
    if robot.motor_no_load_speed is not None:
        text += f", motor_no_load_speed {robot.motor_no_load_speed:.4g} rad/s"
    if limits is not None:
        text += f"; v_max {limits.v_max:.4g} m/s, a_max {limits.a_max:.4g} m/s^2, j_max {limits.j_max:.4g} m/s^3"
        if limits.omega_max is not None:
            text += f", omega_max {limits.omega_max:.4g} rad/s"
    return text + ")"
