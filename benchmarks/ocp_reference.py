"""An independent optimal-control reference front for a scene (direct multiple shooting, CasADi + IPOPT).

This is a different transcription from the planner's refinement (``wmr_pymoo.refine``, which it
measures and does not call: the planner's run serves only as initial guesses), for the scenes that
have no published reference (the generality scenes of ``benchmarks/scenes/``), and as a check of the
transcription on a shipped app:

* states x, y, theta (rad), v, omega, a = v', alpha = omega' and the running effort, controls the
  jerks v'' and omega'' piecewise constant on N = 150 equal intervals of the free travel time T, one
  RK4 step per interval (multiple shooting: every node's state is a variable); variables scaled by
  the limits;
* limits at every node and, in closed form (exact for piecewise-constant jerk), at every interval's
  middle: 0 <= v <= v_max, a^2 + (v omega)^2 <= a_max^2 (the norm of p''), (v'' - v omega^2)^2 +
  (2 a omega + v alpha)^2 <= j_max^2 (the norm of p''', at both ends of every interval and its
  middle), |tau_r|, |tau_l| <= tau_max with tau = (m r / 2) a +- (r I / (2 b)) alpha (linear in time
  on an interval, so exact at the nodes); the robot's centre inside the workspace box (the planner's
  paths are); the footprint's clearance to every convex piece of every obstacle at the node's time
  (closed forms: disc, box in its frame, convex polygon) at least R plus the re-check's fine-grid
  margin (below, about 1 mm); the speed, p'' and p''' limits with a margin of 0.1 % and the
  clearance with 1 mm more to start (``default_margins``), raised where the re-check fails;
* rest at both ends with zero torque, as the planner's trajectories (v = omega = a = alpha = 0), the
  goal where it is at T; headings only where the scene fixes them; no path parameterization;
* effort = integral of (tau_r^2 + tau_l^2) / tau_max^2 dt as the extra state (exact under RK4: the
  integrand is quadratic in time on an interval).

Dense re-check of every solution (``OCP.check``): the controls are re-simulated with 20 RK4 sub-steps
per interval, and at every fine point the speed (also >= 0, to 1e-7 v_max), the norms of p'' and
p''' (with the jerk of the intervals on both sides), both torques (to 1e-6 relative), the
workspace, the goal (1 mm) and the clearance to every obstacle, moving ones at their position at
that time, by the exact signed distances of ``wmr_pymoo.world.geometry``, with the continuous-time
margin of the fine grid
(R + (dt/2)(v + |v_obs|) + a_max dt^2/8: no contact between fine points either).  Where it fails, the
margin of each limit that failed is raised at the nodes by 1.5 x the excess found and the point is
solved again (up to 4 times), else dropped.  (The earlier version of this script enforced the limits
at the nodes only, with no margin, and checked them between the nodes to 1e-6: the speed bulges
between nodes by up to 0.4 % wherever the speed limit is active, so every fast solution failed the
check and only slow sweep points, with no limit active, survived: the front started at about twice
the real least T.)

Starts: (a) up to 5 members of the planner's refined front of its default run
(``plan(scenario, seed=1)``), spread along it by T: first the least effort at the member's own T (which
must come out no higher than the planner's effort there: the OCP's feasible set contains the
planner's trajectory up to discretization), then the least T from it; (b) the straight line at 1.5
and 3 times distance / v_max; (c) the routes of ``wmr_pymoo.world.routes.find_routes(scene, k=4)``
(distinct homotopy classes), smoothed, at 1.5 times length / v_max plus some turning time.  From
each: the least T, then the least effort at that T.  The sweep: 14 travel times from the least T over
all starts to 2.5 times it; every start's track is carried upward from its own least T (each solve
started from the track's previous point, time-rescaled), and a planner member's track also downward
from the member's own T (another local branch).  Tracks that end on the same least-T trajectory are
swept once.  Last, at each travel time of the planner's front (at or above the least T), the least
effort is solved from the two front points around it (nearest below and above in T), so that the
reference is compared with the planner at equal T without interpolation.  With ``--route-times``
(the narrow-passage scenes), every route is also solved fresh at every sweep time and at the least
T: its polyline smoothed (Gaussian of each ``--route-smoothing`` width, in footprint radii) and
traversed at that T with the rest-to-rest smoothstep, the least effort at that T from it, no track
carried: a slow traversal of a passage may be another local optimum than the fast one carried up.
``--planner-starts 0`` leaves the planner out entirely (no run, no starts, no solves at its times).
The reference front is the non-dominated set of every point that passed the dense re-check: the
best found at each T.  A local method: like the planner's, a better optimum may exist.

Usage::

    python benchmarks/ocp_reference.py benchmarks/scenes/crossing.toml     # writes crossing.csv beside it
    python benchmarks/ocp_reference.py app1 --out /tmp/app1.csv --cache /tmp/plan_app1.npz
    python benchmarks/ocp_reference.py benchmarks/scenes/door_narrow.toml --route-times --route-smoothing 0.5,2 \
        --json benchmarks/results/ocp_reference_door_door_narrow.json     # the narrow-passage scenes

``--free-end-torques`` leaves a and alpha free at both ends (rest only, v = omega = 0: the setting
of ``benchmarks/reference_fronts_ocp/``), to compare with those fronts.  ``--cache`` keeps the
planner's run (front and densely sampled members) in an .npz and reuses it.  Every solve is logged
(start, objective, IPOPT status, iterations, CPU, T, effort, check); at the end
the planner's front is printed beside the reference's least effort at T <= each member's T.
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path
import sys
import time

import casadi as ca
import numpy as np

from wmr_pymoo.output.atomic import write_csv
from wmr_pymoo.indicators import non_dominated_mask
from wmr_pymoo.world.geometry import CircleObstacle, convex_pieces, rectangle_frame
from wmr_pymoo.world.routes import find_routes
from wmr_pymoo.world.scenario import load_scenario

#: Shooting intervals; each is one RK4 step of the free travel time T / N.
N = 150
#: The dense re-check simulates every interval with this many RK4 sub-steps.
SUB = 20
#: Relative tolerance of the dense re-check on the limits (round-off, not a margin).
CHECK_TOL = 1e-6
#: Re-solves with raised margins after a failed dense re-check.
RETRIES = 4
#: Seconds of CPU and iterations one IPOPT call may take (a solve that needs more is failing:
#: an infeasible sweep time of that start, mostly).
MAX_CPU = 30.0
MAX_ITER = 500


def _sdf(ob, px, py, t):
    """Planar signed distance (CasADi) from (px, py) to a disc or convex polygon at its position at time t.

    Written here on purpose, not taken from ``wmr_pymoo.model.physics`` (whose functions the planner's
    NLP and its NumPy model share): the reference's transcription shares no code with the one it
    measures.  Only the dense re-check uses the package's exact NumPy distances (``OCP.check``)."""
    vx, vy = (float(v) for v in ob.velocity)
    if isinstance(ob, CircleObstacle):
        return ca.sqrt((px - ob.center[0] - vx * t) ** 2 + (py - ob.center[1] - vy * t) ** 2 + 1e-14) - ob.radius
    f = rectangle_frame(np.asarray(ob.vertices, float))
    if f is not None:
        w, h, c, a = f
        dx, dy = px - c[0] - vx * t, py - c[1] - vy * t
        qx = ca.fabs(math.cos(a) * dx + math.sin(a) * dy) - w / 2
        qy = ca.fabs(-math.sin(a) * dx + math.cos(a) * dy) - h / 2
        return ca.sqrt(ca.fmax(qx, 0) ** 2 + ca.fmax(qy, 0) ** 2 + 1e-14) + ca.fmin(ca.fmax(qx, qy), 0)
    V = np.asarray(ob.vertices, float)
    side = gap = None
    for i in range(len(V)):
        ax, ay = V[i]
        ex, ey = V[(i + 1) % len(V)] - V[i]
        L2 = ex * ex + ey * ey
        rx, ry = px - vx * t - ax, py - vy * t - ay
        d_line = (rx * ey - ry * ex) / math.sqrt(L2)
        s = ca.fmin(ca.fmax((rx * ex + ry * ey) / L2, 0), 1)
        d_seg = (rx - s * ex) ** 2 + (ry - s * ey) ** 2
        side = d_line if side is None else ca.fmax(side, d_line)
        gap = d_seg if gap is None else ca.fmin(gap, d_seg)
    return ca.if_else(side <= 0, side, ca.sqrt(gap + 1e-14))


