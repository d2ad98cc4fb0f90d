"""The refinement NLP's formulation: its variables, the time law in Bernstein form, its rows and
its objective, as CasADi expressions (``NLPFormulation``; the derivatives and the solver build on it).

Variables: the free control points V_1 ... V_{S+1} (unless the geometry is fixed), the durations h
and the inner Bernstein coefficients of every span's local parameter but the four that rest at the
ends fixes.  Every span is sampled at m fixed local times; each sample's rows (the limits and the
clearances) and its share of the effort are one small function of its span's local inputs
(``_sample_function``), mapped over the samples.  The path, the time law, the kinematics and the
signed distances of a sample are ``model.physics``' functions in the ``CASADI`` namespace
(``backend.py``): the expressions the search's NumPy model evaluates.  See the package's docstring.
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

from wmr_pymoo.model.nurbs import span_power_matrices
from wmr_pymoo.model.physics import (acceleration, box_distance, cubic, disc_distance, jerk, kinematics, motor_lines,
                                     polygon_distance, polygon_edges, power_law, rational, speed, travel, travel_excess,
                                     wall_distances, wheel_speeds)
from wmr_pymoo.model.timelaw import PiecewiseLaw, bernstein_to_power
from wmr_pymoo.refine.nlp.backend import CASADI
from wmr_pymoo.trajectory import HEADING_MIN_DISTANCE
from wmr_pymoo.trajectory.model import (CONSTRAINT_NAMES_KINEMATIC, CONSTRAINT_NAMES_OPTIONAL, LIMIT_KIND, optional_limits,
                                       turn_bounds)
from wmr_pymoo.world.geometry import CircleObstacle, convex_pieces, rectangle_frame
from wmr_pymoo.validation import plain

#: The scene's values that are parameters of the NLP (``scene_parameters``): start (x, y), goal at t = 0
#: (x, y), the start heading's and the goal heading's cosine and sine (0 where there is none).
N_SCENE_PARAMETERS = 8


def scene_parameters(scene) -> np.ndarray:
    """The NLP's scene parameters of ``scene`` (``N_SCENE_PARAMETERS``), in the order of ``_p``."""
    out = np.zeros(N_SCENE_PARAMETERS)
    out[0:2], out[2:4] = scene.start, scene.goal
    for k, which in ((4, "start"), (6, "goal")):
        heading = getattr(scene, f"{which}_heading", None)
        if heading is not None:
            out[k], out[k + 1] = math.cos(heading), math.sin(heading)
    return out


#: Smoothing of the largest of neighbouring speeds in the clearance reach, relative to v_max.
_SMOOTH_MAX = 1e-3

#: The NLP's rows take the top-speed cap of the between-samples reach (``physics.travel_excess``)
#: from a_max dt / 4 = 2 v_max on, fully from 4 v_max: where the search's margins begin it (1 v_max)
#: the arena's NLPs lie (TurtleBot3 on 100-200 s trajectories, dt 0.35-0.7 s), and there even its
#: first few per cent moved which solves converge (arena_1: the straight line's least effort at
#: 108.05 s failed, its fastest 168 s against main's 108 s); the warehouse's (dt 1.5-2.5 s) are
#: fully capped either way.
NLP_RAMP = (2.0, 4.0)

#: The margin (index into the NLP's margins: speed, acceleration, jerk, torque) that the rows of each
#: optional limit share, that of its kind (``trajectory.model.LIMIT_KIND``: the wheel speeds and the
#: turn rate are velocities, as the speed; the motor line bounds the torque).  A dense check that finds
#: an optional limit exceeded raises that margin (``refine.sweep.fold_excess``).
OPTIONAL_MARGIN = {name: CONSTRAINT_NAMES_KINEMATIC.index(LIMIT_KIND[name][0]) for name in CONSTRAINT_NAMES_OPTIONAL}

#: The workspace's walls, in the order of ``physics.wall_distances``.
WALLS = ("x_min", "x_max", "y_min", "y_max")


def _upper_min(e):
    """A smooth upper bound of min(x, y), by at most e / 2 above it: (x + y + e - sqrt((x - y)^2 + e^2)) / 2
    (``physics.travel_excess``'s minimum in the NLP, which a kink would stall)."""
    return lambda x, y: 0.5 * (x + y + e - ca.sqrt((x - y) ** 2 + e * e))


def optional_rows(robot, limits, v, omega, tau_r, tau_l, margins) -> list:
    """The rows of the optional limits the robot and its limits give (``trajectory.model.optional_limits``),
    each bounded by [-1, 1], from a sample's speed v (m/s), turn rate omega (rad/s) and wheel torques
    (N*m); ``margins`` the NLP's (``OPTIONAL_MARGIN``).  Smooth where the search's ratios take absolute
    values: |x| <= 1 is the row x in [-1, 1], and the motor line |tau| / tau_max + |omega_w| / omega_nl
    <= 1 its two lines in [-1, 1] (``physics.motor_lines``).  None given: no row."""
    names = optional_limits(robot, limits)
    scale = {name: 1 + margins[OPTIONAL_MARGIN[name]] for name in names}
    rows = []
    if "wheel_speed" in names or "motor" in names:
        w_r, w_l = wheel_speeds(v, omega, robot.half_track, robot.wheel_radius)
    if "wheel_speed" in names:
        rows += [w_r * (scale["wheel_speed"] / robot.wheel_speed_max), w_l * (scale["wheel_speed"] / robot.wheel_speed_max)]
    if "turn_rate" in names:
        rows.append(omega * (scale["turn_rate"] / limits.omega_max))
    if "motor" in names:
        for tau, w in ((tau_r, w_r), (tau_l, w_l)):
            rows += [line * scale["motor"] for line in motor_lines(tau, w, robot.tau_max, robot.motor_no_load_speed)]
    return rows


