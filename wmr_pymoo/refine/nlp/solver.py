"""The refinement NLP's solver: IPOPT's options, its linear solver (``linear_solver_options``), the
warm start and the objective's scaling (``pose``), the iteration callback (``_Watch``: the stop rules
and the best feasible iterate kept), the salvage of that iterate, and the result (``Solution``).
"""
from __future__ import annotations

import ctypes
from dataclasses import dataclass
import os

import casadi as ca
import numpy as np

from wmr_pymoo.model.timelaw import PiecewiseLaw
from wmr_pymoo.refine import kkt
from wmr_pymoo.refine.nlp.derivatives import NLPDerivatives
from wmr_pymoo.refine.nlp.formulation import scene_parameters
from wmr_pymoo.validation import plain

#: Relative margins on speed, acceleration, jerk and torque, and the extra clearance (m), with which
#: every solve starts.
DEFAULT_MARGINS = (0.01, 0.01, 0.01, 0.01, 0.0)

#: IPOPT settings.  No wall-time limit: the iteration caps keep runs reproducible.  A tolerance of
#: 1e-5 (instead of IPOPT's 1e-8) gave the same fronts to the figures reported on app1-app5 at about
#: 0.7 of the iterations (the checks and the front do not need more digits than that).
IPOPT_OPTIONS = {"ipopt.print_level": 0, "print_time": 0, "ipopt.sb": "yes", "ipopt.tol": 1e-5,
                 "ipopt.acceptable_tol": 1e-4, "ipopt.acceptable_iter": 5, "ipopt.constr_viol_tol": 1e-8, "ipopt.mu_strategy": "adaptive"}

#: IPOPT's settings for a solve warm-started from a previous solution (its variables and multipliers).
WARM_OPTIONS = {"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-4, "ipopt.warm_start_bound_push": 1e-7,
                "ipopt.warm_start_mult_bound_push": 1e-7}

#: A result that IPOPT did not certify optimal (iteration cap, acceptable level not reached) is still
#: a usable trajectory when it meets every constraint row to this absolute violation: the caller's
#: dense re-check decides whether it is kept (it is at worst a feasible, not quite optimal point).
FEASIBLE_TOL = 1e-7

#: A least-effort solve that IPOPT did not converge returns its feasible iterate of least effort (if
#: below the start's) when its last iterate's effort is at most this fraction lower: it was converging
#: there.  Where the last iterate reached much lower, infeasible, the caller's retry may reach that.
BEST_ITERATE_GAP = 0.01

#: A solve is stopped once it stalls infeasible (``stalled``): over the last ``STALL_WINDOW``
#: iterates every one violated some row by more than ``STALL_VIOLATION`` (the rows are
#: limit ratios squared and clearances in m: a limit exceeded by 41 % or a metre of overlap), and the
#: least violation among them is not ``STALL_PROGRESS`` times the least of the ``STALL_WINDOW``
#: iterates before them (10 % lower).  Such a solve was lost: IPOPT's restoration phase at
#: regularizations of 1e10-1e14, each iteration several factorizations (up to 140 ms).  Measured on
#: every solve of app1-app5 and the four generality scenes, seeds 1 and 2 (684 solves, 121 failed):
#: it stopped 27 of the failures, 206 of the 907 s of solving, and no solve that converged.
STALL_WINDOW = 20
STALL_PROGRESS = 0.9
STALL_VIOLATION = 1.0


def stalled(violations, window: int = STALL_WINDOW, progress: float = STALL_PROGRESS,
            floor: float = STALL_VIOLATION) -> bool:
    """Whether a solve whose iterates violated its rows by ``violations`` (the first iterate, the
    start, left out: a warm start is feasible, its first step rarely) has stalled infeasible: the last
    ``window`` all above ``floor`` and their least not ``progress`` times the least of the ``window``
    before them."""
    v = np.asarray(violations, dtype=float)
    if len(v) < 2 * window:
        return False
    recent, before = v[-window:].min(), v[-2 * window:-window].min()
    return bool(recent > floor and recent > progress * before)


#: The OpenBLAS (with LAPACK) that CasADi's wheels bundle: MUMPS's BLAS, and the LAPACK that the
#: KKT solver (``kkt``) is linked to.
CASADI_BLAS = os.path.join(os.path.dirname(ca.__file__), "libcasadi-tp-openblas.so")


#: Whether ``_single_threaded_blas`` has run (once per process, when the first solver is built).
_BLAS_SET = False