def _smoothstep(x):
    """sigma(x) = 35x^4 - 84x^5 + 70x^6 - 20x^7 and its first three derivatives: 0 -> 1 at rest, zero
    acceleration at both ends."""
    x = np.clip(x, 0.0, 1.0)
    return (35 * x**4 - 84 * x**5 + 70 * x**6 - 20 * x**7, 140 * x**3 - 420 * x**4 + 420 * x**5 - 140 * x**6,
            420 * x**2 - 1680 * x**3 + 2100 * x**4 - 840 * x**5)


class Guess:
    """An initial guess on the nodes: states Z (8, N+1), jerks U (2, N), travel time T."""

    def __init__(self, name, Z, U, T):
        self.name, self.Z, self.U, self.T = name, Z, U, float(T)

    def rescaled(self, T):
        """The same path at travel time T: node k keeps its place, speeds scale by T0/T, accelerations
        by (T0/T)^2, jerks by (T0/T)^3 (exact for the kinematics; the effort scales by (T0/T)^3)."""
        q = self.T / T
        Z = self.Z.copy()
        Z[3:5] *= q
        Z[5:7] *= q * q
        Z[7] *= q ** 3
        return Guess(self.name, Z, self.U * q ** 3, T)


def guess_from_samples(name, t, x, y, theta, v, w, a, al, kl, ka, tau_max):
    """A guess from a densely sampled trajectory (arrays over t in [0, T]), resampled onto the nodes:
    states interpolated at the node times, the jerk of interval k the change of a and alpha over it
    divided by its duration (its mean jerk), the effort the running integral of the torques."""
    T = float(t[-1])
    tn = np.linspace(0.0, T, N + 1)
    theta = np.unwrap(theta)
    Z = np.vstack([np.interp(tn, t, f) for f in (x, y, theta, v, w, a, al)])
    q = ((kl * a + ka * al) ** 2 + (kl * a - ka * al) ** 2) / tau_max ** 2
    e = np.concatenate([[0.0], np.cumsum(0.5 * (q[1:] + q[:-1]) * np.diff(t))])
    Z = np.vstack([Z, np.interp(tn, t, e)])
    U = np.diff(Z[5:7], axis=1) / (T / N)
    return Guess(name, Z, U, T)