def track_function(track, name: str):
    """A function of time t (a CasADi expression) giving the track's position p(t) = [x, y] (m), and
    its unwrapped heading theta(t) (rad) third where it turns (``ObstacleTrack.turning``):
    one ``interpolant("linear")`` with these as outputs (one lookup for all), of t
    clamped to the samples' span (``fmin``/``fmax``: the first and the last pose held, as the NumPy
    ``ObstacleTrack.position``).  Piecewise linear: its first derivative is the segment's slope (one-
    sided at a sample time), its second zero.  The lookup is ``exact`` (an index computed, O(1)) on
    evenly spaced samples and ``binary`` (bisection) otherwise; CasADi's default scans the grid
    (``benchmarks/bench_tracks.py``, app4's obstacles as 1,000-sample tracks: a solve took 2.0x the
    velocity obstacles' with it, 1.52x with bisection, 1.46x with the exact lookup)."""
    t = track.t
    step = np.diff(t)
    even = bool(np.all(np.abs(step - step.mean()) <= 1e-12 * step.mean()))
    columns = [track.xy] + ([track.unwrapped_heading[:, None]] if track.turning else [])
    values = np.hstack(columns).ravel()  # the outputs of a sample next to each other (x_0, y_0, x_1, ...)
    f = None
    if even:
        try:
            f = ca.interpolant(name, "linear", [t], values, {"lookup_mode": ["exact"]})
        except RuntimeError:  # CasADi does not take the grid as even: bisection
            f = None
    if f is None:
        f = ca.interpolant(name, "linear", [t], values, {"lookup_mode": ["binary"]})
    lo, hi = float(t[0]), float(t[-1])
    return lambda time: f(ca.fmin(ca.fmax(time, lo), hi))


def _displacement(obstacle, t, track=None):
    """CasADi expressions (dx, dy) of the obstacle's displacement since t = 0 at time t (m): t v, or
    its track's p(t) - p(0) through ``track`` (``track_function``)."""
    if obstacle.track is None:
        vx, vy = (float(v) for v in obstacle.velocity)
        return vx * t, vy * t
    p = track(t)
    ox, oy = (float(o) for o in obstacle.track.origin)
    return p[0] - ox, p[1] - oy


def _turned_back(obstacle, px, py, p):
    """The point (px, py) in the frame at t = 0 of a turning obstacle whose track is at p = [x, y,
    theta] (``track_function``): pivot + R(-(theta - theta(0))) ((px, py) - (x, y)), as
    ``geometry._Motion.to_frame``."""
    ox, oy = (float(o) for o in obstacle.track.origin)
    a = p[2] - float(obstacle.track.rotation_origin)
    c, s = ca.cos(a), ca.sin(a)
    wx, wy = px - p[0], py - p[1]
    return ox + c * wx + s * wy, oy - s * wx + c * wy


def _signed_distance(obstacle, px, py, t, track=None):
    """CasADi expression of the planar signed distance from points (px, py) to the obstacle at time t
    (``model.physics``' distances in the ``CASADI`` namespace, whose square roots are smoothed); an
    obstacle with a track needs its ``track_function``'s expression ``track(t)``."""
    if obstacle.turning:  # the point turned back into the obstacle's frame at t = 0
        px, py = _turned_back(obstacle, px, py, track(t))
        dx = dy = 0.0
    else:
        dx, dy = _displacement(obstacle, t, track)
    if isinstance(obstacle, CircleObstacle):
        return disc_distance(CASADI, px - obstacle.center[0] - dx, py - obstacle.center[1] - dy,
                             obstacle.radius)
    frame = rectangle_frame(obstacle.vertices)
    if frame is not None:
        width, height, center, angle = frame
        return box_distance(CASADI, px - center[0] - dx, py - center[1] - dy, math.cos(angle),
                            math.sin(angle), 0.5 * width, 0.5 * height)
    edges = [CASADI.constant(e) for e in polygon_edges(obstacle.vertices)]  # convex, counter-clockwise
    return polygon_distance(CASADI, px - dx, py - dy, *edges)


#: Smoothing of |omega| in the oriented footprint's reach, rad/s.
_SMOOTH_OMEGA = 1e-3