def _single_threaded_blas() -> None:
    """Run the OpenBLAS that CasADi bundles (MUMPS's and the KKT solver's BLAS) on one thread; once,
    when the first solver is built (``TrajectoryNLP._solver``), not at import.

    The KKT systems here have a few thousand rows: BLAS threads only contend with the caller's other
    work (on this project's 2-core reference machine a second thread took 30-50 % more CPU for the
    same wall time).  Only CasADi's private copy is touched, never NumPy's BLAS or the environment.
    """
    global _BLAS_SET
    if _BLAS_SET:
        return
    _BLAS_SET = True
    try:
        ctypes.CDLL(CASADI_BLAS).openblas_set_num_threads(1)
    except (OSError, AttributeError):  # another CasADi build: its BLAS keeps its own settings
        pass



@dataclass(frozen=True, eq=False)
class Solution:
    """One IPOPT result: the trajectory, the solver's status, and the multipliers for a warm start."""

    ctrl: np.ndarray  # (S + 3, 2), m
    law: PiecewiseLaw
    success: bool  # IPOPT converged, or stopped at a point that meets every row to FEASIBLE_TOL
    status: str
    iterations: int
    x: np.ndarray  # the NLP's variables
    lam_x: np.ndarray
    lam_g: np.ndarray
    weight: float = 1.0  # the objective's weight in the solve (the multipliers scale with it)
    violation: float = 0.0  # the largest violation of a row or bound at the result
    gave_up: bool = False  # stopped by ``give_up``: the effort rose too far above the start's
    stalled: bool = False  # stopped stalled infeasible (``stalled``)
    converged: bool = False  # IPOPT converged (to its tolerance or to the acceptable level)


class _Watch(ca.Callback):
    """IPOPT's iteration callback: keeps the objective of the first iterate (``first``) and the iterate
    of least objective among those that meet every row to ``FEASIBLE_TOL`` (its variables and
    multipliers: ``best``), and asks IPOPT to stop once the objective exceeds ``limit``
    (``TrajectoryNLP.solve``'s ``give_up``; infinite: never: ``fired``) or the solve has stalled
    infeasible (``stalled``: ``is_stalled``).  ``reset`` before each solve."""

    def __init__(self, n_x: int, n_g: int, n_p: int):
        ca.Callback.__init__(self)
        self._sizes = {"x": n_x, "lam_x": n_x, "f": 1, "g": n_g, "lam_g": n_g, "lam_p": n_p}
        self._index = {key: ca.nlpsol_out().index(key) for key in ("x", "f", "g", "lam_x", "lam_g")}
        self.reset(np.inf, np.full(n_g, -np.inf), np.full(n_g, np.inf))
        self.construct("watch", {})

    def reset(self, limit: float, lbg: np.ndarray, ubg: np.ndarray) -> None:
        self.limit, self.lbg, self.ubg = limit, lbg, ubg
        self.fired = False
        self.is_stalled = False
        self.violations = []  # of every iterate after the first
        self.first = None
        self.best = None  # (objective, x, lam_x, lam_g, violation) of the best feasible iterate

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "stop"

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(self._sizes[ca.nlpsol_out(i)], 1)

    def has_eval_buffer(self):
        return True

    def eval_buffer(self, arg, res):
        """Called at every iteration with IPOPT's current point in buffers (read in place; what is
        kept is copied): sets ``res[0]`` to 1 to stop."""
        view = lambda key: np.frombuffer(arg[self._index[key]], dtype=np.float64)
        f, g = float(view("f")[0]), view("g")
        violation = float(max(0.0, np.max(self.lbg - g), np.max(g - self.ubg)))
        if self.first is None:
            self.first = f
        else:
            self.violations.append(violation)
        self.fired = self.fired or f > self.limit
        self.is_stalled = self.is_stalled or stalled(self.violations)
        if np.isfinite(f) and (self.best is None or f < self.best[0]) and violation <= FEASIBLE_TOL:
            self.best = (f, *(view(key).copy() for key in ("x", "lam_x", "lam_g")), violation)
        np.frombuffer(res[0], dtype=np.float64)[0] = 1.0 if self.fired or self.is_stalled else 0.0
        return 0