def straight_guess(scene, T):
    """The straight line from the start to the goal at T (a moving goal's position then), along it a
    rest-to-rest 7th-order smoothstep in time; no turning."""
    p0 = np.asarray(scene.start, float)
    p1 = np.asarray(scene.goal, float) + T * np.asarray(scene.goal_velocity, float)
    d = p1 - p0
    L = float(np.hypot(*d))
    t = np.linspace(0.0, T, 20 * N + 1)
    s0, s1, s2 = _smoothstep(t / T)
    r = scene.robot
    heading = np.full_like(t, math.atan2(d[1], d[0]))
    return guess_from_samples("straight", t, p0[0] + d[0] * s0, p0[1] + d[1] * s0, heading,
                              L * s1 / T, 0 * t, L * s2 / T**2, 0 * t, r.k_linear, r.k_angular, r.tau_max)


def polyline_guess(scene, name, points, T, smooth):
    """A guess along a polyline: resampled by arc length, smoothed (Gaussian of ``smooth`` m) so that it
    turns, traversed with the rest-to-rest smoothstep; heading, omega = kappa s', alpha = kappa' s'^2 +
    kappa s'' from the smoothed curve."""
    P = np.asarray(points, float)
    seg = np.hypot(*np.diff(P, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    M = 4000
    sq = np.linspace(0.0, s[-1], M)
    X, Y = np.interp(sq, s, P[:, 0]), np.interp(sq, s, P[:, 1])
    ds = sq[1] - sq[0]
    k = max(1, int(smooth / ds))
    ker = np.exp(-0.5 * (np.arange(-3 * k, 3 * k + 1) / k) ** 2)
    ker /= ker.sum()
    pad = lambda f: np.concatenate([np.full(3 * k, f[0]), f, np.full(3 * k, f[-1])])
    X, Y = np.convolve(pad(X), ker, "valid"), np.convolve(pad(Y), ker, "valid")
    dX, dY = np.gradient(X), np.gradient(Y)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(X), np.diff(Y)))])
    phi = np.unwrap(np.arctan2(dY, dX))
    kap = np.gradient(phi, arc)
    dkap = np.gradient(kap, arc)
    Ls = arc[-1]
    t = np.linspace(0.0, T, 20 * N + 1)
    s0, s1, s2 = _smoothstep(t / T)
    sp, spp = Ls * s1 / T, Ls * s2 / T**2
    at = lambda f: np.interp(Ls * s0, arc, f)
    kt, dkt = at(kap), at(dkap)
    r = scene.robot
    return guess_from_samples(name, t, at(X), at(Y), at(phi), sp, kt * sp, spp, dkt * sp**2 + kt * spp,
                              r.k_linear, r.k_angular, r.tau_max)