def footprint_rows(robot, limits, obstacles, px, py, x1, y1, t, dt, reach, extra, omegas) -> list:
    """The clearance rows (each >= 0) of the oriented footprint at one sample, CasADi expressions.

    The heading is the path's tangent, cos theta = x1 / |P'|, sin theta = y1 / |P'| (P' = dC/du, not
    zero at rest).  Per obstacle (a convex piece): every footprint vertex p + R(theta) c_i against
    the obstacle (its signed distance, as the disc's rows with radius 0), and every obstacle vertex
    (a disc: its centre, minus its radius) against the oriented footprint (the polygon's signed
    distance in the robot's frame).  Two convex polygons apart are as far apart as their nearest
    vertex-polygon pair, so where the rows hold the footprint keeps the required clearance exactly
    (no cover, no excess); a disc's single row is exact apart and on overlap.  The one configuration
    the rows do not see is two polygons crossing with no vertex of either inside the other (a long
    robot straddling a thin wall); the dense check (fcl, exact) rejects it.  The required clearance
    is the centre's reach plus the corners' turn, rho (omega_near dt / 2 + alpha_max dt^2 / 8), on
    long intervals at most rho omega_cap dt / 2 (``physics.travel_excess`` in angles; smoothed from
    above), plus the NLP's extra margin and the obstacle's motion."""
    rho, alpha, cap = turn_bounds(robot, limits)
    e2 = _SMOOTH_OMEGA ** 2
    w = [ca.sqrt(o * o + e2) for o in omegas]  # smooth |omega|
    w_near = 0.5 * (w[0] + w[2] + ca.sqrt((w[0] - w[2]) ** 2 + e2))
    w_near = 0.5 * (w_near + w[1] + ca.sqrt((w_near - w[1]) ** 2 + e2))
    turn = rho * (0.5 * dt * w_near + alpha * dt * dt / 8.0)
    if np.isfinite(cap):  # on long intervals at most rho omega_cap dt / 2 (``physics.travel_excess``, in angles)
        turn = turn - rho * travel_excess(CASADI, dt, w_near, alpha, cap, NLP_RAMP,
                                          _upper_min(0.5 * dt * _SMOOTH_OMEGA))
    sp = ca.sqrt(x1 * x1 + y1 * y1)
    c, s = x1 / sp, y1 / sp
    F = np.asarray(robot.footprint, dtype=float)
    edges = [CASADI.constant(e) for e in polygon_edges(F)]
    rows = []
    for ob in obstacles:
        vx, vy = (float(v) for v in ob.velocity)
        need = extra + reach + turn + 0.5 * dt * math.hypot(vx, vy)

        def local(ox, oy):  # a world point in the robot's frame
            dx, dy = ox + vx * t - px, oy + vy * t - py
            return c * dx + s * dy, -s * dx + c * dy
        if isinstance(ob, CircleObstacle):
            lx, ly = local(float(ob.center[0]), float(ob.center[1]))
            rows.append(polygon_distance(CASADI, lx, ly, *edges) - float(ob.radius) - need)
            continue
        for fx, fy in F:
            rows.append(_signed_distance(ob, px + c * fx - s * fy, py + s * fx + c * fy, t) - need)
        for ox, oy in np.asarray(ob.vertices, dtype=float):
            lx, ly = local(float(ox), float(oy))
            rows.append(polygon_distance(CASADI, lx, ly, *edges) - need)
    return rows


class _FieldCallback(ca.Callback):
    """The maps' lower bounds and their first and second derivatives at n points (2, n) -> (6 n_maps, n),
    evaluated in NumPy (``DistanceField.taylor``).  No derivatives of its own: the NLP's map rows take
    the field's derivatives from its outputs (their Taylor models), and the solvers do not compute the
    multipliers of the parameters (``calc_lam_p`` off), the one place CasADi would differentiate it."""

    def __init__(self, name: str, fields, n: int):
        ca.Callback.__init__(self)
        self.fields, self.n = tuple(fields), int(n)
        self._key, self._value = None, None  # the last positions and their values
        self.construct(name, {})

    def get_n_in(self):
        return 1

    def get_n_out(self):
        return 1

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(2, self.n)

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(6 * len(self.fields), self.n)

    def eval(self, arg):
        P = np.array(arg[0]).T  # (n, 2)
        return [self._taylor_values(P).T]

    def _taylor_values(self, P: np.ndarray) -> np.ndarray:
        """The fields' values at points P (n, 2), as (n, 6 n_maps); the last point's kept."""
        key = P.tobytes()
        if key != self._key:  # IPOPT asks the objective, rows, Jacobian and Hessian at one point in turn
            self._key = key
            self._value = np.hstack([f.taylor(P) for f in self.fields]) if len(self.fields) > 1 \
                else self.fields[0].taylor(P)
        return self._value

    # CasADi's numeric calls (IPOPT's) pass the raw buffers: no DM made from the input or the output.
    # The input (2, n) and the output (6 n_maps, n) are column-major, so as C arrays they are (n, 2)
    # and (n, 6 n_maps).  Measured on arena_1 (py-spy, the solves of two queries): the callback took
    # 24 % of the solves, two thirds of it converting DMs to arrays and back.
    def has_eval_buffer(self):
        return True

    def eval_buffer(self, arg, res):
        P = np.frombuffer(arg[0], dtype=np.float64).reshape(self.n, 2)
        out = np.frombuffer(res[0], dtype=np.float64).reshape(self.n, 6 * len(self.fields))
        out[...] = self._taylor_values(P)
        return 0

    def has_jacobian(self):
        return True

    def get_jacobian(self, name, inames, onames, opts):
        self._jacobian = _FieldJacobian(name, self.fields, self.n)
        return self._jacobian


def _jacobian_pattern(n_fields: int, n: int) -> ca.Sparsity:
    """The sparsity of d vec(values (6 n_fields, n)) / d vec(P (2, n)): a dense 6 n_fields x 2 block per point."""
    k = 6 * n_fields
    i = np.arange(n)
    rows = (i[:, None, None] * k + np.arange(k)[None, None, :]) + 0 * np.arange(2)[None, :, None]
    cols = 2 * i[:, None, None] + np.arange(2)[None, :, None] + 0 * np.arange(k)[None, None, :]
    return ca.Sparsity.triplet(k * n, 2 * n, rows.ravel().tolist(), cols.ravel().tolist())