class TrajectoryNLP(NLPDerivatives):
    """The NLP of one path structure; build once, solve many times (warm-started).

    Parameters
    ----------
    scene : Scene
    n_spans : int
        Spans S of the NURBS.
    weights : array_like, shape (S + 3,)
        Control-point weights (fixed).
    degree : int
        Degree d >= 5 of the local time law of each span (5 holds the paper's law exactly).
    m : int
        Samples per span (odd, >= 5), both ends included.
    free_geometry : bool
        Optimize the control points too (``full``); False keeps them as parameters (``retime``).
    obstacles : sequence, optional
        The obstacles to constrain (default all of the scene's).
    walls : sequence of str, optional
        The workspace walls the footprint is kept inside of (``formulation.WALLS``; default none: the
        sweep adds them where a result came too near a wall).
    fields : sequence of world.fields.DistanceField
        Maps whose cells enter as their distance fields (one row per sample and map).
    max_iter : int
        IPOPT's iteration cap per solve from a start (half of it for warm-started solves).
    """

    def __init__(self, scene, n_spans: int, weights, degree: int = 5, m: int = 21, free_geometry: bool = True,
                 obstacles=None, walls=None, max_iter: int = 300, fields=(), reach: float = 1.0):
        super().__init__(scene, n_spans, weights, degree=degree, m=m, free_geometry=free_geometry,
                         obstacles=obstacles, walls=walls, fields=fields, reach=reach)
        self.max_iter = int(max_iter)
        self._solvers = {}
        self.linear_solver = "mumps"  # IPOPT's linear solver, "kkt" (kkt.c) or "mumps": set with the solvers
        self._watch = {}  # the iteration callback of each solver

    def _solver(self, warm: bool):
        """The IPOPT instance of ``problem()`` (cold or warm start options)."""
        if warm not in self._solvers:
            _single_threaded_blas()
            nlp = self.problem()
            opts = dict(IPOPT_OPTIONS, **{"ipopt.max_iter": self.max_iter // 2 if warm else self.max_iter,
                                          "expand": not self.fields})  # a map's B-spline does not expand
            if warm:
                opts.update(WARM_OPTIONS)
            if self.fields:  # the maps' callback has no derivatives: no multipliers of the parameters
                opts["calc_lam_p"] = False
            solver = self.linear_solver_options()
            opts.update(solver)
            self.linear_solver = "kkt" if solver else "mumps"
            self._watch[warm] = _Watch(*(nlp[key].shape[0] for key in ("x", "g", "p")))
            opts["iteration_callback"] = self._watch[warm]
            opts["hess_lag"], opts["jac_g"] = self.derivatives()
            if self._values is not None:  # compiled: the objective and the rows too, from the same library
                F, G, opts["grad_f"] = self._values
                x, p = ca.MX.sym("x", nlp["x"].shape[0]), ca.MX.sym("p", nlp["p"].shape[0])
                nlp, opts["expand"] = {"x": x, "p": p, "f": F(x, p), "g": G(x, p)}, False
            else:
                other = self._solvers.get(not warm)
                if other is not None:  # the same NLP: its derivatives are shared
                    opts["grad_f"] = other.get_function("nlp_grad_f")
            self._solvers[warm] = ca.nlpsol("warm" if warm else "cold", "ipopt", nlp, opts)
        return self._solvers[warm]

    def linear_solver_options(self) -> dict:
        """IPOPT's options that select the KKT solver of kkt.c for this NLP (empty: MUMPS, IPOPT's
        default; ``kkt.options``).  Its dense core: the variables and the equality rows (the last
        row, T = T_target, is one in least-effort solves)."""
        core = self._x.shape[0] + int(np.count_nonzero(self._lbg == self._ubg)) + 1
        return kkt.options(CASADI_BLAS, core)

    def pose(self, kind: str, ctrl: np.ndarray, law: PiecewiseLaw, T: float | None = None,
             margins=DEFAULT_MARGINS, warm: Solution | None = None, give_up: float | None = None) -> tuple:
        """The solver's inputs for ``solve`` (same arguments): the start x0 (durations stretched to T),
        the parameters p, the bounds lbx, ubx, lbg, ubg, the objective's weight and the objective at
        which ``give_up`` stops IPOPT (infinite: never)."""
        V_fixed = np.asarray(ctrl, dtype=float)[1:-1]
        nx = self._x.shape[0]
        k = 2 * self.n_free if self.free_geometry else 0
        if warm is not None:
            x0 = warm.x.copy()
        else:
            x0 = self.pack(ctrl, law)
        if T is not None:  # stretch the durations to the target time
            x0[k:k + self.S] *= T / x0[k:k + self.S].sum()
        p = np.concatenate([[T if T is not None else 0.0], V_fixed.T.ravel(), scene_parameters(self.scene),
                            np.asarray(margins, float)])
        weight, limit = 1.0, np.inf
        if kind == "min_effort":  # the effort scaled to about 1 at the start: slow motion has efforts of
            # 1e-4 and less, which the barrier terms would otherwise drown
            effort0 = float(self._effort_function(x0, p))
            weight = 1.0 / float(np.clip(effort0, 1e-8, 1e8))
            if give_up is not None:  # the objective at which IPOPT is stopped
                limit = give_up * weight * effort0
        p = np.concatenate([p, [1.0, 1e-6] if kind == "min_time" else [0.0, weight]])
        lbg = np.concatenate([self._lbg, [-np.inf if kind == "min_time" else 0.0]])
        ubg = np.concatenate([self._ubg, [np.inf if kind == "min_time" else 0.0]])
        lbx, ubx = np.full(nx, -np.inf), np.full(nx, np.inf)
        lbx[k:k + self.S] = 1e-3  # durations
        lbx[k + self.S:], ubx[k + self.S:] = 0.0, 1.0  # Bernstein coefficients of an increasing xi in [0, 1]
        return x0, p, lbx, ubx, lbg, ubg, weight, limit

    def solve(self, kind: str, ctrl: np.ndarray, law: PiecewiseLaw, T: float | None = None,
              margins=DEFAULT_MARGINS, warm: Solution | None = None, give_up: float | None = None) -> Solution:
        """Solve ``"min_time"`` or ``"min_effort"`` (at travel time T) from a starting trajectory.

        With ``warm`` (a previous ``Solution`` of this NLP) the solver starts from its variables and
        multipliers (interior-point warm start); otherwise from ``ctrl`` and ``law``.  With
        ``give_up`` (``min_effort`` only), IPOPT is stopped at the first iterate whose effort exceeds
        ``give_up`` times the starting trajectory's (stretched to T); the result is then marked
        ``gave_up``.  Any solve is stopped once it stalls infeasible (``stalled``; marked ``stalled``).
        A ``min_effort`` solve that IPOPT did not converge (its iteration cap, ``give_up``, a stall,
        a failed restoration) returns the iterate of least effort among those that met
        every row and bound to ``FEASIBLE_TOL``, if that effort is below the first iterate's and at
        most ``BEST_ITERATE_GAP`` above the last iterate's; else its last iterate, a success only if
        that meets every row.
        """
        if kind not in ("min_time", "min_effort"):
            raise ValueError(f"kind: expected 'min_time' or 'min_effort', got {plain(kind)}")
        if kind == "min_effort" and not (T is not None and T > 0):
            raise ValueError(f"T: min_effort needs a positive travel time, got {plain(T)}")
        x0, p, lbx, ubx, lbg, ubg, weight, limit = self.pose(kind, ctrl, law, T, margins, warm, give_up)
        solver = self._solver(warm is not None)
        watch = self._watch[warm is not None]
        watch.reset(limit, lbg, ubg)
        if warm is not None:
            ratio = weight / warm.weight  # the multipliers of the warm point, for this objective weight
            out = solver(x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg, lam_x0=warm.lam_x * ratio,
                         lam_g0=warm.lam_g * ratio)
        else:
            out = solver(x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
        stats = solver.stats()
        x, lam_x, lam_g = (np.array(out[key]).ravel() for key in ("x", "lam_x", "lam_g"))
        g = np.array(out["g"]).ravel()
        violation = float(np.max(np.concatenate([[0.0], lbg - g, g - ubg, lbx - x, x - ubx])))
        status = str(stats["return_status"])
        converged = status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
        if (kind == "min_effort" and not stats["success"] and watch.best is not None and watch.best[0] < watch.first
                and watch.best[0] <= (1.0 + BEST_ITERATE_GAP) * float(out["f"])):
            # not converged (iteration cap, stopped, a failed restoration), but some iterate met every
            # row with less effort than the start, and the solve ended near it: that feasible iterate of
            # least effort (the last one, if feasible, was a candidate; the interior-point iterates are
            # not monotone in the effort)
            _, bx, blx, blg, bviol = watch.best
            # onto the variables' bounds, which IPOPT relaxes by 1e-8 during the solve (as its final point)
            x, lam_x, lam_g, violation = np.clip(bx, lbx, ubx), blx, blg, bviol
            status += " (least-objective feasible iterate)"
        ok = bool(stats["success"]) or (np.all(np.isfinite(x)) and violation <= FEASIBLE_TOL)
        ctrl_out, law_out = self.unpack(x, np.asarray(ctrl, dtype=float)[1:-1])
        return Solution(ctrl=ctrl_out, law=law_out, success=ok, status=status,
                        iterations=int(stats["iter_count"]), x=x, lam_x=lam_x, lam_g=lam_g, weight=weight,
                        violation=violation, gave_up=watch.fired, stalled=watch.is_stalled,
                        converged=converged)
