"""Decision vector -> sampled trajectory, objectives and constraints, for a whole population.

This module joins the two floors below it: the path physics of ``wmr_pymoo.model`` and the
obstacles and clearance of ``wmr_pymoo.world`` (the ``trajectory`` room sits above both, so that
model and world never import each other).

Decision vector (length 2 (S + 1) + S for S segments, S + 3 control points):

    x = [x_1, y_1, ..., x_{S+1}, y_{S+1}, h_1, ..., h_S]

the coordinates (m) of the free control points V_1 ... V_{S+1} (V_0 is the start and V_{S+2} the
goal at the arrival time T, both fixed) followed by the durations (s) of the S segments.

With a start heading (``scene.start_heading``, rad) V_1 is not free: it lies on the heading ray,
V_1 = V_0 + d_1 (cos theta_0, sin theta_0), and the decision vector holds the distance d_1 > 0 in
place of (x_1, y_1); with a goal heading V_{S+1} = V_{S+2} - d_2 (cos theta_T, sin theta_T) and d_2
replaces (x_{S+1}, y_{S+1}).  The path's tangent at u = 0 is (w_1 / w_0) S (V_1 - V_0) for a clamped
NURBS, so the trajectory leaves (and arrives) with the heading exactly, by construction.

With a straight stretch at an end (``scene.start_departure``, ``scene.goal_approach``, m) the three
free control points of that end span lie on the heading ray, their distances from the end three
variables (sorted and spread by d_min when decoded): the span is straight along the heading, and
the constraint ``approach`` / ``departure`` asks it to be at least the stretch's length.
See docs/formulation.md for the equations.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wmr_pymoo.model.nurbs import NurbsCurveFamily, span_power_matrices
from wmr_pymoo.model.ops import NUMPY
from wmr_pymoo.model.physics import (acceleration, jerk, motor_lines, rational, speed, travel, wheel_speeds,
                                     workspace_distance)
from wmr_pymoo.model.robot import PathKinematics, path_kinematics, wheel_torques
from wmr_pymoo.model.timelaw import PiecewiseLaw, TimeLawSamples, paper_law_coefficients, time_law
from wmr_pymoo.trajectory.samples import TrajectorySamples
from wmr_pymoo.validation import plain, require_int
from wmr_pymoo.world.field_clearance import clearance_model
from wmr_pymoo.world.scene import DOCKING_POINTS, DOCKING_TOLERANCE, Scene

CONSTRAINT_NAMES_KINEMATIC = ("speed", "acceleration", "jerk", "torque")

#: The optional limits, in this order after the four above, each present only when the scene gives
#: its key (``optional_limits``): the wheels' angular speed (``robot.wheel_speed_max``), the turn rate
#: (``limits.omega_max``) and the DC motor's torque-speed line (``robot.motor_no_load_speed``).
CONSTRAINT_NAMES_OPTIONAL = ("wheel_speed", "turn_rate", "motor")

#: Per limit: the kinematic limit of its kind, whose margin its NLP rows share (the wheel speeds and
#: the turn rate are velocities, as the speed; the motor line bounds the torque:
#: ``refine.nlp.OPTIONAL_MARGIN``), and the power ``p`` with which its ratio to its bound scales when
#: every segment duration is multiplied by ``c``, ``ratio * c**-p`` (``operators.time_scaling``; the
#: motor line mixes ``c**-2`` and ``c**-1``: 1, its slower part).  One table, so that a new limit is
#: declared in one place.
LIMIT_KIND = {"speed": ("speed", 1.0), "acceleration": ("acceleration", 2.0), "jerk": ("jerk", 3.0),
              "torque": ("torque", 2.0), "wheel_speed": ("speed", 1.0), "turn_rate": ("speed", 1.0),
              "motor": ("torque", 1.0)}


def optional_limits(robot, limits) -> tuple:
    """The names (``CONSTRAINT_NAMES_OPTIONAL`` order) of the optional limits a robot and its limits
    give; a key absent (None) gives no constraint at all."""
    given = {"wheel_speed": robot.wheel_speed_max, "turn_rate": limits.omega_max, "motor": robot.motor_no_load_speed}
    return tuple(name for name in CONSTRAINT_NAMES_OPTIONAL if given[name] is not None)


def optional_ratios(robot, limits, names, v, omega, tau_r, tau_l) -> list:
    """Per optional limit in ``names``, its ratio to the limit at every sample (<= 1: within), arrays
    of the inputs' shape: max(|omega_r|, |omega_l|) / wheel_speed_max, |omega| / omega_max and
    max over the wheels of |tau| / tau_max + |omega_w| / omega_nl (``physics.motor_lines``)."""
    out = []
    if "wheel_speed" in names or "motor" in names:
        w_r, w_l = wheel_speeds(v, omega, robot.half_track, robot.wheel_radius)
    if "wheel_speed" in names:
        out.append(np.maximum(np.abs(w_r), np.abs(w_l)) / robot.wheel_speed_max)
    if "turn_rate" in names:
        out.append(np.abs(omega) / limits.omega_max)
    if "motor" in names:
        lines = [np.abs(line) for tau, w in ((tau_r, w_r), (tau_l, w_l))
                 for line in motor_lines(tau, w, robot.tau_max, robot.motor_no_load_speed)]
        out.append(np.maximum(np.maximum(lines[0], lines[1]), np.maximum(lines[2], lines[3])))
    return out

#: The speed, acceleration, jerk and torque limits (and the optional wheel-speed, turn-rate and motor
#: limits) are enforced at the samples with this relative margin, so that they also hold between the
#: samples (a smooth profile overshoots its sampled
#: maximum by about (pi / (m - 1))^2 / 8 of its amplitude: 0.2 % at 25 samples per segment).
LIMIT_MARGIN = 0.01

#: Clearance constraints saturate at -CLEARANCE_FLOOR: a trajectory that keeps more than its required
#: clearance plus CLEARANCE_FLOOR robot radii from an obstacle gets G = -CLEARANCE_FLOOR for it, and
#: that pair is never queried.  Feasibility and pymoo's constraint violation (which sums only the
#: positive G) are unchanged; what is saved is the work on far obstacles (docs/formulation.md).
CLEARANCE_FLOOR = 1.0

#: The search's margins take the top-speed cap of the between-samples travel (``physics.travel_excess``)
#: from a_max dt / 4 = 4 v_max on, fully from 8 v_max: the sample intervals of the shipped applications
#: and most of the arena's maps' (r <= 3 there: TurtleBot3, 100-200 s trajectories at 100 samples) keep
#: the acceleration bound to the bit, since even a blend there changed which queries were feasible
#: (arena_1 q005 of ``bench_queries.py``: none against main's 69.2 s); the warehouse's top intervals
#: (r 17-23) and a search's slowest members are capped.
SEARCH_RAMP = (4.0, 8.0)

#: Layouts of the clearance constraints (see ``TrajectoryModel``).
CLEARANCE_LAYOUTS = ("auto", "per_obstacle", "worst")

#: ``clearance="auto"`` gives one constraint per obstacle up to this many obstacles, one beyond.
AUTO_PER_OBSTACLE_MAX = 32

#: How a trajectory is shown collision-free between its samples (see ``TrajectoryModel``).
BETWEEN_SAMPLES = ("adaptive", "margin")

#: ``between_samples="adaptive"``: an interval whose sample clearance is below its margin is split
#: into ADAPTIVE_FACTOR sub-intervals (the path re-evaluated at the inserted times), up to
#: ADAPTIVE_LEVELS times (the margin there ADAPTIVE_FACTOR^ADAPTIVE_LEVELS = 16 times smaller).
ADAPTIVE_FACTOR = 4
ADAPTIVE_LEVELS = 2

def docking_length(scene, which: str) -> float | None:
    """The straight stretch's length (m) at ``which`` end ("start", "goal"), or None: also for a
    duck-typed scene without ``docking`` (one that predates straight stretches)."""
    docking = getattr(scene, "docking", None)
    return None if docking is None else docking(which)


#: Names of the straight stretches' constraints (``docking_G``), by end.
DOCKING_NAMES = {"start": "departure", "goal": "approach"}

#: Smallest distance of a heading control point from its end point, in robot radii: d > 0 keeps the
#: path's end tangent non-zero (at d = 0 the tangent vanishes and the heading would be set by V_2).
HEADING_MIN_DISTANCE = 0.01



def turn_bounds(robot, limits) -> tuple:
    """(rho, alpha_max, omega_cap) of an oriented footprint's between-samples margin: its circumscribed
    radius (m), the largest angular acceleration the wheel torques allow, tau_max / k_angular (rad/s^2;
    eq. 20 with |tau_r|, |tau_l| <= tau_max), and the largest turn rate any limit gives (rad/s):
    ``limits.omega_max`` and r wheel_speed_max / b (|omega| = r |omega_r - omega_l| / (2 b)), inf if
    neither is given.  See ``TrajectoryModel.clearance_margin``."""
    caps = [np.inf]
    if limits.omega_max is not None:
        caps.append(float(limits.omega_max))
    if robot.wheel_speed_max is not None:
        caps.append(robot.wheel_radius * robot.wheel_speed_max / robot.half_track)
    return robot.footprint_radius, robot.tau_max / robot.k_angular, min(caps)


def simpson_weights(m: int) -> np.ndarray:
    """Composite Simpson weights on m (odd) equally spaced points of [0, 1], shape (m,)."""
    if m < 3 or m % 2 == 0:
        raise ValueError(f"Simpson's rule needs an odd number >= 3 of points, got {m}")
    w = np.ones(m)
    w[1:-1:2], w[2:-1:2] = 4.0, 2.0
    return w / (3.0 * (m - 1))


@dataclass(frozen=True, eq=False)
class BatchSamples:
    """A population's trajectories at m samples per segment; arrays have shape (n_pop, S, m[, 2])."""

    h: np.ndarray  # (n_pop, S) segment durations, s
    t: np.ndarray
    pos: np.ndarray
    kin: PathKinematics
    tau_r: np.ndarray
    tau_l: np.ndarray
    ctrl: np.ndarray | None = None  # (n_pop, n_ctrl, 2) control points, m
    law: PiecewiseLaw | None = None  # the time law of ``sample_law`` (None: the paper's law of h)