class _FieldJacobian(ca.Callback):
    """The Jacobian of ``_FieldCallback``'s values in the positions (its derivatives, and the third
    derivatives of the fields for the Hessian's entries): what CasADi's differentiation of a function
    that holds the callback uses (IPOPT's gradient of the Lagrangian, built at its initialization)."""

    def __init__(self, name: str, fields, n: int):
        ca.Callback.__init__(self)
        self.fields, self.n = tuple(fields), int(n)
        self.pattern = _jacobian_pattern(len(self.fields), self.n)
        self.construct(name, {})

    def get_n_in(self):
        return 2

    def get_n_out(self):
        return 1

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(2, self.n) if i == 0 else ca.Sparsity.dense(6 * len(self.fields), self.n)

    def get_sparsity_out(self, i):
        return self.pattern

    def eval(self, arg):
        P = np.array(arg[0]).T
        blocks = []
        for f in self.fields:
            (v, t) = f.taylor(P, third=True)
            _, fx, fy, fxx, fxy, fyy = v.T
            fxxx, fxxy, fxyy, fyyy = t.T
            dx = np.column_stack([fx, fxx, fxy, fxxx, fxxy, fxyy])  # d/dx of (f, f_x, f_y, f_xx, f_xy, f_yy)
            dy = np.column_stack([fy, fxy, fyy, fxxy, fxyy, fyyy])
            blocks.append(np.stack([dx, dy], axis=1))  # (n, 2, 6)
        D = np.concatenate(blocks, axis=2)  # (n, 2 axes, 6 n_fields): the nonzeros column by column
        return [ca.DM(self.pattern, D.ravel())]