class OCP:
    """The transcription: scaled variables, one IPOPT problem for both objectives (weights are
    parameters, margins and the fixed T enter through the bounds), and the dense re-check."""

    def __init__(self, scene, end_torque=True):
        self.scene = sc = scene
        self.end_torque = end_torque
        r, L = scene.robot, scene.limits
        self.kl, self.ka, self.tau_max = r.k_linear, r.k_angular, r.tau_max
        al_max = r.tau_max / r.k_angular
        self.zs = np.array([1.0, 1.0, 1.0, L.v_max, 0.1, L.a_max, al_max, 1.0])
        self.us = np.array([L.j_max, al_max])
        dist = float(np.hypot(*(np.asarray(sc.goal) - np.asarray(sc.start))))
        self.Ts = max(dist / L.v_max, 1.0) * 2.0
        z = ca.SX.sym("z", 8)  # x y th v w a al e
        u = ca.SX.sym("u", 2)
        dt = ca.SX.sym("dt")
        tq = lambda z: ((self.kl * z[5] + self.ka * z[6]) ** 2 + (self.kl * z[5] - self.ka * z[6]) ** 2) / r.tau_max ** 2
        f = lambda z, u: ca.vertcat(z[3] * ca.cos(z[2]), z[3] * ca.sin(z[2]), z[4], z[5], z[6], u[0], u[1], tq(z))
        k1 = f(z, u); k2 = f(z + dt / 2 * k1, u); k3 = f(z + dt / 2 * k2, u); k4 = f(z + dt * k3, u)
        self.step = ca.Function("step", [z, u, dt], [z + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])
        nz, nu = 8 * (N + 1), 2 * N
        self.nz, self.nu = nz, nu
        wv = ca.SX.sym("w", nz + nu + 1)
        Z = ca.diag(ca.DM(self.zs)) @ ca.reshape(wv[:nz], 8, N + 1)
        U = ca.diag(ca.DM(self.us)) @ ca.reshape(wv[nz:nz + nu], 2, N)
        T = wv[-1] * self.Ts
        h = T / N
        p = ca.SX.sym("p", 3)  # weight of T, weight of effort, effort scale
        g, self.groups = [], {}

        def add(name, expr):
            expr = ca.vec(expr)
            self.groups.setdefault(name, []).append((sum(int(x.numel()) for x in g), int(expr.numel())))
            g.append(expr)

        stepN = self.step.map(N)
        add("dyn", ca.diag(ca.DM(1.0 / self.zs)) @ (Z[:, 1:] - stepN(Z[:, :N], U, h)))
        gv = np.asarray(sc.goal_velocity, float)
        if np.any(gv):
            end = ca.DM(np.asarray(sc.goal, float)) + T * ca.DM(gv)
            add("goal", Z[0:2, N] - end)
        if sc.start_heading is not None:
            add("heading", ca.vertcat(ca.sin(Z[2, 0] - sc.start_heading), ca.cos(Z[2, 0] - sc.start_heading) - 1))
        if sc.goal_heading is not None:
            add("heading", ca.vertcat(ca.sin(Z[2, N] - sc.goal_heading), ca.cos(Z[2, N] - sc.goal_heading) - 1))
        v, w, a, al = Z[3, :], Z[4, :], Z[5, :], Z[6, :]
        add("acc", (a ** 2 + (v * w) ** 2) / L.a_max ** 2)
        jv, jw = U[0, :], U[1, :]
        for lo, hi in ((0, N), (1, N + 1)):  # the jerk just after node k and just before node k + 1
            vv, ww, aa, ll = v[lo:hi], w[lo:hi], a[lo:hi], al[lo:hi]
            add("jerk", ((jv - vv * ww ** 2) ** 2 + (2 * aa * ww + vv * ll) ** 2) / L.j_max ** 2)
        # mid-interval values, exact for piecewise-constant jerk (a, alpha linear; v, omega quadratic)
        vm = v[:N] + a[:N] * h / 2 + jv * h * h / 8
        wm = w[:N] + al[:N] * h / 2 + jw * h * h / 8
        am, lm = a[:N] + jv * h / 2, al[:N] + jw * h / 2
        add("vmid", vm / L.v_max)
        add("acc", (am ** 2 + (vm * wm) ** 2) / L.a_max ** 2)
        add("jerk", ((jv - vm * wm ** 2) ** 2 + (2 * am * wm + vm * lm) ** 2) / L.j_max ** 2)
        add("torque", (self.kl * a + self.ka * al) / r.tau_max)
        add("torque", (self.kl * a - self.ka * al) / r.tau_max)
        self.pieces = list(convex_pieces(sc.obstacles))
        d_sub = h / SUB
        for ob in self.pieces:
            speed = float(np.linalg.norm(ob.velocity))
            rows = []
            for k in range(N + 1):
                # the fine re-check's own continuous-time margin at this node (about 1 mm)
                need = r.radius + 0.5 * d_sub * (v[k] + speed) + L.a_max * d_sub ** 2 / 8
                rows.append(_sdf(ob, Z[0, k], Z[1, k], k * h) - need)
            add("clear", ca.vertcat(*rows))
        self.g = ca.vertcat(*g)
        self.ng = int(self.g.numel())
        obj = p[0] * T / self.Ts + p[1] * Z[7, N] / p[2] + 1e-6 * p[0] * Z[7, N]
        nlp = {"x": wv, "f": obj, "g": self.g, "p": p}
        base = {"print_level": 0, "sb": "yes", "max_iter": MAX_ITER, "tol": 1e-8, "acceptable_tol": 1e-6,
                "max_cpu_time": MAX_CPU, "mu_strategy": "adaptive"}
        self.cold = ca.nlpsol("cold", "ipopt", nlp, {"print_time": 0, "ipopt": base})
        warm = dict(base, warm_start_init_point="yes", mu_init=1e-5, warm_start_bound_push=1e-6,
                    warm_start_mult_bound_push=1e-6, warm_start_slack_bound_push=1e-6)
        self.warm = ca.nlpsol("warm", "ipopt", nlp, {"print_time": 0, "ipopt": warm})
        self.gfun = ca.Function("g", [wv], [self.g])

    # -- packing ---------------------------------------------------------------------------------
    def pack(self, G):
        return np.concatenate([(G.Z / self.zs[:, None]).ravel(order="F"), (G.U / self.us[:, None]).ravel(order="F"),
                               [G.T / self.Ts]])

    def unpack(self, x, name):
        x = np.asarray(x, float).ravel()
        Z = x[:self.nz].reshape(8, N + 1, order="F") * self.zs[:, None]
        U = x[self.nz:self.nz + self.nu].reshape(2, N, order="F") * self.us[:, None]
        return Guess(name, Z, U, x[-1] * self.Ts)

    def bounds(self, T_fixed, margins):
        sc, L = self.scene, self.scene.limits
        lbz = np.full((8, N + 1), -np.inf)
        ubz = np.full((8, N + 1), np.inf)
        x0, x1, y0, y1 = sc.workspace
        m = margins["ws"]
        lbz[0], ubz[0], lbz[1], ubz[1] = x0 + m, x1 - m, y0 + m, y1 - m
        lbz[3], ubz[3] = L.v_max * margins["v0"], L.v_max * (1 - margins["v"])
        lbz[:, 0] = ubz[:, 0] = 0.0
        lbz[2, 0], ubz[2, 0] = -np.inf, np.inf
        if not self.end_torque:  # at rest, accelerating (a, alpha free at both ends)
            lbz[5:7, 0], ubz[5:7, 0] = -np.inf, np.inf
        lbz[0, 0] = ubz[0, 0] = sc.start[0]
        lbz[1, 0] = ubz[1, 0] = sc.start[1]
        lbz[3:7 if self.end_torque else 5, N] = ubz[3:7 if self.end_torque else 5, N] = 0.0
        if not np.any(sc.goal_velocity):
            lbz[0, N] = ubz[0, N] = sc.goal[0]
            lbz[1, N] = ubz[1, N] = sc.goal[1]
        lbz /= self.zs[:, None]
        ubz /= self.zs[:, None]
        lbu, ubu = np.full(self.nu, -np.inf), np.full(self.nu, np.inf)
        if T_fixed is None:
            lt, ut = 1e-2, 1e4
        else:
            lt = ut = T_fixed
        lbx = np.concatenate([lbz.ravel(order="F"), lbu, [lt / self.Ts]])
        ubx = np.concatenate([ubz.ravel(order="F"), ubu, [ut / self.Ts]])
        lbg, ubg = np.zeros(self.ng), np.zeros(self.ng)
        for name, parts in self.groups.items():
            for off, n in parts:
                sl = slice(off, off + n)
                if name == "acc":
                    lbg[sl], ubg[sl] = -np.inf, (1 - margins["a"]) ** 2
                elif name == "jerk":
                    lbg[sl], ubg[sl] = -np.inf, (1 - margins["j"]) ** 2
                elif name == "torque":
                    lbg[sl], ubg[sl] = -(1 - margins["tau"]), 1 - margins["tau"]
                elif name == "vmid":
                    lbg[sl], ubg[sl] = margins["v0"], 1 - margins["v"]
                elif name == "clear":
                    lbg[sl], ubg[sl] = margins["c"], np.inf
        return lbx, ubx, lbg, ubg

    def solve(self, G, T_fixed=None, margins=None, lam=None, e_scale=None):
        """One IPOPT solve from guess G: least T (T_fixed None) or least effort at T_fixed.
        Returns (Guess or None, status, iterations, lam, cpu s)."""
        margins = margins or default_margins()
        lbx, ubx, lbg, ubg = self.bounds(T_fixed, margins)
        x0 = np.clip(self.pack(G), lbx, ubx)
        es = e_scale or max(float(G.Z[7, -1]), 1e-4)
        pv = [1.0, 0.0, 1.0] if T_fixed is None else [0.0, 1.0, es]
        args = dict(x0=x0, p=pv, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
        solver = self.cold
        if lam is not None:
            args.update(lam_x0=lam[0], lam_g0=lam[1])
            solver = self.warm
        c0 = time.process_time()
        res = solver(**args)
        st = solver.stats()
        status = st["return_status"]
        xs = np.array(res["x"]).ravel()
        ok = status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
        if not ok:
            gv = np.array(self.gfun(xs)).ravel()
            viol = max(np.max(np.maximum(lbg - gv, 0), initial=0), np.max(np.maximum(gv - ubg, 0), initial=0))
            ok = viol < 1e-7 and status in ("Maximum_Iterations_Exceeded", "Maximum_CpuTime_Exceeded",
                                            "Search_Direction_Becomes_Too_Small", "Restoration_Failed")
        cpu = time.process_time() - c0
        if not ok:
            return None, status, st.get("iter_count", -1), None, cpu
        return (self.unpack(xs, G.name), status, st.get("iter_count", -1),
                (np.array(res["lam_x"]).ravel(), np.array(res["lam_g"]).ravel()), cpu)

    def check(self, G):
        """Re-simulate the controls with SUB RK4 sub-steps per interval; every limit at every fine
        point (jerk on both sides of every fine point), the workspace, the goal, and the clearance to
        every obstacle (its exact signed distance from wmr_pymoo.world.geometry, at its position at that
        time) with the fine grid's continuous-time margin.  Returns (ok, effort, excess by limit)."""
        sc, r, L = self.scene, self.scene.robot, self.scene.limits
        Z, U, T = G.Z, G.U, G.T
        dt = T / (N * SUB)
        Zs = np.repeat(Z[:, :N], SUB, axis=1)
        Us = np.repeat(U, SUB, axis=1)
        # vectorized sub-stepping: SUB sequential steps over all intervals at once
        zc = Z[:, :N].copy()
        rows = [zc]
        step = self.step.map(N)
        for _ in range(SUB):
            zc = np.array(step(zc, U, dt))
            rows.append(zc)
        A = np.stack(rows, axis=2)  # (8, N, SUB+1)
        drift = np.max(np.abs(A[:, :, -1] - Z[:, 1:])[:7] / self.zs[:7, None])
        inner = A[:, :, :SUB].reshape(8, N * SUB)
        X = np.concatenate([inner, A[:, -1:, -1]], axis=1)
        t = np.arange(X.shape[1]) * dt
        x, y, th, v, w, a, al, e = X
        jv = np.repeat(U[0], SUB)
        jw = np.repeat(U[1], SUB)
        jerk = np.maximum(np.hypot(jv - v[:-1] * w[:-1] ** 2, 2 * a[:-1] * w[:-1] + v[:-1] * al[:-1]),
                          np.hypot(jv - v[1:] * w[1:] ** 2, 2 * a[1:] * w[1:] + v[1:] * al[1:]))
        ex = {"v": v.max() / L.v_max - 1, "a": np.sqrt(a ** 2 + (v * w) ** 2).max() / L.a_max - 1,
              "j": jerk.max() / L.j_max - 1,
              "tau": max(np.abs(self.kl * a + self.ka * al).max(), np.abs(self.kl * a - self.ka * al).max()) / r.tau_max - 1}
        ok = all(val <= CHECK_TOL for val in ex.values())
        ex["v0"] = -v.min() / L.v_max  # reversing
        x0, x1, y0, y1 = sc.workspace
        ex["ws"] = max(x0 - x.min(), x.max() - x1, y0 - y.min(), y.max() - y1)
        end = np.asarray(sc.goal) + T * np.asarray(sc.goal_velocity)
        ex["end"] = float(np.hypot(x[-1] - end[0], y[-1] - end[1]))
        ex["drift"] = float(drift)
        ok = ok and all(ex[k] <= _TOL[k] for k in ("v0", "ws", "end", "drift"))
        short = 0.0
        for ob in sc.obstacles:
            speed = float(np.linalg.norm(ob.velocity))
            d = ob.signed_distance(np.column_stack([x, y]) - t[:, None] * np.asarray(ob.velocity))
            need = r.radius + 0.5 * dt * (v + speed) + L.a_max * dt ** 2 / 8
            short = max(short, float(np.max(need - d)))
        ex["c"] = short
        ok = ok and short <= 1e-9
        return bool(ok), float(e[-1]), ex


def default_margins():
    """Margins the OCP keeps at its nodes (fractions of a limit; the clearance in m, ``v0`` the least
    speed over v_max), raised where the dense re-check finds an excess between the nodes."""
    return {"v": 1e-3, "a": 1e-3, "j": 1e-3, "tau": 0.0, "c": 1e-3, "v0": 0.0, "ws": 1e-6}


#: What the dense re-check lets pass per quantity (relative excess; m for the clearance, the
#: workspace and the end).
_TOL = {"c": 1e-9, "v0": 1e-7, "ws": 1e-9, "end": 1e-3, "drift": 1e-4}


class Track:
    """One start carried along the sweep: its last solution, multipliers and margins."""

    def __init__(self, name, guess):
        self.name, self.guess, self.lam, self.margins = name, guess, None, default_margins()
        self.anchor = self.reproduced = None
        self.Tmin = None


def solve_checked(ocp, track, G, T_fixed, log, lam=None):
    """Solve, re-check densely, raise the margins of what failed and solve again (RETRIES times).
    Returns (Guess, effort) of a checked point, or None."""
    kind = "minT" if T_fixed is None else f"minE@{T_fixed:.4f}"
    margins = dict(track.margins)
    for attempt in range(RETRIES + 1):
        sol, status, it, lam_out, cpu = ocp.solve(G, T_fixed, margins, lam)
        if sol is None and lam is not None:  # a warm start that failed: once more cold from the same point
            sol, status, it, lam_out, cpu2 = ocp.solve(G, T_fixed, margins, None)
            cpu += cpu2
        if sol is None:
            log(f"  [{track.name}] {kind}: {status} after {it} it ({cpu:.1f} s) -> no point")
            return None
        ok, e, ex = ocp.check(sol)
        log(f"  [{track.name}] {kind}: {status} {it} it {cpu:.1f} s  T={sol.T:.4f} effort={e:.6g} "
            f"check={'ok' if ok else 'FAIL ' + ', '.join(f'{k} {v:+.2e}' for k, v in ex.items() if v > _TOL.get(k, CHECK_TOL))}")
        if ok:
            track.margins = margins
            return sol, e, lam_out
        bad = [k for k, val in ex.items() if val > _TOL.get(k, CHECK_TOL)]
        if not set(bad) <= set(margins):
            return None  # the end, the workspace or the integration: no margin to raise
        for k in bad:
            margins[k] = margins[k] + 1.5 * ex[k] + (1e-4 if k != "c" else 2e-4)
        G, lam = sol, lam_out
    return None


def planner_guesses(scene, planned_samples, k):
    """Up to k members of the planner's front, spread along it (by T), as guesses."""
    n = len(planned_samples)
    idx = sorted(set(int(round(i)) for i in np.linspace(0, n - 1, min(k, n)))) if n else []
    r = scene.robot
    out = []
    for i in idx:
        t, x, y, th, v, w, a, al = planned_samples[i][:8]
        out.append((i, guess_from_samples(f"planner#{i}", t, x, y, th, v, w, a, al, r.k_linear, r.k_angular, r.tau_max)))
    return out


def planner_front(scenario, cache=None):
    """The planner's default run (``plan(scenario, seed=1)``): its front F and each member sampled
    densely (t, x, y, theta, v, omega, vdot, omegadot), optionally cached in an .npz file."""
    if cache and Path(cache).exists():
        d = np.load(cache)
        F = d["F"]
        return F, [d[f"s{i}"] for i in range(len(F))], float(d["cpu"]) if "cpu" in d else float("nan")
    from wmr_pymoo.planner import plan
    c0 = time.process_time()
    planned = plan(scenario, seed=1)
    cpu = time.process_time() - c0
    samples = []
    for tr in planned.trajectories:
        t = np.linspace(0.0, tr.T, 20 * N + 1)
        s = tr(t)
        samples.append(np.vstack([t, s.x, s.y, s.theta, s.v, s.omega, s.vdot, s.omegadot]))
    F = np.asarray(planned.F, float).reshape(-1, 2)
    if cache:
        np.savez(cache, F=F, cpu=cpu, **{f"s{i}": s for i, s in enumerate(samples)})
    return F, samples, cpu


def reference_front(scenario, span=2.5, points=15, n_planner=5, n_routes=4, straight=(1.5, 3.0), cache=None,
                    at_planner_times=True, end_torque=True, route_times=False, route_smoothing=(1.0,), log=print):
    """(front (n, 2), every checked point (m, 3) with the track index, facts)."""
    scene = load_scenario(scenario)
    F_plan, samples, plan_cpu = planner_front(scenario, cache) if n_planner or at_planner_times else (
        np.zeros((0, 2)), [], 0.0)
    c0 = time.process_time()
    ocp = OCP(scene, end_torque=end_torque)
    log(f"{scene.name}: {ocp.ng} constraints, {len(ocp.pieces)} obstacle pieces; planner front {len(F_plan)} "
        f"members, min T {F_plan[:, 0].min() if len(F_plan) else float('nan'):.4f}")
    L = scene.limits
    dist = float(np.hypot(*(np.asarray(scene.goal) - np.asarray(scene.start))))
    starts = []
    for i, G in planner_guesses(scene, samples, n_planner):
        starts.append((G, float(F_plan[i, 0]), float(F_plan[i, 1])))
    for f in straight:
        starts.append((straight_guess(scene, f * dist / L.v_max), None, None))
        starts[-1][0].name = f"straight x{f}"
    routes = find_routes(scene, k=n_routes) if n_routes else ()
    for j, rt in enumerate(routes):
        # 1.5 x its length at full speed, plus turning 1 rad per bend at the largest angular acceleration
        Tg = 1.5 * rt.length / L.v_max + 2 * math.sqrt(max(rt.bends, 1) * scene.robot.k_angular / scene.robot.tau_max)
        starts.append((polyline_guess(scene, f"route{j}", rt.points, Tg, 2 * scene.robot.radius), None, None))
    log(f"  {len(routes)} routes: " + ", ".join(f"{rt.length:.3f} m / {rt.bends} bends" for rt in routes))
    tracks, found = [], []
    for G, Tp, Ep in starts:
        tr = Track(G.name, G)
        first = None
        if Tp is not None:  # reproduce the planner's member first: least effort at its own T
            first = solve_checked(ocp, tr, G, Tp, log)
            if first is not None:
                found.append((first[0].T, first[1], len(tracks), first[0]))
                tr.anchor = (first[0], first[2], dict(tr.margins))
                tr.reproduced = (Tp, Ep, first[1])
                log(f"  [{tr.name}] planner T={Tp:.4f} effort={Ep:.6g}; OCP at that T: effort {first[1]:.6g} "
                    f"({first[1] / Ep:.4f} x)")
        r = solve_checked(ocp, tr, first[0] if first else G, None, log)
        if r is None and first is None:  # least effort at the guess's own T, then the least T from it
            first = solve_checked(ocp, tr, G, G.T, log)
            if first is not None:
                found.append((first[0].T, first[1], len(tracks), first[0]))
                r = solve_checked(ocp, tr, first[0], None, log)
        if r is None and first is None:
            log(f"  [{tr.name}] no feasible point: dropped")
            continue
        best = r if r is not None else first
        if r is not None:  # the least effort at the least T (the min-T problem leaves it nearly free)
            r2 = solve_checked(ocp, tr, r[0], r[0].T, log)
            if r2 is not None:
                best = r2
        tr.guess, tr.lam = best[0], best[2]
        tr.Tmin = best[0].T
        found.append((best[0].T, best[1], len(tracks), best[0]))
        tracks.append(tr)
    if not tracks:
        return np.zeros((0, 2)), np.zeros((0, 3)), {"cpu": time.process_time() - c0, "plan_cpu": plan_cpu,
                                                     "plan_F": F_plan, "tracks": []}
    T0 = min(tr.Tmin for tr in tracks)
    grid = T0 * np.linspace(1.0, span, points)[1:]
    log(f"  least T over {len(tracks)} tracks: {T0:.4f}; sweep {grid[0]:.3f} ... {grid[-1]:.3f}")
    kept = []  # tracks that ended on the same trajectory are swept once
    for tr in sorted(tracks, key=lambda t: t.Tmin):
        if tr.anchor is None and any(abs(tr.Tmin - o.Tmin) < 1e-4 * o.Tmin
                                     and np.max(np.hypot(*(tr.guess.Z[:2] - o.guess.Z[:2]))) < 0.02 for o in kept):
            log(f"  [{tr.name}] same trajectory as another track: merged")
            continue
        kept.append(tr)

    def carry(tr, Tj, state):
        G, _, margins = state
        tr.margins = margins
        r = solve_checked(ocp, tr, G.rescaled(Tj), Tj, log)
        if r is None:
            return None
        found.append((Tj, r[1], tracks.index(tr), r[0]))
        return r[0], r[2], dict(tr.margins)

    # upward from each track's least T
    for tr in kept:
        state, fails = (tr.guess, tr.lam, dict(tr.margins)), 0
        for Tj in grid:
            if Tj <= tr.Tmin * (1 + 1e-9):
                continue
            nxt = carry(tr, Tj, state)
            fails = 0 if nxt else fails + 1
            state = nxt or state
            if fails >= 2:
                break
    # downward from each planner member's own T (another local branch between the least T and it)
    for tr in kept:
        if tr.anchor is None:
            continue
        state, fails = tr.anchor, 0
        for Tj in grid[::-1]:
            if Tj >= state[0].T * (1 - 1e-9):
                continue
            nxt = carry(tr, Tj, state)
            if nxt is None:
                break
            state = nxt
    # at each of the planner's travel times: the least effort from the two front points around it
    if at_planner_times:
        done = np.array([f[0] for f in found])
        for Tp in np.unique(F_plan[:, 0]):
            if Tp < T0 or np.any(np.abs(done - Tp) <= 1e-6 * Tp):
                continue
            Fc = np.array([f[:2] for f in found])
            nd = np.flatnonzero(non_dominated_mask(Fc))
            below = [i for i in nd if Fc[i, 0] < Tp]
            above = [i for i in nd if Fc[i, 0] > Tp]
            picks = ([max(below, key=lambda i: Fc[i, 0])] if below else []) + \
                    ([min(above, key=lambda i: Fc[i, 0])] if above else [])
            for i in picks:
                tr = tracks[found[i][2]]
                tr.margins = default_margins()
                r = solve_checked(ocp, tr, found[i][3].rescaled(Tp), Tp, log)
                if r is not None:
                    found.append((Tp, r[1], found[i][2], r[0]))
    # from the routes, fresh at every sweep time: each route's polyline smoothed and traversed at T
    # (no carrying), least effort at that T; through a narrow passage the continuation of a track
    # from its least T may stay on a fast shape while a slow traversal is another local optimum
    if route_times:
        for j, rt in enumerate(routes):
            tr = Track(f"route{j} fresh", None)
            tracks.append(tr)
            for Tj in np.concatenate([[T0 * (1 + 1e-3)], grid]):
                for smooth in route_smoothing:
                    tr.margins = default_margins()
                    G = polyline_guess(scene, f"route{j}@{Tj:.3f}", rt.points, Tj, smooth * scene.robot.radius)
                    r = solve_checked(ocp, tr, G, Tj, log)
                    if r is not None:
                        found.append((Tj, r[1], len(tracks) - 1, r[0]))
    P = np.array([f[:3] for f in found]).reshape(-1, 3)
    F = P[:, :2]
    front = F[non_dominated_mask(F)]
    front = front[np.argsort(front[:, 0])]
    keep = np.ones(len(front), bool)  # the same least T reached from two starts: one point
    keep[1:] = np.diff(front[:, 0]) > 1e-5 * front[1:, 0]
    front = front[keep]
    reproduced = [t.reproduced for t in tracks if t.reproduced is not None]
    return front, P, {"cpu": time.process_time() - c0, "plan_cpu": plan_cpu, "tracks": [t.name for t in tracks],
                      "plan_F": F_plan, "reproduced": reproduced}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", help="scenario file or shipped name (app1 ...)")
    ap.add_argument("--out", help="CSV to write (default: the scenario file's name with .csv)")
    ap.add_argument("--cache", help="keep the planner's run in this .npz (reused when it exists)")
    ap.add_argument("--points", type=int, default=15)
    ap.add_argument("--span", type=float, default=2.5)
    ap.add_argument("--planner-starts", type=int, default=5)
    ap.add_argument("--routes", type=int, default=4)
    ap.add_argument("--route-times", action="store_true",
                    help="also solve the least effort at every sweep time fresh from each route (narrow passages)")
    ap.add_argument("--route-smoothing", default="1",
                    help="with --route-times: the routes' smoothing widths in footprint radii, comma-separated")
    ap.add_argument("--json", help="also write the facts of the run (command, CPU, tracks, front) to this JSON file")
    ap.add_argument("--free-end-torques", action="store_true",
                    help="rest at both ends but a, alpha free there (the setting of reference_fronts_ocp/)")
    args = ap.parse_args(argv)
    front, P, facts = reference_front(args.scenario, span=args.span, points=args.points,
                                      n_planner=args.planner_starts, n_routes=args.routes, cache=args.cache,
                                      end_torque=not args.free_end_torques, route_times=args.route_times,
                                      route_smoothing=tuple(float(x) for x in args.route_smoothing.split(",")),
                                      at_planner_times=args.planner_starts > 0)
    out = Path(args.out) if args.out else Path(args.scenario).with_suffix(".csv")
    write_csv(out, ["T", "effort"], front)
    print(f"wrote {out} ({len(front)} points of {len(P)} checked; OCP CPU {facts['cpu']:.1f} s, planner CPU "
          f"{facts['plan_cpu']:.1f} s)")
    if args.json:
        from wmr_pymoo.output.atomic import write_json
        write_json(args.json, {"command": "python benchmarks/ocp_reference.py " + " ".join(argv if argv is not None else sys.argv[1:]),
                               "cpu": facts["cpu"], "plan_cpu": facts["plan_cpu"], "tracks": facts["tracks"],
                               "n_checked": len(P), "front": front.tolist(),
                               "checked": P.tolist()})
    Fp = facts.get("plan_F")
    if Fp is not None and len(Fp) and len(front):
        print(f"min T: reference {front[0, 0]:.4f}, planner {Fp[:, 0].min():.4f}")
        for Tp, Ep in Fp[np.argsort(Fp[:, 0])]:
            att = front[front[:, 0] <= Tp * (1 + 1e-9), 1]
            print(f"  planner T={Tp:.4f} effort={Ep:.6g}  reference least effort at T<=that: "
                  f"{att.min() if len(att) else float('nan'):.6g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
