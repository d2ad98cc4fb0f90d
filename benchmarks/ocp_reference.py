"""An independent optimal-control reference front for a scene (direct multiple shooting, CasADi + IPOPT).

This is a different transcription from the planner's refinement (``wmr_pymoo.refine``), used to
measure how near the planner's fronts come to the optimum on scenes that have no published
reference (the generality scenes of ``benchmarks/scenes/``):

* states x, y, theta (rad), v, omega, a = v', alpha = omega' (the unicycle of the paper's Table III
  robot with its accelerations), controls the jerks v'' and omega'' piecewise constant on N = 150
  equal intervals of the free travel time T, one RK4 step per interval;
* at every node: 0 <= v <= v_max, a^2 + (v omega)^2 <= a_max^2 (|p''|), (v'' - v omega^2)^2 +
  (2 a omega + v alpha)^2 <= j_max^2 (|p'''|), |tau_r|, |tau_l| <= tau_max with
  tau = (m r / 2) a +- (r I / (2 b)) alpha, and the footprint's clearance to every obstacle at the
  node's time (convex pieces, closed forms) at least R plus what the robot and the obstacle can
  cover in half an interval;
* rest at both ends with zero torque, as the planner's trajectories (v = omega = a = alpha = 0), the
  goal where it is at T; no path parameterization, no segment structure, free heading everywhere;
* effort = integral of (tau_r^2 + tau_l^2) / tau_max^2 as an extra RK4 state.

Starts: the planner's own refined front members and the straight line (each resampled onto the
nodes); the least T from each, then an epsilon-constraint sweep of 15 travel times from the least T
to 2.5 times it, warm-started along each start.  Every point is re-simulated on a 20x finer RK4 grid
and re-checked against the limits and the clearance; the reference front is the non-dominated set of
the points that pass.  A local method: like the planner's, a better optimum may exist.

Usage::

    python benchmarks/ocp_reference.py benchmarks/scenes/corridor.toml     # writes corridor.csv beside it
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path
import sys

import casadi as ca
import numpy as np

from wmr_pymoo.export import write_csv
from wmr_pymoo.indicators import non_dominated_mask
from wmr_pymoo.planner import plan
from wmr_pymoo.world.geometry import CircleObstacle, rectangle_frame
from wmr_pymoo.world.scenario import load_scenario

N = 150


def _pieces(obstacles):
    out = []
    for ob in obstacles:
        parts = getattr(ob, "parts", None)
        if ob.kind == "circle" or not parts or len(parts) == 1:
            out.append(ob)
        else:
            from wmr_pymoo.world.geometry import PolygonObstacle
            out += [PolygonObstacle(f"{ob.name}/{k}", np.asarray(p, float), ob.velocity) for k, p in enumerate(parts)]
    return out


def _sdf(ob, px, py, t):
    vx, vy = (float(v) for v in ob.velocity)
    if isinstance(ob, CircleObstacle):
        return ca.sqrt((px - ob.center[0] - vx * t) ** 2 + (py - ob.center[1] - vy * t) ** 2 + 1e-14) - ob.radius
    f = rectangle_frame(ob.vertices)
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


class OCP:
    def __init__(self, scene):
        self.scene = scene
        r, L = scene.robot, scene.limits
        self.kl, self.ka = r.k_linear, r.k_angular
        z = ca.SX.sym("z", 8)  # x y th v w a al e
        u = ca.SX.sym("u", 2)
        tq = lambda z: ((self.kl * z[5] + self.ka * z[6]) ** 2 + (self.kl * z[5] - self.ka * z[6]) ** 2) / r.tau_max ** 2
        f = lambda z, u: ca.vertcat(z[3] * ca.cos(z[2]), z[3] * ca.sin(z[2]), z[4], z[5], z[6], u[0], u[1], tq(z))
        dt = ca.SX.sym("dt")
        k1 = f(z, u); k2 = f(z + dt / 2 * k1, u); k3 = f(z + dt / 2 * k2, u); k4 = f(z + dt * k3, u)
        self.step = ca.Function("step", [z, u, dt], [z + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])
        opti = ca.Opti()
        Z = opti.variable(8, N + 1)
        U = opti.variable(2, N)
        T = opti.variable()
        mode = opti.parameter()  # 0: min T, 1: min effort at T = Tp
        Tp = opti.parameter()
        h = T / N
        opti.subject_to(opti.bounded(1e-2, T, 1e4))
        for k in range(N):
            opti.subject_to(Z[:, k + 1] == self.step(Z[:, k], U[:, k], h))
        sx, sy = scene.start
        opti.subject_to(Z[0, 0] == sx); opti.subject_to(Z[1, 0] == sy)
        opti.subject_to(Z[3:7, 0] == 0); opti.subject_to(Z[7, 0] == 0)
        g = ca.DM(scene.goal) + T * ca.DM(scene.goal_velocity)
        opti.subject_to(Z[0, N] == g[0]); opti.subject_to(Z[1, N] == g[1]); opti.subject_to(Z[3:7, N] == 0)
        v, w, a, al = Z[3, :], Z[4, :], Z[5, :], Z[6, :]
        opti.subject_to(opti.bounded(0, v, L.v_max))
        opti.subject_to(a ** 2 + (v * w) ** 2 <= L.a_max ** 2)
        jv, jw = U[0, :], U[1, :]
        opti.subject_to((jv - v[:N] * w[:N] ** 2) ** 2 + (2 * a[:N] * w[:N] + v[:N] * al[:N]) ** 2 <= L.j_max ** 2)
        opti.subject_to(opti.bounded(-r.tau_max, self.kl * a + self.ka * al, r.tau_max))
        opti.subject_to(opti.bounded(-r.tau_max, self.kl * a - self.ka * al, r.tau_max))
        for ob in _pieces(scene.obstacles):
            speed = float(np.linalg.norm(ob.velocity))
            for k in range(N + 1):
                need = r.radius + 0.5 * h * (L.v_max + speed) + L.a_max * h * h / 8
                opti.subject_to(_sdf(ob, Z[0, k], Z[1, k], k * h) >= need)
        opti.subject_to((1 - mode) * 0 + mode * (T - Tp) == 0)
        opti.minimize((1 - mode) * T + mode * Z[7, N] + 1e-6 * (1 - mode) * Z[7, N])
        opti.solver("ipopt", {"print_time": 0, "expand": True}, {"print_level": 0, "sb": "yes", "max_iter": 1500,
                                                                  "tol": 1e-7})
        self.opti, self.Z, self.U, self.T, self.mode, self.Tp = opti, Z, U, T, mode, Tp

    def warm_from(self, traj):
        t = np.linspace(0, traj.T, N + 1)
        s = traj(t)
        Z = np.vstack([s.x, s.y, s.theta, s.v, s.omega, s.vdot, s.omegadot, np.zeros(N + 1)])
        dt = traj.T / N
        U = np.vstack([np.diff(s.vdot) / dt, np.diff(s.omegadot) / dt])
        return Z, U, traj.T

    def solve(self, Z0, U0, T0, Tp=None):
        o = self.opti
        o.set_initial(self.Z, Z0); o.set_initial(self.U, U0); o.set_initial(self.T, T0)
        o.set_value(self.mode, 0 if Tp is None else 1); o.set_value(self.Tp, T0 if Tp is None else Tp)
        try:
            sol = o.solve()
        except RuntimeError:
            return None
        return np.array(sol.value(self.Z)), np.array(sol.value(self.U)), float(sol.value(self.T))

    def check(self, Z, U, T, sub=20):
        """Re-simulate with RK4 on a 20x finer grid; the limits and clearance there; (ok, effort)."""
        sc, r, L = self.scene, self.scene.robot, self.scene.limits
        dt = T / (N * sub)
        z = Z[:, 0].copy()
        rows = [z]
        for k in range(N):
            for _ in range(sub):
                z = np.array(self.step(z, U[:, k], dt)).ravel()
                rows.append(z)
        A = np.array(rows)
        t = np.arange(len(A)) * dt
        x, y, th, v, w, a, al, e = A.T
        jv, jw = np.repeat(U[0], sub), np.repeat(U[1], sub)
        jerk = np.hypot(jv - v[:-1] * w[:-1] ** 2, 2 * a[:-1] * w[:-1] + v[:-1] * al[:-1])
        tol = 1.0 + 1e-6
        ok = (v.max() <= L.v_max * tol and v.min() >= -1e-9 and np.sqrt(a ** 2 + (v * w) ** 2).max() <= L.a_max * tol
              and jerk.max() <= L.j_max * tol
              and max(np.abs(self.kl * a + self.ka * al).max(), np.abs(self.kl * a - self.ka * al).max()) <= r.tau_max * tol)
        end = sc.goal + T * sc.goal_velocity
        ok = ok and np.hypot(x[-1] - end[0], y[-1] - end[1]) < 1e-3
        for ob in sc.obstacles:
            d = ob.signed_distance(np.column_stack([x, y]) - t[:, None] * ob.velocity) - r.radius
            ok = ok and d.min() >= -1e-6
        return bool(ok), float(e[-1])


def reference_front(scenario, span: float = 2.5, points: int = 15) -> np.ndarray:
    scene = load_scenario(scenario)
    planned = plan(scenario, seed=1, refine="full")
    ocp = OCP(scene)
    starts = [ocp.warm_from(t) for t in (planned.trajectories[0], planned.trajectories[len(planned.trajectories) // 2])]
    found = []
    for Z0, U0, T0 in starts:
        r = ocp.solve(Z0, U0, T0)
        if r is None:
            continue
        Z, U, Tmin = r
        ok, e = ocp.check(Z, U, Tmin)
        if ok:
            found.append((Tmin, e))
        for Tj in Tmin * np.linspace(1.0, span, points)[1:]:
            r2 = ocp.solve(Z, U, Tj, Tp=Tj)
            if r2 is None:
                continue
            Z, U, _ = r2
            ok, e = ocp.check(Z, U, Tj)
            if ok:
                found.append((Tj, e))
            print(f"  T = {Tj:.3f}: effort {e:.5g} ({'ok' if ok else 'failed the check'})", flush=True)
    F = np.array(found).reshape(-1, 2)
    return F[non_dominated_mask(F)] if len(F) else F


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario")
    args = ap.parse_args(argv)
    F = reference_front(args.scenario)
    F = F[np.argsort(F[:, 0])]
    out = Path(args.scenario).with_suffix(".csv")
    write_csv(out, ["T", "effort"], F)
    print(f"wrote {out} ({len(F)} points)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