class NLPFormulation:
    """The expressions of the NLP of one path structure (parameters as ``TrajectoryNLP``'s but
    ``max_iter``): the variables ``_x``, the parameters ``_p``, the rows ``_g`` with their bounds
    ``_lbg``, ``_ubg``, the travel time ``_T`` and the effort ``_effort``; ``pack`` and ``unpack``
    map trajectories to variables and back, ``problem`` is the NLP as ``nlpsol`` takes it.

    ``walls``: the workspace walls (names of ``WALLS``) the footprint is kept inside of, one row per
    wall and sample after the obstacles' rows; default none (the sweep adds all four once a result
    comes too near a wall of a scene whose edge is one: ``refine.sweep``).

    ``reach``: the fraction (0, 1] of the between-samples reach (dt/2 times the nearby speed, plus
    a_max dt^2/8, on long intervals at most dt/2 v_max) that the clearance rows keep on top of the
    radius; 1 (default) is the bound that holds whatever the path does between samples.  A smaller
    fraction leaves the continuous-time guarantee to the caller's dense check (the sweep's, on a grid
    ``dense`` times finer, which raises the extra margin where the path dips between samples):
    through a passage a few cm wider than the footprint the full bound (1.5 cm at 13 samples per
    span) closes most of it (``refine.policies.reach_fraction``)."""

    def __init__(self, scene, n_spans: int, weights, degree: int = 5, m: int = 21, free_geometry: bool = True,
                 obstacles=None, walls=None, fields=(), reach: float = 1.0):
        if m < 5 or m % 2 == 0:
            raise ValueError(f"m: expected an odd number >= 5 of samples per span, got {plain(m)}")
        if degree < 5:
            raise ValueError(f"degree: expected >= 5, got {plain(degree)}")
        self.scene, self.S, self.d, self.m = scene, int(n_spans), int(degree), int(m)
        self.weights = np.asarray(weights, dtype=float)
        self.free_geometry = bool(free_geometry)
        # a non-convex obstacle enters as its convex parts, each part a constraint
        self.obstacles = convex_pieces(scene.obstacles if obstacles is None else obstacles)
        walls = () if walls is None else tuple(walls)
        if any(w not in WALLS for w in walls):
            raise ValueError(f"walls: expected names among {', '.join(WALLS)}, got {plain(list(walls))}")
        self.walls = tuple(w for w in WALLS if w in walls)
        if isinstance(reach, bool) or not isinstance(reach, (int, float)) or not 0.0 < reach <= 1.0:
            raise ValueError(f"reach: expected a fraction in (0, 1], got {plain(reach)}")
        self.reach = float(reach)
        # maps as distance fields (``world.fields.DistanceField``): one row per sample and map, whose value
        # and derivatives come from the field at the sample's position (``field_values``), never compiled in
        self.fields = tuple(fields)
        self._callbacks = {}  # the maps' callbacks (``field_values``), by number of points
        self.P = bernstein_to_power(self.d)
        # rest at both ends, u' = u'' = 0 at t = 0 and t = T, fixes b_01 = b_02 = 0 and b_{S,d-2} =
        # b_{S,d-1} = 1 (of the inner coefficients, (d - 1, S); NaN: a variable).  They are constants,
        # not variables held by equality rows: such a variable sits on its bound [0, 1] with its
        # increasing row active too, so IPOPT's iterates kept that bound's slack at its relaxation
        # (1e-8), with multipliers of mu / 1e-8 and a KKT diagonal of mu / 1e-16, which MUMPS factorized
        # with large delayed-pivot fronts (app2 seed 2: a minimum-time solve of 121 iterations took 15 s,
        # with Hessian regularizations up to 1e10; docs/measurements.md)
        self._fixed = np.full((self.d - 1, self.S), np.nan)
        self._fixed[:2, 0] = 0.0
        self._fixed[-2:, -1] = 1.0
        self.x_local = np.linspace(0.0, 1.0, self.m)
        q = np.ones(self.m)
        q[1:-1:2], q[2:-1:2] = 4.0, 2.0
        self.quad = q / (3.0 * (self.m - 1))
        self._build()

    # ---------------------------------------------------------------- the expressions
    def _sample_function(self) -> ca.Function:
        """Constraint rows (the limits, the clearances, one each, then the walls') and effort integrand of one
        sample of a span, as a CasADi Function of the span's path and time-law coefficients and of the
        sample's local time and its two neighbours' (the clearance reach needs their speeds); mapped
        over the samples of every span.  One sample is small enough for the C compiler to optimize
        (``native.FLAGS``), which a whole span's expressions, one straight block, were not."""
        sc, d, m = self.scene, self.d, self.m
        a_in = ca.SX.sym("a", 8)  # power coefficients (in xi) of the weighted numerator, per axis
        a = ca.reshape(a_in, 4, 2)
        wd = ca.SX.sym("wd", 4)  # power coefficients of the denominator
        b = ca.SX.sym("b", d + 1)  # Bernstein coefficients of xi(x)
        h, t0 = ca.SX.sym("h"), ca.SX.sym("t0")
        margins = ca.SX.sym("margins", 5)
        xs = ca.SX.sym("x", 3)  # local times of the sample's neighbour before, the sample, the neighbour after
        nf = len(self.fields)
        fv = ca.SX.sym("field", 6 * nf)  # per map: its lower bound and derivatives at p0 (``field_values``)
        p0 = ca.SX.sym("p0", 2)  # where they were evaluated: the sample's position
        coef = ca.mtimes(ca.DM(self.P), b)  # power coefficients of xi(x)

        def law(x, orders):  # xi and its first derivatives in time at local time x
            return power_law([coef[k] for k in range(d + 1)], x, h, orders)

        def path(xi, order):  # the curve's derivatives in xi at xi, per axis (quotient rule, NURBS)
            W = cubic(wd[0], wd[1], wd[2], wd[3], xi, order)
            return [rational(cubic(a[0, axis], a[1, axis], a[2, axis], a[3, axis], xi, order), W, order)
                    for axis in range(2)]

        def speed_at(x):
            xi, s1 = law(x, 2)
            (_, x1), (_, y1) = path(xi, 1)
            return speed(CASADI, x1, y1, s1)

        xi, s1, s2, s3 = law(xs[1], 4)
        (px, x1, x2, x3), (py, y1, y2, y3) = path(xi, 3)
        kin = kinematics(CASADI, x1, y1, x2, y2, x3, y3, s1, s2)
        q, vdot, omegadot = kin.q, kin.vdot, kin.omegadot
        robot, lim = sc.robot, sc.limits
        # eq. (19)-(20), as robot.wheel_torques, written out: that function shares k_linear vdot between
        # the two torques, which keeps every row's value but changes how the derivatives sum their
        # terms, and IPOPT's path with them (app2 seed 1 full: the median effort ratio 1.17 -> 1.31)
        tau_r = robot.k_linear * vdot + robot.k_angular * omegadot
        tau_l = robot.k_linear * vdot - robot.k_angular * omegadot
        acc2 = acceleration(x1, x2, s1, s2) ** 2 + acceleration(y1, y2, s1, s2) ** 2
        jerk2 = jerk(x1, x2, x3, s1, s2, s3) ** 2 + jerk(y1, y2, y3, s1, s2, s3) ** 2
        rows = [q * s1 * s1 * ((1 + margins[0]) / lim.v_max) ** 2, acc2 * ((1 + margins[1]) / lim.a_max) ** 2,
                jerk2 * ((1 + margins[2]) / lim.j_max) ** 2, tau_r * ((1 + margins[3]) / robot.tau_max),
                tau_l * ((1 + margins[3]) / robot.tau_max)]
        rows += optional_rows(robot, lim, kin.v, kin.omega, tau_r, tau_l, margins)  # bounded by [-1, 1]
        t = t0 + h * xs[1]
        dt = h / (m - 1)
        # within dt/2 of a sample the robot moves at most dt/2 times the larger speed at the ends of
        # the interval, plus a_max dt^2 / 8, and on long intervals at most dt/2 v_max
        # (``physics.travel_excess``): the larger of the sample's two intervals decides
        e = _SMOOTH_MAX * lim.v_max
        e2 = e * e

        def upper(x, y):  # a smooth upper bound of max(x, y) (by at most _SMOOTH_MAX v_max / 2): where
            # neighbouring speeds are nearly equal (cruising) a max would switch, and stall IPOPT
            return 0.5 * (x + y + ca.sqrt((x - y) ** 2 + e2))

        v_near = upper(speed_at(xs[0]), upper(kin.v, speed_at(xs[2])))
        reach = travel(CASADI, dt, v_near, lim.a_max, lim.v_max, NLP_RAMP, _upper_min(0.5 * dt * e))
        if self.reach != 1.0:  # a fraction of that bound, the dense check the guarantee (``reach``)
            reach = self.reach * reach
        n_before = len(rows)
        if getattr(robot, "footprint", None) is None:
            # a track's position, once per track and sample (the parts of a region share their obstacle's)
            tracks = {}
            for ob in self.obstacles:
                if ob.track is not None and id(ob.track) not in tracks:
                    at = track_function(ob.track, f"track{len(tracks)}")(t)
                    tracks[id(ob.track)] = lambda _, at=at: at
            for ob in self.obstacles:
                # between samples the obstacle moves at most max_speed: |v|, or its track's fastest segment
                need = robot.radius + margins[4] + reach + 0.5 * dt * ob.max_speed
                rows.append(_signed_distance(ob, px, py, t, tracks.get(id(ob.track))) - need)
        else:  # an oriented footprint (its obstacles move at constant velocity: Scene refuses tracks beside it)
            def omega_at(x):
                xi_, s1_ = law(x, 2)
                (_, a1, a2), (_, b1, b2) = path(xi_, 2)
                return (a1 * b2 - b1 * a2) / (a1 * a1 + b1 * b1) * s1_

            rows += footprint_rows(robot, lim, self.obstacles, px, py, x1, y1, t, dt, reach, margins[4],
                                   [omega_at(xs[0]), kin.omega, omega_at(xs[2])])
        # the footprint inside the workspace: each wall's distance at least R plus the margin and the
        # reach an obstacle's row gets (the walls do not move)
        distances = dict(zip(WALLS, wall_distances(px, py, sc.workspace)))
        for w in self.walls:
            rows.append(distances[w] - (robot.radius + margins[4] + reach))
        for k in range(nf):  # a map: the field's second-order Taylor model at p0 = (px, py): at the point
            # itself its value, gradient and Hessian in the variables are the field's (chain rule through p)
            f0, gx, gy, hxx, hxy, hyy = (fv[6 * k + i] for i in range(6))
            dx, dy = px - p0[0], py - p0[1]
            taylor = f0 + gx * dx + gy * dy + 0.5 * (hxx * dx * dx + 2.0 * hxy * dx * dy + hyy * dy * dy)
            rows.append(taylor - (robot.radius + margins[4] + reach))
        self._n_clearance_rows = len(rows) - n_before  # the obstacles', the walls' and the maps'
        effort = h * (tau_r * tau_r + tau_l * tau_l) / robot.tau_max ** 2  # times the sample's quadrature weight
        inputs = [a_in, wd, b, h, t0, margins, xs] + ([fv, p0] if nf else [])
        return ca.Function("sample", inputs, [ca.vertcat(*rows), effort])

    def _position_function(self) -> ca.Function:
        """A sample's position (2,) from its span's path and time-law coefficients and its local times
        (``_sample_function``'s inputs): where the maps' fields are evaluated."""
        d = self.d
        a_in, wd, b, xs = ca.SX.sym("a", 8), ca.SX.sym("wd", 4), ca.SX.sym("b", d + 1), ca.SX.sym("x", 3)
        a = ca.reshape(a_in, 4, 2)
        coef = ca.mtimes(ca.DM(self.P), b)
        xi = sum(coef[k] * xs[1] ** k for k in range(d + 1))
        W = cubic(wd[0], wd[1], wd[2], wd[3], xi, 0)[0]
        pos = [cubic(a[0, i], a[1, i], a[2, i], a[3, i], xi, 0)[0] / W for i in range(2)]
        return ca.Function("position", [a_in, wd, b, xs], [ca.vertcat(*pos)])

    def field_values(self, P) -> ca.MX:
        """The maps' fields at positions P (MX, (2, n), m): per map its lower bound (field - margin) and
        its gradient and Hessian, rows (f, f_x, f_y, f_xx, f_xy, f_yy), shape (6 n_maps, n), from
        ``DistanceField.taylor`` (NumPy, the cubic B-spline's own derivatives) through a CasADi callback:
        the map's data never enter generated code.  (CasADi's ``Function.bspline`` with its derivative
        splines took 8 ms for 336 points in its virtual machine; this takes about 0.1 ms.)"""
        n = int(P.shape[1])
        key = ("field", n)
        if key not in self._callbacks:
            self._callbacks[key] = _FieldCallback(f"fields_{n}", self.fields, n)
        return self._callbacks[key](P)

    def _samples(self) -> tuple:
        """The S m samples' columns: the span of each (spans major), the local times (3, S m) of each
        sample and its neighbours (an end sample is its own outer neighbour), and the quadrature
        weights (1, S m) of the spans' efforts (Simpson's rule)."""
        m, S = self.m, self.S
        k = np.arange(m)
        X = np.vstack([self.x_local[np.maximum(k - 1, 0)], self.x_local, self.x_local[np.minimum(k + 1, m - 1)]])
        return np.repeat(np.arange(S), m), np.tile(X, (1, S)), np.tile(self.quad, S)[None, :]

    def _build(self) -> None:
        sc, S, d, m = self.scene, self.S, self.d, self.m
        n_free = S + 1
        V_var = ca.MX.sym("V", n_free, 2)
        h = ca.MX.sym("h", S)
        fixed = self._fixed  # the coefficients that rest at both ends fixes: constants, not variables
        b_var = ca.MX.sym("b", int(np.isnan(fixed).sum()))  # the free inner Bernstein coefficients
        entries, i = [], 0
        for s in range(S):  # span major, as the variables
            for j in range(d - 1):
                if np.isnan(fixed[j, s]):
                    entries.append(b_var[i])
                    i += 1
                else:
                    entries.append(ca.MX(float(fixed[j, s])))
        b_in = ca.reshape(ca.vertcat(*entries), d - 1, S)  # inner Bernstein coefficients, one column per span
        T_target = ca.MX.sym("T_target")
        V_par = ca.MX.sym("V_fixed", n_free, 2)
        margins = ca.MX.sym("margins", 5)
        # the scene's start, goal and headings are parameters (``scene_parameters``), not constants: a new
        # start, goal or heading on the same map compiles nothing (the library is found by its source)
        where = ca.MX.sym("scene", N_SCENE_PARAMETERS)
        start_par, goal_par = where[0:2].T, where[2:4].T
        V = V_var if self.free_geometry else V_par
        T = ca.sum1(h)
        goal = goal_par + T * ca.DM(sc.goal_velocity).T  # (the velocity a constant: z stays affine in x)
        wV = ca.mtimes(ca.DM(np.diag(self.weights)), ca.vertcat(start_par, V, goal))  # (S + 3, 2)
        M = span_power_matrices(S)  # (S, 4, S + 3)
        a = ca.horzcat(*[ca.mtimes(ca.DM(M[s]), wV) for s in range(S)])  # (4, 2 S)
        wd = ca.DM(np.stack([M[s] @ self.weights for s in range(S)], axis=1))  # (4, S)
        B = ca.vertcat(ca.DM.zeros(1, S), b_in, ca.DM.ones(1, S))  # (d + 1, S)
        t0 = ca.vertcat(0.0, ca.cumsum(h)[:S - 1, :]).T  # (rows sliced: [:-1] of a 1 x 1 MX is 1 x 0, not 0 x 1)
        self._sample = self._sample_function()
        span, X, quad = self._samples()
        a_cols = [ca.vec(a[:, 2 * s:2 * s + 2]) for s in range(S)]
        A_cols, wd_cols, B_cols = ca.horzcat(*[a_cols[s] for s in span]), wd[:, span.tolist()], B[:, span.tolist()]
        extra = []
        if self.fields:  # the maps' fields at the samples' positions (values only: ``derivatives`` takes their
            # derivatives from the fields' own, through the rows' Taylor models)
            self._position = self._position_function()
            P0 = self._position.map(S * m)(A_cols, wd_cols, B_cols, X)
            extra = [self.field_values(P0), P0]
            self._P0 = P0
        rows, efforts = self._sample.map(S * m)(A_cols, wd_cols, B_cols, h.T[:, span.tolist()], t0[:, span.tolist()],
                                                ca.repmat(margins, 1, S * m), X, *extra)
        # each span's rows and effort depend on its local inputs z only (the 8 power coefficients of its
        # path, its d - 1 inner Bernstein coefficients, h and t0), which are affine in the variables (the
        # inner coefficients that rest at the ends fixes are constants in them)
        self._z = ca.horzcat(*[ca.vertcat(a_cols[s], B[1:-1, s], h[s], t0[s]) for s in range(S)])
        self._wd = wd
        self._n_span_rows = rows.shape[0] * m
        n_obs = self._n_clearance_rows  # the rows d - need >= 0: the obstacles', the walls' and the maps'
        n_opt = rows.shape[0] - 5 - n_obs  # the optional limits' rows, in [-1, 1]
        lo = np.concatenate([np.full(3, -np.inf), np.full(2 + n_opt, -1.0), np.zeros(n_obs)])
        hi = np.concatenate([np.ones(5 + n_opt), np.full(n_obs, np.inf)])
        g, lbg, ubg = [ca.vec(rows)], [np.tile(lo, S * m)], [np.tile(hi, S * m)]  # spans, samples, rows

        def add(expr, low, high):
            expr = ca.vec(expr)
            g.append(expr)
            lbg.append(np.full(expr.shape[0], low))
            ubg.append(np.full(expr.shape[0], high))

        # increasing local parameter, b_s,k+1 >= b_sk, where one of the two is a variable (between two
        # constants the row is constant)
        const = np.vstack([np.zeros((1, S)), fixed, np.ones((1, S))])
        add(ca.vertcat(*[B[k + 1, s] - B[k, s] for s in range(S) for k in range(d)
                         if np.isnan(const[k, s]) or np.isnan(const[k + 1, s])]), 0.0, np.inf)
        if S > 1:  # u' and u'' continuous at the junctions: xi_s'(1) / h_s = xi_{s+1}'(0) / h_{s+1}, ...
            d1_end, d1_start = d * (B[d, :] - B[d - 1, :]), d * (B[1, :] - B[0, :])
            d2_end = d * (d - 1) * (B[d, :] - 2 * B[d - 1, :] + B[d - 2, :])
            d2_start = d * (d - 1) * (B[2, :] - 2 * B[1, :] + B[0, :])
            hr = h.T
            add(ca.vertcat(d1_end[:-1] / hr[:-1] - d1_start[1:] / hr[1:],
                           d2_end[:-1] / hr[:-1] ** 2 - d2_start[1:] / hr[1:] ** 2), 0.0, 0.0)
        if self.free_geometry:  # headings: the end control points' differences along the heading rays
            ends = {"start": (V[0, :] - start_par, 1.0), "goal": (goal - V[n_free - 1, :], 1.0)}
            for which, (diff, _) in ends.items():
                heading = getattr(sc, f"{which}_heading", None)
                if heading is None:
                    continue
                k = 4 if which == "start" else 6
                c, s_ = where[k], where[k + 1]  # the heading's cosine and sine
                length = sc.docking(which) if hasattr(sc, "docking") else None
                if length is not None:  # a straight stretch: its spans on the ray, long enough
                    for row, low, high in self._docking_rows(ca.vertcat(start_par, V, goal), which, c, s_,
                                                             length):
                        add(row, low, high)
                    continue
                add(c * diff[1] - s_ * diff[0], 0.0, 0.0)  # parallel to the heading (linear)
                add(c * diff[0] + s_ * diff[1], HEADING_MIN_DISTANCE * sc.robot.radius, np.inf)  # forward
        self._effort = ca.dot(ca.DM(quad), efforts)
        self._T = T
        self._g = ca.vertcat(*g)
        self._g_rest = ca.vertcat(*g[1:])  # the rows after the spans' (no map's field in their graph)
        self._lbg, self._ubg = np.concatenate(lbg), np.concatenate(ubg)
        self._x = ca.vertcat(*([ca.vec(V_var)] if self.free_geometry else []), h, b_var)
        self._p = ca.vertcat(T_target, ca.vec(V_par), where, margins)
        self._effort_function = ca.Function("effort", [self._x, self._p], [self._effort])
        if self.fields:  # the samples' positions (2, S m) in the variables and parameters
            self._positions = ca.Function("positions", [self._x, self._p], [self._P0])
        self.n_free = n_free

    def _docking_rows(self, ctrl, which: str, c: float, s: float, length: float) -> list:
        """Rows (expression, lower, upper) of a straight stretch at ``which`` end: the spans of the
        search's end segment (``factor = S / scene.segments`` refined spans) straight on the heading
        ray, their length at least the stretch's.  Their control points V_1 ... V_{factor+2} (from the
        end) lie on the ray (cross product 0), in order along it (the first ``HEADING_MIN_DISTANCE``
        radii from the end, each next one no nearer: the span runs along the ray, never back), and
        the end of those spans, a fixed combination of the control points, is ``length`` or more
        from the end along the ray.  All linear; a knot-refined member of the search meets them."""
        S, n = self.S, self.S + 3
        factor = max(1, S // max(1, int(self.scene.segments)))
        M = span_power_matrices(S)
        if which == "start":
            order, basis, sign = list(range(factor + 3)), M[factor - 1].sum(axis=0), 1.0
        else:
            order, basis, sign = list(range(n - 1, n - factor - 4, -1)), M[S - factor][0], -1.0
        weights = basis * self.weights
        weights = weights / weights.sum()  # P(u) at the stretch's end = sum of weights_i V_i
        ex, ey = sign * c, sign * s  # the ray from the end
        end = ctrl[order[0], :]
        along = lambda P: ex * (P[0] - end[0]) + ey * (P[1] - end[1])
        rows = []
        for k, i in enumerate(order[1:], start=1):
            D = ctrl[i, :] - end
            rows.append((ex * D[1] - ey * D[0], 0.0, 0.0))
            step = along(ctrl[i, :]) - (along(ctrl[order[k - 1], :]) if k > 1 else 0.0)
            rows.append((step, HEADING_MIN_DISTANCE * self.scene.robot.radius * (1.0 if k == 1 else 1e-3), np.inf))
        P = ca.mtimes(ca.DM(weights).T, ctrl)
        rows.append((along(P), float(length), np.inf))
        return rows

    # ---------------------------------------------------------------- packing
    def pack(self, ctrl: np.ndarray, law: PiecewiseLaw) -> np.ndarray:
        """NLP variables of a trajectory (the law's degree may be lower than d: it is elevated)."""
        if law.n_spans != self.S:
            raise ValueError(f"law has {law.n_spans} spans, the NLP {self.S}")
        B = law.bernstein(self.d)
        parts = [np.asarray(ctrl)[1:-1].T.ravel()] if self.free_geometry else []
        return np.concatenate(parts + [law.h, B[:, 1:-1][np.isnan(self._fixed.T)]])

    def unpack(self, x: np.ndarray, V_fixed: np.ndarray | None = None) -> tuple[np.ndarray, PiecewiseLaw]:
        """Control points (S + 3, 2) and the ``PiecewiseLaw`` of NLP variables."""
        k = 0
        if self.free_geometry:
            V = x[:2 * self.n_free].reshape(2, self.n_free).T
            k = 2 * self.n_free
        else:
            V = V_fixed
        h = x[k:k + self.S]
        inner = self._fixed.T.copy()  # (S, d - 1), span major as the variables
        inner[np.isnan(inner)] = x[k + self.S:]
        law = PiecewiseLaw.from_bernstein(h, np.hstack([np.zeros((self.S, 1)), inner, np.ones((self.S, 1))]))
        sc = self.scene
        return np.vstack([sc.start, V, sc.goal_at(law.T)]), law

    # ---------------------------------------------------------------- the NLP
    def problem(self) -> dict:
        """The NLP as CasADi's ``nlpsol`` takes it: objective w_T T + w_E effort with the weights as
        the last two parameters, and a last row T - T_target whose bounds each call sets."""
        w = ca.MX.sym("w", 2)
        return {"x": self._x, "p": ca.vertcat(self._p, w), "f": w[0] * self._T + w[1] * self._effort,
                "g": ca.vertcat(self._g, self._T - self._p[0])}
