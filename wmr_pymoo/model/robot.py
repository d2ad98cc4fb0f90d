"""Robot parameters, limits, and the differential-drive kinematics and wheel-torque dynamics.

All quantities are SI: m, s, kg, kg*m^2, N*m, rad.  The equations are those of Section 2.4-2.5 of
Jeyaraj et al. (see ``docs/formulation.md``): eq. (7)-(11) for the kinematics along a path and
eq. (19)-(20) for the torques of the right and left wheels.
"""
from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from wmr_pymoo.model.footprint import check_footprint, footprint_radius
from wmr_pymoo.model.ops import NUMPY
from wmr_pymoo.model.physics import acceleration, jerk, kinematics
from wmr_pymoo.validation import require_quantity

#: The physical quantity (``wmr_pymoo.validation.RANGES``) of each parameter: its accepted range.
_QUANTITY = {"mass": "mass", "wheel_radius": "robot_length", "half_track": "robot_length",
            "inertia": "inertia", "tau_max": "tau_max", "radius": "robot_length",
            "v_max": "v_max", "a_max": "a_max", "j_max": "j_max", "wheel_speed_max": "wheel_speed",
            "motor_no_load_speed": "wheel_speed", "omega_max": "omega_max"}


#: The parameters that may be None: no such limit, no constraint at all.
_OPTIONAL = ("wheel_speed_max", "motor_no_load_speed", "omega_max")


def _require_in_range(owner: str, **values: float) -> None:
    """Each value a finite number within the physical range of its quantity; else ``ValueError``."""
    for key, value in values.items():
        if value is None and key in _OPTIONAL:
            continue
        require_quantity(f"{owner}.{key}", value, _QUANTITY[key])


@dataclass(frozen=True)
class RobotParams:
    """Physical parameters of a differential-drive robot (paper Table III, SI units).

    Parameters
    ----------
    mass : float
        Total mass m = m1 + 2 m2 in kg (Table III: 5 kg).
    wheel_radius : float
        Driving wheel radius r in m.  Table III prints "0.15 cm"; read as metres, which is what
        reproduces the time scale of the paper's Tables IV-VIII.
    half_track : float
        Half the distance between the driving wheels, b, in m (Table III: 0.1 m between wheels).
    inertia : float
        Moment of inertia I_z of the platform about the vertical axis, kg*m^2 (Table III: 26).
    tau_max : float
        Torque limit of each wheel actuator, N*m (Table III: 1).
    radius : float
        Radius of the disc footprint used for clearance, m.  The default 0.16 m encloses the two
        wheels: each wheel's contact patch spans +-r fore/aft at lateral offset +-b, so the farthest
        wheel point is at sqrt(r^2 + b^2) = 0.158 m from the centre.
    wheel_speed_max : float or None
        Largest angular speed of each wheel, rad/s: |v +- b omega| / r <= wheel_speed_max.  None
        (the default, the paper's robot): no such limit, no constraint.
    motor_no_load_speed : float or None
        The wheel motors' no-load speed omega_nl, rad/s: with it each wheel keeps to the DC motor's
        torque-speed line |tau| <= tau_max (1 - |omega_w| / omega_nl), ``tau_max`` the stall torque.
        None (the default): no such limit.
    footprint : tuple of (x, y) or None
        The oriented footprint, a convex polygon in the robot's frame (x forward), m, that turns with
        the heading (``model/footprint.py``); kept counter-clockwise.  None (the default): the disc of
        ``radius``.  With a footprint, ``radius`` must be at least its circumscribed radius (the disc
        that bounds it in every heading; the scenario reader sets it so when the file does not).
    """

    mass: float = 5.0
    wheel_radius: float = 0.15
    half_track: float = 0.05
    inertia: float = 26.0
    tau_max: float = 1.0
    radius: float = 0.16
    wheel_speed_max: float | None = None
    motor_no_load_speed: float | None = None
    footprint: tuple | None = None

    def __post_init__(self) -> None:
        _require_in_range("robot", **{f.name: getattr(self, f.name) for f in fields(self) if f.name != "footprint"})
        if self.footprint is not None:
            V = check_footprint(self.footprint)
            object.__setattr__(self, "footprint", tuple((float(x), float(y)) for x, y in V))
            rho = footprint_radius(V)
            if self.radius < rho * (1.0 - 1e-12):
                raise ValueError(f"robot.radius: with a footprint, at least its circumscribed radius {rho:.6g} m "
                                 f"(the disc that bounds it in every heading) (got {self.radius!r})")

    @property
    def footprint_radius(self) -> float:
        """The footprint's circumscribed radius about the origin, m (``radius`` without a footprint)."""
        return self.radius if self.footprint is None else footprint_radius(self.footprint)

    @property
    def k_linear(self) -> float:
        """m r / 2: torque per unit linear acceleration, N*m/(m/s^2) (eq. 20)."""
        return self.mass * self.wheel_radius / 2.0

    @property
    def k_angular(self) -> float:
        """r I / (2 b): torque per unit angular acceleration, N*m/(rad/s^2) (eq. 20)."""
        return self.wheel_radius * self.inertia / (2.0 * self.half_track)