@dataclass(frozen=True, eq=False)
class Evaluation:
    """Objectives F (n_pop, 2) = [T (s), effort] and constraints G (n_pop, n_constr), G <= 0 feasible."""

    F: np.ndarray
    G: np.ndarray


class TrajectoryModel:
    """The trajectory planning model of one scene: decoding, sampling, objectives, constraints.

    Parameters
    ----------
    scene : Scene
    n_samples : int
        Samples per trajectory; rounded to an odd number m >= 5 per segment (Simpson's rule).
    limit_margin : float
        Relative margin by which the sampled speed, acceleration, jerk and torque must stay below
        their limits (default ``LIMIT_MARGIN``); 0 checks the limits themselves (verification).
    clearance : {"auto", "per_obstacle", "worst"}
        Layout of the clearance constraints: one per obstacle, or one for the worst obstacle;
        "auto" (default) takes one per obstacle for scenes of at most ``AUTO_PER_OBSTACLE_MAX``
        obstacles and the worst beyond.
    clearance_floor : float or None
        Lower bound of the clearance constraints, in robot radii (default ``CLEARANCE_FLOOR``);
        None: no bound (every trajectory-obstacle pair is queried, the cost grows with the obstacles).
    spans : tuple (n_spans, weights) or None
        The NURBS of the trajectories (default: the scene's ``segments`` and ``weights``, the
        decision vector's).  The refinement stage evaluates its paths, which have more spans, with
        ``evaluate_law``; the decision-vector methods keep the scene's layout.
    between_samples : {"adaptive", "margin"} or None
        How the clearance is guaranteed between samples (default: the scene's
        ``between_samples``).  ``"margin"``: every sample keeps the distance the robot can cover
        in half a sample interval (``clearance_margin``); ``"adaptive"``: where that margin decides
        (a sample interval clear at its ends but by less than its margin), the interval is split
        and the path re-evaluated at the inserted times, so the margin shrinks where it matters
        (``ADAPTIVE_FACTOR``, ``ADAPTIVE_LEVELS``).  Both guarantee a collision-free trajectory in
        continuous time when G <= 0 (docs/formulation.md); "adaptive" does not close a passage
        whose spare clearance is below the coarse margin.
    """

    def __init__(self, scene: Scene, n_samples: int = 100, limit_margin: float = LIMIT_MARGIN,
                 clearance_floor: float | None = CLEARANCE_FLOOR, clearance: str = "auto", spans=None,
                 between_samples: str | None = None, exact_geometry: bool = False, map_fields: bool | None = None):
        if not (isinstance(limit_margin, (int, float)) and 0.0 <= limit_margin < 1.0):
            raise ValueError(f"limit_margin must be in [0, 1), got {plain(limit_margin)}")
        self.limit_margin = float(limit_margin)
        if clearance_floor is not None and not (isinstance(clearance_floor, (int, float))
                                                and np.isfinite(clearance_floor) and clearance_floor >= 0):
            raise ValueError(f"clearance_floor must be a finite number >= 0 or None, got {plain(clearance_floor)}")
        self.clearance_floor = None if clearance_floor is None else float(clearance_floor)
        if clearance not in CLEARANCE_LAYOUTS:
            raise ValueError(f"clearance must be one of {', '.join(CLEARANCE_LAYOUTS)}, got {plain(clearance)}")
        # a map's cells enter as its distance field, one obstacle (``world.field_clearance``; the exact
        # cells with ``exact_geometry``, the dense checks'); other obstacles as before
        self.footprint = getattr(scene.robot, "footprint", None)
        if self.footprint is not None:  # an oriented footprint: a map as its exact pieces (the field is a disc's)
            map_fields = False
        self.clearance = clearance_model(scene, scene.robot.radius, exact=exact_geometry, use_fields=map_fields,
                                         footprint=self.footprint)
        self.exact_geometry, self.map_fields = bool(exact_geometry), map_fields
        if clearance == "auto":
            clearance = "per_obstacle" if self.clearance.n_obstacles <= AUTO_PER_OBSTACLE_MAX else "worst"
        self.clearance_layout = clearance
        if between_samples is None:
            between_samples = getattr(scene, "between_samples", "margin")
        if between_samples not in BETWEEN_SAMPLES:
            raise ValueError(f"between_samples must be one of {', '.join(BETWEEN_SAMPLES)}, got {plain(between_samples)}")
        self.between_samples = between_samples
        require_int("n_samples", n_samples, 5)
        self.scene = scene
        #: whether the workspace's edge is a wall: the ``workspace`` constraint (``workspace_G``)
        self.walls = bool(getattr(scene, "walls", False))
        self.optional_limits = optional_limits(scene.robot, scene.limits)
        #: the decision vector's layout (``spans`` None): its straight stretches are end spans (below)
        self.decision_layout = spans is None
        n_spans, weights = (scene.segments, scene.weights) if spans is None else spans
        self.curve = NurbsCurveFamily(int(n_spans), tuple(float(w) for w in weights))
        m = max(5, int(round(n_samples / self.curve.n_spans)))
        self.m = m if m % 2 == 1 else m + 1
        self.x = np.linspace(0.0, 1.0, self.m)
        self.quad = simpson_weights(self.m)
        self._power = None  # power form of the NURBS, for the adaptive subdivision
        robot = scene.robot
        self._turn = None if self.footprint is None else turn_bounds(robot, scene.limits)
        self.n_free = scene.segments + 1
        x0, x1, y0, y1 = scene.workspace
        lo, hi = scene.duration_bounds
        S = scene.segments
        xl, xu = np.tile([x0, y0], self.n_free), np.tile([x1, y1], self.n_free)
        # the heading control points: (index among the free points, end point, unit ray direction);
        # a straight stretch (docking): (indices among the free points, nearest the end first, direction)
        self.rays, self.docks = {}, {}
        d_min = HEADING_MIN_DISTANCE * scene.robot.radius
        for which, i in (("start", 0), ("goal", self.n_free - 1)):
            heading = getattr(scene, f"{which}_heading", None)
            if heading is None:
                continue
            e, d_max = scene.heading_ray(which)
            if d_max <= d_min:
                raise ValueError(f"{which}_heading = {plain(heading)} rad: the heading ray from the {which} leaves the "
                                 f"workspace at once (no room for the control point that fixes the heading)")
            length = docking_length(scene, which)
            if length is None:
                self.rays[which] = (i, e)
                xl[2 * i], xu[2 * i], xl[2 * i + 1], xu[2 * i + 1] = d_min, d_max, np.nan, np.nan
                continue
            step = 1 if which == "start" else -1
            idx = tuple(i + step * j for j in range(DOCKING_POINTS))
            if d_max - (DOCKING_POINTS - 1) * d_min <= d_min:
                raise ValueError(f"{which}: the heading ray leaves the workspace at once (no room for the straight "
                                 f"stretch's control points)")
            self.docks[which] = (idx, e, float(length))
            for k in idx:
                xl[2 * k], xu[2 * k] = d_min, d_max - (DOCKING_POINTS - 1) * d_min
                xl[2 * k + 1], xu[2 * k + 1] = np.nan, np.nan
        taken = [k for idx, _, _ in self.docks.values() for k in idx] + [i for i, _ in self.rays.values()]
        if len(taken) != len(set(taken)) or len(taken) >= self.n_free:
            raise ValueError(f"{S} segments leave no free control point beside the straight stretches and headings "
                             f"(give more segments)")
        self._d_min = d_min
        keep = ~np.isnan(xl)
        self.n_coord = int(keep.sum())
        self.xl = np.concatenate([xl[keep], np.full(S, lo)])
        self.xu = np.concatenate([xu[keep], np.full(S, hi)])

    @property
    def n_var(self) -> int:
        return self.n_coord + self.scene.segments

    def _coordinate_slots(self):
        """Per free control point: ("xy", column), ("ray", column, end, direction) or ("dock", column,
        end, direction, rank) (rank: its place from the end along a straight stretch's ray), in order."""
        slots, col = [], 0
        for i in range(self.n_free):
            ray = [(w, e) for w, (j, e) in self.rays.items() if j == i]
            dock = [(w, e, idx.index(i)) for w, (idx, e, _) in self.docks.items() if i in idx]
            if ray:
                slots.append(("ray", col, ray[0][0], ray[0][1]))
                col += 1
            elif dock:
                slots.append(("dock", col) + dock[0])
                col += 1
            else:
                slots.append(("xy", col))
                col += 2
        return slots

    def _dock_columns(self, which: str) -> list:
        """Decision-vector columns of a straight stretch's control points, nearest the end first."""
        idx = self.docks[which][0]
        slots = self._coordinate_slots()
        return [slots[i][1] for i in idx]

    def encode(self, ctrl: np.ndarray, h: np.ndarray) -> np.ndarray:
        """Decision vectors (n_pop, n_var) of control points (n_pop, S + 3, 2) and durations (n_pop, S).

        The inverse of ``decode`` for paths that satisfy the headings; otherwise a heading control
        point is replaced by its projection on the heading ray (clipped to the bounds), and so are a
        straight stretch's (``decode`` puts them in order along the ray).
        """
        ctrl, h = np.asarray(ctrl, dtype=float), np.atleast_2d(np.asarray(h, dtype=float))
        X = np.empty((ctrl.shape[0], self.n_var))
        goal = self.scene.goal_at(h.sum(axis=1))
        for i, slot in enumerate(self._coordinate_slots()):
            V = ctrl[:, i + 1]
            if slot[0] == "xy":
                X[:, slot[1]:slot[1] + 2] = V
            else:
                end = self.scene.start if slot[2] == "start" else goal
                shift = slot[4] * self._d_min if slot[0] == "dock" else 0.0  # decode adds rank * d_min
                X[:, slot[1]] = np.clip(np.sum((V - end) * slot[3], axis=-1) - shift, self.xl[slot[1]],
                                        self.xu[slot[1]])
        X[:, self.n_coord:] = h
        return X

    @property
    def n_kinematic(self) -> int:
        """The number of limits before the clearances: the four, then the optional ones given."""
        return len(CONSTRAINT_NAMES_KINEMATIC) + len(self.optional_limits)

    @property
    def clearance_columns(self) -> slice:
        """The columns of G that are the clearances: after the limits (``n_kinematic``), before the
        straight stretches' constraints and ``heading_jump``."""
        return slice(self.n_kinematic, len(self._clearance_names()))

    @property
    def workspace_column(self) -> int | None:
        """The column of G that is the ``workspace`` constraint (the footprint inside the workspace
        box): right after the clearances, where the scene's edge is a wall; None where it is open."""
        return len(self._clearance_names()) if self.walls else None

    @property
    def constraint_names(self) -> tuple:
        """Names of the constraints: the kinematic limits, the clearances, ``workspace`` (where the
        workspace's edge is a wall), the straight stretches, ``heading_jump``."""
        ends = self.docking_ends
        return self._clearance_names() + (("workspace",) if self.walls else ()) + tuple(
            DOCKING_NAMES[w] for w in ends) + (("heading_jump",) if self._checks_jumps else ())

    @property
    def _checks_jumps(self) -> bool:
        """Whether the model has the ``heading_jump`` constraint: with a straight stretch, on layouts
        other than the decision vector's (refined paths, the dense check).  The search's free points
        have both coordinates, so a cusp on a line has probability 0 there, and its coarse samples'
        trapezoidal error reached the tolerance on smooth members (U-turn scene, pop 40, 30
        generations: the largest value -0.01 in the population, -7.05 on the dense check)."""
        return bool(self.docking_ends) and not self.decision_layout

    def _clearance_names(self) -> tuple:
        limits = CONSTRAINT_NAMES_KINEMATIC + self.optional_limits
        if not self.clearance.n_obstacles:
            return limits
        if self.clearance_layout == "worst":
            return limits + ("clearance",)
        return limits + tuple(f"clearance:{o.name}" for o in self.clearance.obstacles)

    @property
    def docking_ends(self) -> tuple:
        """The ends ("start", "goal") with a straight stretch, in the order of their constraints."""
        return tuple(w for w in ("start", "goal") if docking_length(self.scene, w) is not None)

    def decode(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Control points (n_pop, S + 3, 2) in m and durations (n_pop, S) in s."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if X.shape[1] != self.n_var:
            raise ValueError(f"decision vectors must have {self.n_var} variables, got {X.shape[1]}")
        n = X.shape[0]
        h = X[:, self.n_coord:]
        ctrl = np.empty((n, self.curve.n_ctrl, 2))
        ctrl[:, 0] = self.scene.start
        ctrl[:, -1] = self.scene.goal_at(h.sum(axis=1))
        if not self.rays and not self.docks:
            ctrl[:, 1:-1] = X[:, :2 * self.n_free].reshape(n, self.n_free, 2)
            return ctrl, h
        for i, slot in enumerate(self._coordinate_slots()):
            if slot[0] == "xy":
                ctrl[:, i + 1] = X[:, slot[1]:slot[1] + 2]
            elif slot[0] == "ray":
                end = ctrl[:, 0] if slot[2] == "start" else ctrl[:, -1]
                ctrl[:, i + 1] = end + X[:, slot[1], None] * slot[3]
        for which, (idx, e, _) in self.docks.items():
            # sorted and spread by d_min: strictly increasing distances from the end, so the end span
            # runs along the ray without stopping (docs/formulation.md)
            d = np.sort(X[:, self._dock_columns(which)], axis=1) + np.arange(len(idx)) * self._d_min
            end = ctrl[:, 0] if which == "start" else ctrl[:, -1]
            for j, k in enumerate(idx):
                ctrl[:, k + 1] = end + d[:, j, None] * e
        return ctrl, h

    def _kinematics(self, ctrl, law: TimeLawSamples) -> tuple:
        """Positions, kinematics and torques of control points (n_pop, n_ctrl, 2) under sampled laws."""
        C = self.curve.evaluate(ctrl, law.xi, order=3)
        kin = path_kinematics(C[1], C[2], C[3], law.s1, law.s2, law.s3)
        tau_r, tau_l = wheel_torques(self.scene.robot, kin.vdot, kin.omegadot)
        return C[0], kin, tau_r, tau_l

    def sample(self, X: np.ndarray) -> BatchSamples:
        """Sample the population's trajectories at the model's fixed local times."""
        ctrl, h = self.decode(X)
        law = time_law(h, self.x)
        pos, kin, tau_r, tau_l = self._kinematics(ctrl, law)
        return BatchSamples(h=h, t=law.t, pos=pos, kin=kin, tau_r=tau_r, tau_l=tau_l, ctrl=ctrl)

    def sample_law(self, ctrl: np.ndarray, law: PiecewiseLaw) -> BatchSamples:
        """One trajectory (control points (n_ctrl, 2), a ``PiecewiseLaw`` on the model's spans) at
        the model's m local times of every span, as a population of one."""
        if law.n_spans != self.curve.n_spans:
            raise ValueError(f"time law has {law.n_spans} spans, the path {self.curve.n_spans}")
        samples = law.local(self.x)
        ctrl = np.asarray(ctrl, dtype=float)[None]
        pos, kin, tau_r, tau_l = self._kinematics(ctrl, samples)
        return BatchSamples(h=law.h[None], t=samples.t, pos=pos, kin=kin, tau_r=tau_r, tau_l=tau_l, ctrl=ctrl,
                            law=law)

    def evaluate_law(self, ctrl: np.ndarray, law: PiecewiseLaw) -> Evaluation:
        """Objectives and graded constraints of one (control points, time law) trajectory."""
        return self.evaluate_batch(self.sample_law(ctrl, law))

    def turn_margin(self, dt, omega_near):
        """The oriented footprint's share of the between-samples margin, m (0 for the disc).

        A footprint point at c (|c| <= rho) sits at p + R(theta) c; over tau <= dt/2 from a sample it
        moves at most |p(t + tau) - p(t)| + |c| |theta(t + tau) - theta(t)| (|R(a) c - R(b) c| =
        2 |c| sin(|a - b| / 2) <= |c| |a - b|).  The first term is the centre's margin; the heading
        changes by at most int |omega| <= min(omega_near tau + alpha_max tau^2 / 2, omega_cap tau),
        omega_near the larger |omega| at the interval's ends (``turn_bounds``).  So the margin grows
        by rho min(omega_near dt / 2 + alpha_max dt^2 / 8, omega_cap dt / 2): a corner moves at up to
        |v| + rho |omega|."""
        if self._turn is None:
            return 0.0
        rho, alpha, cap = self._turn
        return rho * np.minimum(0.5 * dt * omega_near + alpha * dt * dt / 8.0, 0.5 * dt * cap)

    def travel(self, dt, v_near, v_other=None):
        """The margins' bound (m) on the robot's travel within dt/2 of a sample of an interval dt long
        whose larger end speed is v_near, (dt/2) v_near + a_max dt^2 / 8 less its top-speed cap on long
        intervals (``physics.travel``, from ``SEARCH_RAMP``); ``v_other``'s dt/2 added (m/s)."""
        lim = self.scene.limits
        return travel(NUMPY, dt, v_near, lim.a_max, lim.v_max, SEARCH_RAMP, v_other=v_other)

    def clearance_margin(self, h: np.ndarray, v: np.ndarray, omega=None) -> tuple[np.ndarray, np.ndarray]:
        """Clearance each sample must keep so that the trajectory is collision-free between samples.

        Between two samples dt apart, any instant is within dt/2 of one of them; over dt/2 the robot
        moves at most (dt/2) max(v_j, v_j+1) + a_max dt^2 / 8, and on long intervals at most
        (dt/2) v_max (``travel``), and the obstacle |v_obs| dt/2.  Sample j must keep
        ``base_j + rate_j |v_obs|`` from an obstacle moving at |v_obs|, the larger of its two
        intervals (the samples of a segment share dt).  An oriented footprint adds ``turn_margin``
        (its corners move at up to |v| + rho |omega|).

        Parameters
        ----------
        h : ndarray, shape (n_pop, S)
        v : ndarray, shape (n_pop, S, m)
        omega : ndarray, shape (n_pop, S, m), optional
            The angular velocities, rad/s (required with an oriented footprint).

        Returns
        -------
        base : ndarray, shape (n_pop, S, m), m
        rate : ndarray, shape (n_pop, S, m), s (dt / 2)
        """
        dt = (h / (self.m - 1))[..., None]  # (n_pop, S, 1)
        vmax = np.maximum(v[..., :-1], v[..., 1:])  # (n_pop, S, m-1)
        interval = self.travel(dt, vmax)
        if self._turn is not None:
            w = np.abs(omega)
            interval = interval + self.turn_margin(dt, np.maximum(w[..., :-1], w[..., 1:]))
        base = np.empty(v.shape)
        base[..., :-1] = interval
        base[..., -1] = interval[..., -1]
        base[..., 1:-1] = np.maximum(interval[..., :-1], interval[..., 1:])
        return base, np.broadcast_to(0.5 * dt, v.shape)

    def evaluate(self, X: np.ndarray) -> Evaluation:
        """Objectives and graded constraints of a population, shape (n_pop, n_var) -> Evaluation."""
        return self.evaluate_batch(self.sample(X))

    def evaluate_batch(self, b: BatchSamples) -> Evaluation:
        """Objectives and graded constraints of sampled trajectories."""
        robot, lim = self.scene.robot, self.scene.limits
        T = b.h.sum(axis=1)
        integrand = (b.tau_r / robot.tau_max) ** 2 + (b.tau_l / robot.tau_max) ** 2
        effort = np.sum(b.h * (integrand @ self.quad), axis=1)
        n = b.h.shape[0]
        k = b.kin
        tau = np.maximum(np.abs(b.tau_r), np.abs(b.tau_l))
        columns = [k.v.reshape(n, -1).max(axis=1) / lim.v_max,
                   k.acc.reshape(n, -1).max(axis=1) / lim.a_max,
                   k.jerk.reshape(n, -1).max(axis=1) / lim.j_max,
                   tau.reshape(n, -1).max(axis=1) / robot.tau_max]
        if self.optional_limits:  # absent keys: no column, the four above unchanged to the bit
            columns += [r.reshape(n, -1).max(axis=1) for r in optional_ratios(
                robot, lim, self.optional_limits, k.v, k.omega, b.tau_r, b.tau_l)]
        ratios = np.column_stack(columns)
        # log of the worst ratio to the limit: <= 0 iff within the limit, graded, and of comparable
        # magnitude for all four even when a wild trajectory exceeds a limit 10^4 times
        G = list(np.log(np.maximum(ratios * (1.0 + self.limit_margin), 1e-300)).T)
        if self.clearance.n_obstacles:
            G.extend(self.clearance_G(b).T)
        if self.walls:
            G.append(self.workspace_G(b))
        for which in self.docking_ends:
            G.append(self.docking_G(b, which))
        if self._checks_jumps:
            G.append(self.heading_jump_G(b))
        return Evaluation(F=np.column_stack([T, effort]), G=np.column_stack(G))

    def docking_G(self, b: BatchSamples, which: str) -> np.ndarray:
        """The straight stretch's constraint at ``which`` end, shape (n_pop,).

        On the decision vector's layout (the search) the end span lies on the heading ray by
        construction, so the stretch holds exactly when that span is at least L long: ln(L / its
        length), graded.  On any other layout (refined paths, the dense check) the requirement
        itself, from the samples: ln((1 + margin) e / DOCKING_TOLERANCE), e the largest heading error
        (rad) at the samples within L of that end (arc length along the samples' chords, never more
        than the path's, so no sample of the stretch is left out) and at the first sample beyond.
        """
        L = self.scene.docking(which)
        if self.decision_layout and b.ctrl is not None and which in self.docks:
            return np.log(L / np.maximum(self.end_span_length(b.ctrl, which), 1e-300))
        n = b.h.shape[0]
        pos, theta = b.pos.reshape(n, -1, 2), b.kin.theta.reshape(n, -1)
        arc = np.concatenate([np.zeros((n, 1)), np.cumsum(np.linalg.norm(np.diff(pos, axis=1), axis=-1), axis=1)],
                             axis=1)
        if which == "start":
            inside = np.concatenate([np.ones((n, 1), bool), arc[:, :-1] <= L], axis=1)
        else:
            rest = arc[:, -1:] - arc
            inside = np.concatenate([rest[:, 1:] <= L, np.ones((n, 1), bool)], axis=1)
        heading = getattr(self.scene, f"{which}_heading")
        error = np.abs(np.angle(np.exp(1j * (theta - heading))))
        worst = np.max(np.where(inside, error, 0.0), axis=1)
        return np.log(np.maximum(worst * (1.0 + self.limit_margin) / DOCKING_TOLERANCE, 1e-300))

    def heading_jump_G(self, b: BatchSamples) -> np.ndarray:
        """Whether the heading (the path's tangent) turns only as the angular velocity says, shape
        (n_pop,): ln((1 + margin) j / DOCKING_TOLERANCE), j the largest difference between a sample
        interval's heading change (wrapped) and its trapezoidal integral of omega.

        A path that runs along a line and back on it (a cusp on a straight line, which the docking
        rays invite) has P' x P'' = 0, so omega = 0 throughout, yet its tangent turns by pi at the
        cusp: the robot would have to drive backwards, or turn on the spot in no time.  Smooth paths
        give j = O(dt^3 max |omega''|), far below the tolerance."""
        n = b.h.shape[0]
        theta, omega, t = b.kin.theta.reshape(n, -1), b.kin.omega.reshape(n, -1), b.t.reshape(n, -1)
        turn = np.angle(np.exp(1j * np.diff(theta, axis=1)))
        integral = 0.5 * (omega[:, 1:] + omega[:, :-1]) * np.diff(t, axis=1)
        worst = np.max(np.abs(turn - integral), axis=1)
        return np.log(np.maximum(worst * (1.0 + self.limit_margin) / DOCKING_TOLERANCE, 1e-300))

    def end_span_length(self, ctrl: np.ndarray, which: str) -> np.ndarray:
        """Length (m) along the heading ray of the first ("start") or last ("goal") span of paths whose
        control points (n_pop, n_ctrl, 2) lie on it there: the distance from the end of the span's
        other end P(1) (P(S - 1)), a fixed combination of the control points (its basis values)."""
        M = span_power_matrices(self.curve.n_spans)
        w = np.asarray(self.curve.weights, dtype=float)
        basis = (M[0].sum(axis=0) if which == "start" else M[-1][0]) * w
        P = np.einsum("i,nid->nd", basis / basis.sum(), ctrl)
        end = ctrl[:, 0] if which == "start" else ctrl[:, -1]
        return np.sum((P - end) * self.docks[which][1], axis=-1)

    def clearance_G(self, b: BatchSamples) -> np.ndarray:
        """Clearance constraints of sampled trajectories, shape (n_pop, n_clearance_constraints)."""
        n = b.h.shape[0]
        R = self.scene.robot.radius
        base, rate = self.clearance_margin(b.h, b.kin.v, b.kin.omega)
        floor = None if self.clearance_floor is None else self.clearance_floor * R
        headings = None if self.footprint is None else b.kin.theta.reshape(n, -1)
        short = self.clearance.critical_clearance(b.pos.reshape(n, -1, 2), b.t.reshape(n, -1), base.reshape(n, -1),
                                                  rate.reshape(n, -1), floor, worst=self.clearance_layout == "worst",
                                                  headings=headings)
        if self.between_samples == "adaptive" and b.ctrl is not None and np.any(short > 0):
            short = self._subdivide(b, short, floor)
        return short / R

    def wall_gap(self, pos: np.ndarray) -> np.ndarray:
        """The footprint's gap (m) to the nearest wall of the workspace at positions (..., 2), shape
        (...): the centre's distance to the nearest wall minus the footprint radius, negative by the
        depth to which the footprint crosses the edge (``physics.workspace_distance``)."""
        d = workspace_distance(NUMPY, pos[..., 0], pos[..., 1], self.scene.workspace)
        return d - self.scene.robot.radius

    def workspace_G(self, b: BatchSamples) -> np.ndarray:
        """The workspace-edge constraint of sampled trajectories, shape (n_pop,): the footprint stays
        inside the workspace box, with the between-samples treatment of an obstacle's clearance.

        max(max_k (delta_k - g_k) / R, -floor), g_k the footprint's gap to the nearest wall at sample
        k (``wall_gap``) and delta_k its between-samples margin (``clearance_margin``; the walls do
        not move).  With ``between_samples="adaptive"`` the intervals clear at both ends but by less
        than their margin are subdivided as an obstacle's are (``_certify``), for the trajectories
        whose every sample keeps the footprint inside."""
        n = b.h.shape[0]
        R = self.scene.robot.radius
        gap = self.wall_gap(b.pos)  # (n, S, m)
        base, _ = self.clearance_margin(b.h, b.kin.v, b.kin.omega)  # an oriented footprint: rho's disc, turning
        short = (base - gap).reshape(n, -1).max(axis=1)
        if self.between_samples == "adaptive" and b.ctrl is not None and np.any(short > 0):
            sel = np.flatnonzero((short > 0) & (gap.reshape(n, -1).min(axis=1) > 0))
            if sel.size:
                certified = self._certify(b, sel, gap[sel][..., None], np.zeros(1),
                                          lambda pos, t, theta: self.wall_gap(pos)[:, None])[:, 0]
                short[sel] = np.minimum(short[sel], certified)
        if self.clearance_floor is not None:
            short = np.maximum(short, -self.clearance_floor * R)
        return short / R

    # ------------------------------------------------------------- adaptive subdivision
    def _point_clearance(self, pos, t, floor, columns, theta=None):
        """Clearance (m) of points (N, 2) at times (N,) (headings theta (N,), rad, with an oriented
        footprint) per column: per obstacle, or the nearest obstacle (one column); values above
        ``floor`` may be reported as ``floor``.  The exact planar distances of ``geometry.py``, no fcl
        query (``critical_clearance(planar=True)``)."""
        zero = np.zeros((len(pos), 1))
        return -self.clearance.critical_clearance(pos[:, None], t[:, None], zero, zero, floor, worst=columns == 1,
                                                  planar=True, headings=None if theta is None else theta[:, None])

    @staticmethod
    def _law_coefficients(b: BatchSamples, sel):
        """Power coefficients (k, S, d + 1) and durations (k, S) of the time laws of trajectories sel."""
        if b.law is not None:
            return b.law.A[None], b.law.h[None]
        return paper_law_coefficients(b.h[sel]), b.h[sel]  # (one call for all: 1.3 % of a map query's time as a loop)

    def _at(self, b: BatchSamples, sel, idx, x, laws):
        """Positions (N, 2), times and speeds (N,) at the points (trajectory ``sel[idx[:, 0]]``, span
        ``idx[:, 1]``, local time x[idx[:, 2]]): only the points asked for, in power form (the
        NURBS numerator and denominator and the time law are polynomials on each span).  With an
        oriented footprint also the headings and |omega| (N,): (pos, t, v, theta, |omega|)."""
        ta, sp, xx = sel[idx[:, 0]], idx[:, 1], x[idx[:, 2]]
        A, h = laws
        a_pt, h_pt = A[idx[:, 0], sp], h[idx[:, 0], sp]
        powers = xx[:, None] ** np.arange(a_pt.shape[1])
        xi = np.clip(np.sum(a_pt * powers, axis=1), 0.0, 1.0)
        s1 = np.maximum(np.sum(a_pt[:, 1:] * np.arange(1, a_pt.shape[1]) * powers[:, :-1], axis=1), 0.0) / h_pt
        t = np.concatenate([np.zeros((h.shape[0], 1)), np.cumsum(h, axis=1)], axis=1)[idx[:, 0], sp] + h_pt * xx
        if self._power is None:
            M = span_power_matrices(self.curve.n_spans)
            w = np.asarray(self.curve.weights, dtype=float)
            self._power = (M * w, M @ w)  # (S, 4, n_ctrl) weighted basis, (S, 4) denominator
        Mw, den = self._power
        num = span_products(Mw, b.ctrl, ta, sp)  # (N, 4, 2)
        d = den[sp]
        p3 = xi[:, None] ** np.arange(4)  # 1, xi, xi^2, xi^3
        dp3 = np.column_stack([np.zeros_like(xi), np.ones_like(xi), 2 * xi, 3 * xi * xi])
        Anum, Aden = np.einsum("np,npd->nd", p3, num), np.sum(p3 * d, axis=1)
        dnum, dden = np.einsum("np,npd->nd", dp3, num), np.sum(dp3 * d, axis=1)
        if self.footprint is None:
            C0, C1 = rational([Anum, dnum], [Aden[:, None], dden[:, None]], order=1)
            return C0, t, speed(NUMPY, C1[:, 0], C1[:, 1], s1)
        d2p3 = np.column_stack([np.zeros_like(xi), np.zeros_like(xi), np.full_like(xi, 2.0), 6 * xi])
        d2num, d2den = np.einsum("np,npd->nd", d2p3, num), np.sum(d2p3 * d, axis=1)
        C0, C1, C2 = rational([Anum, dnum, d2num], [Aden[:, None], dden[:, None], d2den[:, None]], order=2)
        q = np.maximum(C1[:, 0] ** 2 + C1[:, 1] ** 2, 1e-18)
        omega = np.abs(C1[:, 0] * C2[:, 1] - C1[:, 1] * C2[:, 0]) / q * s1
        return C0, t, speed(NUMPY, C1[:, 0], C1[:, 1], s1), np.arctan2(C1[:, 1], C1[:, 0]), omega

    def _interval_values(self, h, v, d, q, speeds, w=None):
        """Margin minus the smaller end clearance of every sample interval; shape (k, S, q, C).

        h (k, S) durations, v (k, S, q + 1) speeds, d (k, S, q + 1, C) clearances, q intervals per
        segment, speeds (C,) the obstacles' speeds (0 for the nearest-obstacle column); w (k, S, q + 1)
        the |omega| of an oriented footprint (``turn_margin``)."""
        dt = (h / q)[..., None, None]
        vmax = np.maximum(v[..., :-1], v[..., 1:])[..., None]
        margin = self.travel(dt, vmax, speeds)
        if w is not None:
            margin = margin + self.turn_margin(dt, np.maximum(w[..., :-1], w[..., 1:])[..., None])
        return margin - np.minimum(d[..., :-1, :], d[..., 1:, :])

    def _split(self, b, sel, parents, q, level, speeds, point, laws, turning=False) -> np.ndarray:
        """The shortfall (P, C) of sample intervals ``parents`` (rows: trajectory in ``sel``, span,
        interval j of q per span) from their ADAPTIVE_FACTOR sub-intervals: the largest of theirs,
        each sub-interval still short (but clear at both ends) split again up to ADAPTIVE_LEVELS.
        ``point(pos, t, theta)``: the clearances (N, C) of points (N, 2) at times (N,) and headings
        theta (N,) (None without an oriented footprint); ``turning``: the margins take the footprint's
        turn (``turn_margin``)."""
        f = ADAPTIVE_FACTOR
        P = len(parents)
        pts = np.repeat(parents, f + 1, axis=0)
        pts[:, 2] = pts[:, 2] * f + np.tile(np.arange(f + 1), P)
        at = self._at(b, sel, pts, np.linspace(0.0, 1.0, q * f + 1), laws)
        pos, t, v = at[:3]
        theta, w = (at[3], at[4].reshape(P, 1, f + 1)) if len(at) > 3 else (None, None)
        d = point(pos, t, theta).reshape(P, 1, f + 1, -1)
        w = w if turning else None
        h = b.h[sel][parents[:, 0], parents[:, 1]].reshape(P, 1)
        val = self._interval_values(h, v.reshape(P, 1, f + 1), d, q * f, speeds, w)[:, 0]  # (P, f, C)
        if level < ADAPTIVE_LEVELS:
            again = np.any((val > 0) & (np.minimum(d[:, 0, :-1], d[:, 0, 1:]) > 0), axis=-1)  # (P, f)
            pi, r = np.nonzero(again)
            if pi.size:
                children = np.column_stack([parents[pi, 0], parents[pi, 1], parents[pi, 2] * f + r])
                val[pi, r] = np.minimum(val[pi, r], self._split(b, sel, children, q * f, level + 1, speeds, point,
                                                                laws, turning))
        return val.max(axis=1)

    def _subdivide(self, b: BatchSamples, short: np.ndarray, floor) -> np.ndarray:
        """The clearance shortfalls of the trajectories whose margin decides, on subdivided intervals.

        A trajectory is examined when a column of ``short`` is positive and no sample penetrates an
        obstacle (then it is infeasible anyway).  Its sample intervals that are clear at both ends
        but by less than their margin are split into ``ADAPTIVE_FACTOR`` sub-intervals, the path is
        evaluated at the inserted times and the clearance queried there; sub-intervals still short
        are split again, up to ``ADAPTIVE_LEVELS`` times.  Each leaf interval of duration dt keeps
        dt/2 (max(v_a, v_b) + |v_obs|) + a_max dt^2/8, less its cap (``travel``), at both its ends, so
        the footprint clears the obstacle throughout (the argument of ``clearance_margin`` on the
        leaf).  An interval's value is the smaller of its own shortfall and the largest of its
        sub-intervals' (either certifies it), a column's the largest over the intervals, so
        subdividing never raises G; columns that were not positive are left as they were.
        """
        n, S, m = b.pos.shape[:3]
        moving = self.clearance.obstacle_speeds
        per_obstacle = self.clearance_layout == "per_obstacle" or np.any(moving > 0)
        C = len(moving) if per_obstacle else 1
        speeds = moving if per_obstacle else np.zeros(1)
        cand = np.flatnonzero(np.any(short > 0, axis=1))
        # no sample may penetrate: a zero margin check, one query per pair within reach
        zero = np.zeros((len(cand), S * m))
        fp = self.footprint is not None
        pen = self.clearance.critical_clearance(b.pos[cand].reshape(len(cand), -1, 2), b.t[cand].reshape(len(cand), -1),
                                                zero, zero, floor, worst=True,
                                                headings=b.kin.theta[cand].reshape(len(cand), -1) if fp else None)[:, 0]
        sel = cand[pen < 0]
        if sel.size == 0:
            return short
        k = len(sel)
        base, _ = self.clearance_margin(b.h[sel], b.kin.v[sel], b.kin.omega[sel])
        reach = None if floor is None else floor + float(base.max()) + 0.5 * float(b.h[sel].max()) / (m - 1) * float(
            moving.max(initial=0.0))
        theta = b.kin.theta[sel].reshape(-1) if fp else None
        d = self._point_clearance(b.pos[sel].reshape(-1, 2), b.t[sel].reshape(-1), reach, C, theta).reshape(k, S, m, C)
        new = self._certify(b, sel, d, speeds, lambda pos, t, th: self._point_clearance(pos, t, reach, C, th),
                            turning=fp)  # (k, C)
        if not per_obstacle or self.clearance_layout == "per_obstacle":
            cols = new
        else:  # the worst layout with moving obstacles: the worst obstacle
            cols = new.max(axis=1, keepdims=True)
        if floor is not None:
            cols = np.maximum(cols, -floor)
        out = short.copy()
        out[sel] = np.where(short[sel] > 0, cols, short[sel])
        return out

    def _certify(self, b: BatchSamples, sel, d, speeds, point, turning: bool = False) -> np.ndarray:
        """The shortfalls (k, C) of trajectories ``sel`` (k of them) on subdivided intervals, from
        their clearances d (k, S, m, C) at the samples: every interval clear at both ends but by less
        than its margin split (``_split``, clearances of the inserted points by ``point(pos, t,
        theta)``), each interval's value the smaller of its own shortfall and its sub-intervals', a
        column's the largest over the intervals.  ``speeds`` (C,): the speeds of what each column keeps
        clear of (the obstacles'; 0 for the nearest obstacle and for the walls); ``turning``: an
        oriented footprint's corners, whose margins grow with |omega| (``turn_margin``)."""
        k, S, m = d.shape[:3]
        w = np.abs(b.kin.omega[sel]) if turning else None
        values = self._interval_values(b.h[sel], b.kin.v[sel], d, m - 1, speeds, w)  # (k, S, m - 1, C)
        split = np.argwhere(np.any((values > 0) & (np.minimum(d[..., :-1, :], d[..., 1:, :]) > 0), axis=-1))
        if len(split):
            a, sp, j = split.T
            laws = self._law_coefficients(b, sel)
            values[a, sp, j] = np.minimum(values[a, sp, j], self._split(b, sel, split, m - 1, 1, speeds, point, laws,
                                                                        turning))
        return values.reshape(k, -1, d.shape[-1]).max(axis=1)

    def trajectory(self, x: np.ndarray) -> "Trajectory":
        return Trajectory(self, x)


def span_products(Mw: np.ndarray, ctrl: np.ndarray, ta: np.ndarray, sp: np.ndarray) -> np.ndarray:
    """The NURBS numerator's power coefficients (N, 4, 2) at N points: ``Mw[sp] @ ctrl[ta]``, the
    weighted span basis (S, 4, n_ctrl) of each point's span times its trajectory's control points
    (n_pop, n_ctrl, 2).  Each (trajectory, span) pair's product is computed once and gathered for its
    points (the adaptive subdivision puts many points on a span): the same products, so the same
    numbers as the product per point (``tests/trajectory/test_model.py``), a fifth less time in
    ``TrajectoryModel._at`` on arena_1's searches.  matmul: 8 times faster than einsum here."""
    S = len(Mw)
    uniq, inv = np.unique(ta * S + sp, return_inverse=True)
    return np.matmul(Mw[uniq % S], ctrl[uniq // S])[inv.reshape(-1)]


class Trajectory:
    """One planned trajectory: a NURBS path and a time law, sampled at any times.

    Parameters
    ----------
    model : TrajectoryModel
        The model of the trajectory's NURBS (its scene, spans and weights) and clearance.
    x : ndarray, shape (n_var,), optional
        A decision vector of ``model`` (the paper's layout and time law); or give ``ctrl`` and
        ``law`` (see ``Trajectory.from_law``).
    """

    def __init__(self, model: TrajectoryModel, x=None, *, ctrl=None, law: PiecewiseLaw | None = None):
        self.model = model
        if x is not None:
            self.x = np.asarray(x, dtype=float).reshape(-1)
            c, h = model.decode(self.x[None])
            ctrl, law = c[0], PiecewiseLaw.from_durations(h[0])
        else:
            self.x = None
            if ctrl is None or law is None:
                raise ValueError("Trajectory: give a decision vector x, or ctrl and law")
        self.control_points = np.asarray(ctrl, dtype=float)
        self.law = law
        if self.control_points.shape != (model.curve.n_ctrl, 2) or law.n_spans != model.curve.n_spans:
            raise ValueError(f"Trajectory: expected {model.curve.n_ctrl} control points and a law on "
                             f"{model.curve.n_spans} spans, got {self.control_points.shape[0]} and {law.n_spans}")

    @classmethod
    def from_law(cls, model: TrajectoryModel, ctrl, law: PiecewiseLaw) -> "Trajectory":
        """A trajectory given by its control points (n_ctrl, 2) and a ``PiecewiseLaw``."""
        return cls(model, ctrl=ctrl, law=law)

    @property
    def durations(self) -> np.ndarray:
        """Span durations, s."""
        return self.law.h

    def parameters(self) -> np.ndarray:
        """The trajectory as one flat vector: the free control points V_1 ... V_{S+1} (x, y each, m),
        the span durations h_1 ... h_S (s) and the time law's power coefficients a_s,k (s = 1 ... S,
        k = 0 ... d); ``from_parameters`` inverts it (the layout of a refined ``front.csv``)."""
        return np.concatenate([self.control_points[1:-1].ravel(), self.law.h, self.law.A.ravel()])

    @staticmethod
    def parameter_names(n_spans: int, degree: int) -> list:
        """Column names of ``parameters()``: V1x, V1y, ..., h1, ..., a1_0, ..., a{S}_{d}."""
        return ([f"V{i}{c}" for i in range(1, n_spans + 2) for c in "xy"] + [f"h{s}" for s in range(1, n_spans + 1)]
                + [f"a{s}_{k}" for s in range(1, n_spans + 1) for k in range(degree + 1)])

    @classmethod
    def from_parameters(cls, model: TrajectoryModel, p, degree: int) -> "Trajectory":
        """The trajectory of a ``parameters()`` vector on ``model``'s spans (start and goal from its scene)."""
        S = model.curve.n_spans
        p = np.asarray(p, dtype=float).reshape(-1)
        expected = 2 * (S + 1) + S + S * (degree + 1)
        if p.size != expected:
            raise ValueError(f"trajectory parameters: expected {expected} values for {S} spans of degree "
                             f"{degree}, got {p.size}")
        k = 2 * (S + 1)
        law = PiecewiseLaw(p[k:k + S], p[k + S:].reshape(S, degree + 1))
        scene = model.scene
        ctrl = np.vstack([scene.start, p[:k].reshape(S + 1, 2), scene.goal_at(law.T)])
        return cls(model, ctrl=ctrl, law=law)

    @property
    def T(self) -> float:
        """Travel time, s."""
        return self.law.T

    def __call__(self, t) -> TrajectorySamples:
        """The state at time(s) t (s, clipped to [0, T]): pose, twist, accelerations, jerk, torques and
        clearance, as ``TrajectorySamples`` (fields of shape (n,); a scalar t gives n = 1)."""
        return self.sample(np.atleast_1d(np.asarray(t, dtype=float)))

    def derivative(self, k: int):
        """The k-th time derivative of the position (k = 0 ... 3) as a function of t (s) that returns
        an array of shape (n, 2) in m/s^k, by the chain rule through the time law:
        p' = P'(u) u', p'' = P'' u'^2 + P' u'' and p''' = P''' u'^3 + 3 P'' u' u'' + P' u'''."""
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 0 <= k <= 3:
            raise ValueError(f"derivative: expected an order k in 0 ... 3, got {plain(k)}")

        def position_derivative(t):
            t = np.atleast_1d(np.asarray(t, dtype=float))
            seg, law = self.law.at(t)
            idx = np.arange(t.size)
            xi = np.zeros((1, self.law.n_spans, t.size))
            xi[0, seg, idx] = law.xi[0, 0]
            C = [c[0, seg, idx] for c in self.model.curve.evaluate(self.control_points[None], xi, order=k)]
            if k == 0:
                return C[0]
            s1, s2, s3 = (a[0, 0][:, None] for a in (law.s1, law.s2, law.s3))
            if k == 1:
                return C[1] * s1
            if k == 2:
                return acceleration(C[1], C[2], s1, s2)
            return jerk(C[1], C[2], C[3], s1, s2, s3)
        return position_derivative

    def wheel_speeds(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Angular speeds of the right and left wheels at times t (rad/s): (v + b omega) / r and
        (v - b omega) / r (b the half track, r the wheel radius; ``physics.wheel_speeds``)."""
        s = self(t)
        return s.omega_right, s.omega_left

    def evaluate(self) -> Evaluation:
        """Objectives and graded constraints at the model's samples (population of one)."""
        return self.model.evaluate_law(self.control_points, self.law)

    def sample(self, t=None, n: int = 2000) -> TrajectorySamples:
        """The trajectory at times ``t`` (s, clipped to [0, T]) or at n uniform times."""
        t = np.linspace(0.0, self.T, n) if t is None else np.asarray(t, dtype=float).reshape(-1)
        if not np.all(np.isfinite(t)):  # NaN would reach the clearance queries (and warn there)
            bad = t[~np.isfinite(t)][0]
            raise ValueError(f"t: expected finite times in s (clipped to [0, T = {self.T:g}]), got {float(bad)!r}")
        seg, law = self.law.at(t)
        idx = np.arange(t.size)
        xi = np.zeros((1, self.law.n_spans, t.size))  # each sample evaluated on its own span
        xi[0, seg, idx] = law.xi[0, 0]
        spread = lambda a: np.broadcast_to(a, xi.shape)  # (1, 1, n) -> (1, S, n)
        samples = TimeLawSamples(t=spread(law.t), xi=xi, s1=spread(law.s1), s2=spread(law.s2), s3=spread(law.s3))
        pos, kin, tau_r, tau_l = self.model._kinematics(self.control_points[None], samples)
        pick = lambda a: a[0, seg, idx]
        tt = law.t[0, 0]
        pts = pick(pos)
        heading = pick(kin.theta)
        clear = self.model.clearance.min_clearance(pts, tt, headings=heading if self.model.footprint is not None else None)
        robot = self.model.scene.robot
        v, omega = pick(kin.v), pick(kin.omega)
        w_r, w_l = wheel_speeds(v, omega, robot.half_track, robot.wheel_radius)
        return TrajectorySamples(t=tt, x=pts[:, 0], y=pts[:, 1], theta=np.unwrap(pick(kin.theta)),
                                 v=v, omega=omega, vdot=pick(kin.vdot),
                                 omegadot=pick(kin.omegadot), acc=pick(kin.acc), jerk=pick(kin.jerk),
                                 tau_r=pick(tau_r), tau_l=pick(tau_l), clearance=clear, omega_right=w_r, omega_left=w_l)