@dataclass(frozen=True)
class Limits:
    """Kinematic limits of the robot's centre point (SI).

    Parameters
    ----------
    v_max : float
        Largest speed |p'| in m/s.
    a_max : float
        Largest acceleration norm |p''| in m/s^2.
    j_max : float
        Largest jerk norm |p'''| in m/s^3.
    omega_max : float or None
        Largest turn rate |omega| in rad/s; None (the default): no such limit, no constraint.
    """

    v_max: float
    a_max: float
    j_max: float
    omega_max: float | None = None

    def __post_init__(self) -> None:
        _require_in_range("limits", v_max=self.v_max, a_max=self.a_max, j_max=self.j_max, omega_max=self.omega_max)


def wheel_torques(robot: RobotParams, vdot: np.ndarray, omegadot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Right and left wheel torques from eq. (19)-(20).

    ``tau_r = (m r / 2) vdot + (r I / (2 b)) omegadot`` and
    ``tau_l = (m r / 2) vdot - (r I / (2 b)) omegadot``.

    Parameters
    ----------
    vdot, omegadot : ndarray
        Linear (m/s^2) and angular (rad/s^2) accelerations, any broadcastable shape.

    Returns
    -------
    tau_r, tau_l : ndarray
        Torques in N*m, same shape as the broadcast inputs.
    """
    lin = robot.k_linear * vdot
    ang = robot.k_angular * omegadot
    return lin + ang, lin - ang


@dataclass(frozen=True)
class PathKinematics:
    """Kinematic quantities of the robot moving along a path; every field has shape ``(..., n)``."""

    theta: np.ndarray  # heading, rad (from the path tangent, defined at rest too)
    v: np.ndarray  # speed, m/s
    omega: np.ndarray  # angular velocity, rad/s
    vdot: np.ndarray  # linear acceleration, m/s^2
    omegadot: np.ndarray  # angular acceleration, rad/s^2
    acc: np.ndarray  # |p''|, m/s^2
    jerk: np.ndarray  # |p'''|, m/s^3


def path_kinematics(d1: np.ndarray, d2: np.ndarray, d3: np.ndarray,
                    s1: np.ndarray, s2: np.ndarray, s3: np.ndarray,
                    q_floor: float = 1e-18) -> PathKinematics:
    """Kinematics of a robot following a geometric path P(u) with time law u(t).

    The position is p(t) = P(u(t)).  Instead of eq. (8)-(11), which divide by the speed and are
    singular at rest, the heading and its derivatives are taken from the path tangent P'(u), which
    is non-zero at rest: theta = atan2(P'_y, P'_x), dtheta/du = kappa_u = (P' x P'') / |P'|^2, so
    omega = kappa_u u' and omegadot = kappa_u' u'^2 + kappa_u u''.  Likewise with s' = |P'|,
    v = s' u' and vdot = s'' u'^2 + s' u'' where s'' = P'.P'' / |P'|.  These equal eq. (7)-(11)
    wherever v > 0 (eq. (11) as printed has a typo; this is the exact derivative of eq. (10)).
    The expressions are ``physics.kinematics``, ``acceleration`` and ``jerk``, which the refinement
    NLP's rows are built from too.

    Parameters
    ----------
    d1, d2, d3 : ndarray, shape (..., n, 2)
        First, second and third derivatives of the path with respect to the parameter u (m).
    s1, s2, s3 : ndarray, shape (..., n)
        u'(t), u''(t), u'''(t) of the time law (1/s, 1/s^2, 1/s^3).
    q_floor : float
        Floor on |P'|^2 in m^2, so a degenerate path (a cusp from coincident control points) gives
        large finite values, never NaN or inf.
    """
    s1e, s2e, s3e = s1[..., None], s2[..., None], s3[..., None]
    k = kinematics(NUMPY, d1[..., 0], d1[..., 1], d2[..., 0], d2[..., 1], d3[..., 0], d3[..., 1], s1, s2, q_floor)
    acc_vec, jerk_vec = acceleration(d1, d2, s1e, s2e), jerk(d1, d2, d3, s1e, s2e, s3e)
    return PathKinematics(theta=k.theta, v=k.v, omega=k.omega, vdot=k.vdot, omegadot=k.omegadot,
                          acc=np.hypot(acc_vec[..., 0], acc_vec[..., 1]),
                          jerk=np.hypot(jerk_vec[..., 0], jerk_vec[..., 1]))
