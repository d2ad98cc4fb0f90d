"""The refinement stage: from the evolutionary front to a near-optimal time-effort front.

``refine(problem, front_X, front_F, options)`` runs a ``Sweep``, whose phases ``Sweep.run`` takes in
this order (the pseudocode and the tracks' state diagram: docs/formulation.md, "Refinement"):

1. **Starts** (``Sweep.starts``).  Up to ``options.starts`` members of the evolutionary front, spread
   along it, each on the refined path structure exactly (``starts.py``); in ``full`` mode also the
   straight line to the goal in 1.1 times its least rest-to-rest time (``starts.straight_line_time``)
   and up to ``options.routes`` routes through the map (``world.routes``) in homotopy classes no
   other start is in.
2. **Fastest** (``Sweep.fastest``).  From each start the NLP (``nlp.py``; geometry fixed in
   ``retime`` mode, free in ``full`` mode) finds the least travel time T*, then the least effort at
   T* (1 + ``T_SLACK``); where the minimum-time solve fails, the least effort at a fixed time is
   solved first and the minimum-time solve warm-started from it (``RESCUE_VIOLATION``,
   ``RESCUE_SLOWER``), as from the start on a long path for the members of a search that found
   nothing feasible (``Sweep.infeasible``).  Each start becomes a ``Track``; of two on one path, the better is kept.
   Where no start's least time was found, the first start and the routes re-timed to the pace of
   their lengths (``starts.retimed``, ``Sweep.retimed_track``) are more starts, unless a route start
   timed by its own length gave a track (``Sweep.paced_track``).
3. **Sweep** (``Sweep.sweep_step``).  At travel times from the least T* up to ``options.span`` T*
   (``sweep_times``), each track is carried from its last point to the least effort at T
   (``Sweep.carry``: warm, with multipliers and without, stopped past ``GIVE_UP``; from the start
   re-timed where the effort rose by ``RESTART_RISE``; the step halved once where all that fails).
   The tracks' efforts at the sweep times form a table (``Sweep.efforts``) read by the rules of
   ``policies.py``: a track that failed or was more than ``PRUNE_FACTOR`` times the best twice
   running is dropped (``prune``), so is a twin of another (``TWIN_EFFORT``) or one shadowed in its
   own space-time class (``drop_redundant``); dropped tracks are tried again at a time no carried
   track reaches.  Where nothing moves, a track whose solve needs no less than its last point slowed
   down to that time (``sweep_ends``) makes no more solves: its slowed last point stands for it.
4. **Walks** (``Sweep.walk_down``).  A track whose least time was not found (or not to IPOPT's
   tolerance) is walked down the sweep's times below its first point, then its least time solved
   for from the lowest point reached; a walk far above another track's efforts stops
   (``walk_stops``).  Where no track found its least time, every track is walked on below the least
   time found, towards the route's time bound (``walks_below``, ``walk_on``, ``WALK_HALVINGS``).
5. **Gaps, then copies** (``Sweep.split_gaps``, ``Sweep.fill_in``).  A gap of the front that the
   faster neighbour's time-scaled copy would leave more than ``GAP_RATIO`` above the slower
   neighbour (``choose_gaps``) is solved in its middle, carried from the faster neighbour (at most
   ``options.points`` solves).  The last points of the tracks whose sweep ended are slowed down up to
   the sweep's last time (``Sweep.ended_copies``).  Then copies of the front's members slowed down (the same path and
   local time laws, every duration stretched by T / T_i: the effort exactly times (T_i / T)^3;
   sheared to a moving goal, ``Sweep.slowed``) fill every gap wider than ``options.fill`` T_min,
   each checked, at no NLP solve.
6. **Checks, the exported front** (``Solver``, ``Sweep.exported_front``).  Every NLP result is
   re-checked on a grid ``options.dense`` times denser than the NLP's samples, its violated limits'
   margins raised and solved again (``options.max_tightenings`` times) where it fails; the front is
   the non-dominated set of the checked trajectories whose every member passes the planner's last
   check (``trajectory.verify``), a member that fails it left out for what it dominated.

The modules: ``tracks.py`` (the data: ``Track`` and its ``TrackState``, ``Candidate``, ``Outcome``,
``SweepStats``), ``policies.py`` (the rules, pure functions of tables of efforts), ``solver.py``
(every solve: the NLP, the dense check, solves posed before answered again) and this one (the
pipeline: ``Sweep``, ``refine``).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
import time

import numpy as np

from wmr_pymoo.model.timelaw import PiecewiseLaw
from wmr_pymoo.trajectory import Trajectory, TrajectoryModel, verify
from wmr_pymoo.validation import plain
from wmr_pymoo.refine import native
from wmr_pymoo.refine.nlp import OPTIONAL_MARGIN, WALLS, TrajectoryNLP
from wmr_pymoo.refine.policies import (GAP_RATIO, PRUNE_FACTOR, TWIN_EFFORT, choose_gaps, drop_redundant,
                                       front_indices, long_path_reach, passage_spare, prune, reach_fraction,
                                       slowed_effort, sweep_ends, walk_stops, wide_gaps)
from wmr_pymoo.refine.solver import REPEAT_T, Solver
from wmr_pymoo.refine.starts import (from_decision_vector, from_route, refined_weights, retimed, spread_members,
                                     start_time, straight_line, straight_line_time)
from wmr_pymoo.refine.tracks import Candidate, Outcome, SweepStats, Track, TrackState
from wmr_pymoo.world.fields import map_field, split_obstacles
from wmr_pymoo.world.geometry import convex_pieces
from wmr_pymoo.world.routes import find_routes, homotopy_refs, route_time_bound, space_time_refs, winding_angles

MODES = ("none", "retime", "full")

#: The least-effort solve at each start's fastest time allows this relative slack on T.
T_SLACK = 1e-3

#: Scenes with more convex obstacle pieces than this give the NLP only the pieces near the starts'
#: paths (``Sweep.nlp_obstacles``): the shipped applications (at most 9) keep all of theirs.
MAX_NLP_PIECES = 16

#: A warm sweep solve whose effort rose by more than this fraction above the track's effort at the
#: sweep time before is solved again from the start re-timed (a plateau, as behind a moving
#: obstacle, is not a reason to).
RESTART_RISE = 0.1

#: A sweep solve from a track's point at a lower travel time (with its multipliers or without) is
#: stopped once its effort exceeds this many times its start's (``TrajectoryNLP.solve``'s ``give_up``).  The start is that
#: point stretched from T' to T, whose effort is the point's times (T'/T)^3 exactly (time scaling), so
#: an iterate above the limit is dominated by the point itself while T/T' < 100^(1/3) = 4.6 (the sweep
#: spans 2.5); the solves it stops are the ones that diverge (on app4, past a moving obstacle:
#: violations of 1e2-1e6 after 80 iterations, each iteration dearer as the regularization grows).
#: The re-solves after a failed dense check start from that solve's result and keep the factor.
GIVE_UP = 100.0

#: A failed minimum-time solve that stopped within this violation of every row is where the
#: fixed-time rescue of its start begins (slower than the start), or where it ends, should the rescue
#: at the start's own time fail (faster: the arena of seed 2's pair 3, whose search member in the
#: shortest route's class stopped at 63.09 s, violation 3.2e-6, and failed at its own 83.76 s).
RESCUE_VIOLATION = 1e-2

#: Where obstacles move and the least effort at a start's own travel time fails too, it is solved at
#: this many times that time (the last rescue of the fastest phase, step 2).  Not where every obstacle
#: is fixed: there a start that fails at its own time runs through an obstacle, whatever its time, and
#: a failed solve costs up to 100 ms per iteration (app1: 20 s more per run).
RESCUE_SLOWER = 1.5

#: "Near" a start's path, in footprint radii (at least; or a quarter of the start-goal distance).
NEAR_PIECES = 6.0

#: Where the workspace's edge is a wall, the NLP is built first without its rows, and with all four
#: walls' rows (``nlp.WALLS``) only if a result's footprint came too near a wall (the dense check,
#: ``Sweep.check``, judges every wall): then steps 2-5 are made again from the same starts on that
#: NLP (``Sweep.run``; ``info["nlp_walls"]``, ``info["wall_rerun"]``).  On branch ``edge`` the rows
#: were in every NLP at first: inactive there, they moved IPOPT's paths enough to lose app4's way
#: ahead of its moving obstacles (seed 2: HV ratio 0.98 -> 0.47; seed 1: 0.98 -> 0.90 with the one
#: wall near its start alone).  The shipped applications now have an open edge (no rows, no rerun).

#: Where no track's least time was found (every minimum-time solve failed: on trajectories of
#: several minutes, whose steps in the durations IPOPT overshoots), after the walks every track is
#: walked on below the least time found (``Sweep.walks_below``, ``Sweep.walk_on``): least-effort
#: solves at fixed times, each at WALK_RATIO times the one before and warm from it, down to the route's
#: time bound (``Sweep.walk_floor``); a step that fails is tried again at the square root of its ratio
#: (half the step in log T), at most ``WALK_HALVINGS`` times, before the walk ends.  The continuation
#: still converges there (the 100 m warehouse's pair 2: 614 s from the search, 431-518 s refined).
#: The walk was at most 5 steps (0.9^5 = 0.59 of the least time found) before issue 32 item 6:
#: arena_2's ended at 0.9^5 271.5 = 160.3 s (+64 % over its 97.7 s bound) with every step converged
#: in 24-55 iterations.
#: Near the floor a step halves the gap to it (where ``WALK_RATIO`` would leave less than half; the
#: warehouse's pair 1 began within 1 / WALK_RATIO of its bound), and the walk ends within ``WALK_NEAR``
#: of the floor (a further step could gain less than 1 %).
WALK_RATIO = 0.9
WALK_HALVINGS = 2
WALK_NEAR = 0.01

# (``PRUNE_FACTOR``, ``TWIN_EFFORT``, ``GAP_RATIO``: ``policies.py``; ``REPEAT_T``: ``solver.py``.)



def fold_excess(excess: np.ndarray, optional: tuple) -> np.ndarray:
    """The four excess ratios (speed, acceleration, jerk, torque) by which the NLP's margins are raised,
    from the dense check's (the four, then those of the optional limits ``optional``, in order): an
    optional limit's excess raises the margin its rows share (``nlp.OPTIONAL_MARGIN``) if it is larger."""
    out = np.array(excess[:4], dtype=float)
    for name, e in zip(optional, excess[4:]):
        out[OPTIONAL_MARGIN[name]] = max(out[OPTIONAL_MARGIN[name]], e)
    return out

@dataclass(frozen=True)
class RefineOptions:
    """Settings of the refinement stage (see the module docstring for their roles).

    Parameters
    ----------
    mode : {"retime", "full"}
        ``retime``: re-time each start's path (geometry fixed); ``full``: optimize the geometry too.
    factor : int
        Spans of the refined path per segment of the decision vector (3: 12 spans for 4 segments).
    degree : int
        Degree of each span's local time law (>= 5).
    m : int
        NLP samples per span (odd).
    starts : int
        Front members used as starts.
    routes : int
        ``full`` mode: routes through the map (``world.routes.find_routes``) added as starts, each in
        a homotopy class no other start is in (0: none).
    points : int
        Travel times of the sweep (besides the starts' fastest).
    span : float
        The sweep runs up to ``span`` times the least travel time found.
    dense : int
        The check's grid is this many times denser than the NLP's.
    max_tightenings : int
        Re-solves with raised margins before a point is dropped.
    max_iter : int
        IPOPT's iteration cap per solve.
    fill : float
        Time-scaled copies of front members fill every gap of the front wider than ``fill`` times
        the least travel time found, after solves in the gaps that they would leave far above the
        front (``GAP_RATIO``); 0: neither.
    spacing : float
        The NLP's samples lie at most this many footprint radii apart along the longest path of the
        front it refines: ``refine`` raises ``factor`` to the least that keeps them so
        (``span_factor``; inf: ``factor`` as given).  Each sample's clearance row keeps the distance
        covered within half a sample interval, about half the spacing: 3 radii keep it within
        1.5 radii where a 100 m route at 12 spans kept 3 (and no solve converged).
    stop : callable, optional
        Asked before each solve; once it returns True no more solves are made and what was refined
        so far is the result (``info["interrupted"]``): how ``wmr-plan run`` stops on Ctrl-C.
    """

    mode: str = "full"
    factor: int = 3
    degree: int = 5
    m: int = 13
    starts: int = 2
    routes: int = 1
    points: int = 9
    span: float = 2.5
    dense: int = 8
    max_tightenings: int = 3
    max_iter: int = 160
    fill: float = 0.02
    spacing: float = 3.0
    stop: object = field(default=None, compare=False, repr=False)

    def __post_init__(self):
        if self.mode not in ("retime", "full"):
            raise ValueError(f"refine mode: expected 'retime' or 'full', got {plain(self.mode)}")
        for key, low in (("factor", 1), ("degree", 5), ("m", 5), ("starts", 1), ("routes", 0), ("points", 1), ("dense", 1),
                         ("max_tightenings", 0), ("max_iter", 1)):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
                raise ValueError(f"refine {key}: expected an integer >= {low}, got {plain(value)}")
        if self.m % 2 == 0:
            raise ValueError(f"refine m: expected an odd number of samples per span, got {plain(self.m)}")
        if not (isinstance(self.span, (int, float)) and np.isfinite(self.span) and self.span > 1.0):
            raise ValueError(f"refine span: expected a number > 1, got {plain(self.span)}")
        if isinstance(self.fill, bool) or not (isinstance(self.fill, (int, float)) and np.isfinite(self.fill)
                                               and self.fill >= 0.0):
            raise ValueError(f"refine fill: expected a number >= 0, got {plain(self.fill)}")
        if isinstance(self.spacing, bool) or not (isinstance(self.spacing, (int, float)) and self.spacing > 0.0):
            raise ValueError(f"refine spacing: expected a number > 0 (footprint radii; inf: none), "
                             f"got {plain(self.spacing)}")


@dataclass
class RefineResult:
    """The refined front: trajectories sorted by travel time, their objectives, and the stage's facts."""

    trajectories: list
    F: np.ndarray  # (n, 2): T (s), effort
    model: TrajectoryModel  # the model of the refined path structure (spans, weights)
    options: RefineOptions
    info: dict = field(default_factory=dict)
    checks: list = field(default_factory=list)  # ``verify`` of each trajectory, which each passed


def sweep_times(T_min: float, span: float, points: int) -> np.ndarray:
    """The sweep's travel times: T_min (1 + (span - 1) (j / points)^2), j = 1 ... points.

    Quadratic spacing puts the first points close to T_min, where the effort falls by orders of
    magnitude within a few per cent of T (torque-limited motion), and spreads the rest evenly.
    """
    j = np.arange(1, points + 1) / points
    return T_min * (1.0 + (span - 1.0) * j ** 2)




def front(candidates, among=None) -> tuple:
    """Objectives (n, 2) of the candidates, and the indices of their non-dominated ones sorted by
    travel time (of those where the mask ``among`` is True, if given; ``policies.front_indices``)."""
    F = np.array([(c.T, c.effort) for c in candidates]).reshape(-1, 2)
    return F, front_indices(F, among)


class Sweep:
    """The refinement of one evolutionary front (the module docstring):
    ``Sweep(problem, options).run(front_X, front_F)``, as ``refine`` does.

    The phases are its methods, which ``run`` takes in order: ``starts``, ``build_nlp``,
    ``fastest_tracks``, ``sweep``, ``walks``, ``split_gaps``, ``fill_in``, ``exported_front``.  What
    they find is in ``found`` (every solved ``Candidate``, in the order found), ``tracks`` (the
    starts' ``Track`` objects) and ``efforts`` (the tracks' efforts at the sweep times so far: one
    row per track, one column per sweep time, NaN where a track has none); the counters in
    ``stats``.  A Sweep runs once.

    Parameters
    ----------
    problem : WMRProblem
    options : RefineOptions, optional
    progress : callable, optional
        Called with one line of text per trajectory found.
    solve : callable, optional
        ``solve(sweep, kind, track, T=None, warm=None, origin=None, give_up=None) -> Outcome``:
        answers every solve the phases pose (``Sweep.solve``) in place of ``sweep.solver`` (the NLP,
        checked, each solve made once; built with the NLP by ``build_nlp``).  A hook for tests and
        experiments, which may script the answers or pass some on to ``sweep.solver.solve``.
    long_path : bool
        Whether ``refine`` raised the spans per segment for a long path (``span_factor``): the NLP's
        clearance rows then keep at most ``policies.long_path_reach`` of the between-samples reach.
    """

    def __init__(self, problem, options: RefineOptions | None = None, progress=None, solve=None,
                 long_path: bool = False):
        options = RefineOptions() if options is None else options
        self.problem, self.options = problem, options
        self.long_path = bool(long_path)
        self.progress = progress or (lambda line: None)
        scene = problem.scene
        self.scene = scene
        S = scene.segments * options.factor
        self.weights = refined_weights(scene, options.factor)
        layout = problem.model.clearance_layout
        self.model = TrajectoryModel(scene, n_samples=S * options.m, clearance=layout, spans=(S, self.weights))
        self.check_model = TrajectoryModel(scene, n_samples=S * (options.dense * (options.m - 1) + 1),
                                           limit_margin=0.0, clearance=layout, spans=(S, self.weights),
                                           exact_geometry=True)  # a map's true cells, not its field
        self.S = S
        # a map's cells enter the NLP as its distance field (one row per sample), the other obstacles as
        # their convex pieces (``world.fields.split_obstacles``; as the search's model)
        others, maps = split_obstacles(scene, self.model.map_fields)
        self.fields = tuple(map_field(g, scene.robot.radius) for g in maps)  # (the margin for clearances >= R)
        self.pieces = convex_pieces(others)
        self.moving = any(ob.moving for ob in self.pieces)  # some obstacle moves
        # nothing moves and copies are made: a track's sweep may end above its slowed last point
        # (``sweep_point``, ``policies.sweep_ends``), whose copies then stand for it (``ended_copies``)
        self.static = not self.moving and not np.any(scene.goal_velocity != 0.0) and options.fill > 0.0
        self.ends: list[Candidate] = []  # the last points of the tracks whose sweep ended
        self.sweep_end = None  # the sweep's last travel time (s; ``sweep``)
        self.extended: list[Candidate] = []  # their copies (``ended_copies``, made in ``solves``)
        self.class_refs = space_time_refs(scene)  # (``signature``)
        self.nlp = None  # built for the starts (``build_nlp``)
        self.solver = None  # (``build_nlp``)
        self._solve = solve
        self.stats = SweepStats()
        self.found: list[Candidate] = []
        self.tracks: list[Track] = []
        self.efforts = np.empty((0, 0))
        self.stopped = False
        self._ran = False
        self.member_infeasible = False  # the search's fastest member infeasible (or none): the route
        # starts timed by their own lengths (``starts``, ``paced_track``)
        self.infeasible: tuple = ()  # on a long path, the search's members where the fastest is
        # infeasible (``starts``, ``fastest``)

    # -- the pipeline ------------------------------------------------------------------------------

    def run(self, front_X, front_F) -> RefineResult:
        """Refine the front (decision vectors ``front_X`` (n, n_var), objectives ``front_F`` (n, 2)):
        starts, fastest, sweep, walks, gaps, copies, the exported front."""
        if self._ran:
            raise RuntimeError("a Sweep runs once: make another")
        self._ran = True
        o = self.options
        front_X = np.asarray(front_X, dtype=float).reshape(-1, self.problem.n_var)
        front_F = np.asarray(front_F, dtype=float).reshape(-1, 2)
        t0 = time.perf_counter()
        starts = self.starts(front_X, front_F)
        self.build_nlp(starts)
        t_fast = self.solves(starts, t0)
        rerun = bool(self.scene.walls and self.stats.n_wall_checks_failed and not self.stopped)
        if rerun:  # a result came too near a wall: the walls become rows, steps 2-5 are made again
            self.progress("  refine: a result's footprint came too near the workspace's wall: solving again with "
                          "the walls as rows of the NLP")
            first, self.found, self.tracks = self.found, [], []
            self.build_nlp(starts, walls=WALLS)
            t_fast = self.solves(starts, time.perf_counter())
            self.found = first + self.found  # what the first pass found passed the check: it may stay on the front
        t_copies = time.perf_counter()
        pool = self.found + self.extended  # (``ended_copies``: none where no track's sweep ended)
        copies = self.extended + self.fill_in(pool, front(pool)[1])
        t_copies = time.perf_counter() - t_copies
        candidates = self.found + copies
        F, keep, trajectories, checks = self.exported_front(candidates)
        s = self.stats
        info = {"mode": o.mode, "factor": o.factor, "max_iter": o.max_iter, "n_starts": len(starts),
                "time_fastest": t_fast, "time": time.perf_counter() - t0, "n_solves": s.n_solves,
                "n_checks_failed": s.n_checks_failed,
                "n_restarts": s.n_restarts, "n_given_up": s.n_given_up, "n_stalled": s.n_stalled,
                "n_halved": s.n_halved, "n_ended": s.n_ended,
                "ended_at": [[float(c.T), float(c.effort)] for c in self.ends], "n_walks_stopped": s.n_walks_stopped,
                "n_split": s.n_split,
                "n_repeats": s.n_repeats, "n_found": len(self.found),
                "n_copies": s.n_copies, "n_copies_kept": len(copies), "time_copies": t_copies,
                "n_failed_final_check": s.n_failed_final_check,
                "nlp_pieces": len(self.nlp.obstacles), "pieces": len(self.pieces), "nlp_fields": len(self.fields),
                "nlp_walls": list(self.nlp.walls), "wall_rerun": rerun, "n_wall_checks_failed": s.n_wall_checks_failed,
                "derivatives": "compiled" if self.nlp.compiled else "casadi", "time_compile": self.nlp.compile_time,
                "linear_solver": self.nlp.linear_solver,
                "starts_of_front": [candidates[i].name for i in keep], "interrupted": self.stopped}
        return RefineResult(trajectories, F[keep], self.model, o, info, checks)

    def solves(self, starts, t0) -> float:
        """Steps 2-5 but the copies, on the NLP built: fastest, sweep, walks, gap solves (``found`` and
        ``tracks`` filled); the time of the fastest phase from ``t0``, s."""
        o = self.options
        self.tracks = self.fastest_tracks(starts)
        if starts and all(track.walk for track in self.tracks) and not self.paced_track():  # no least time
            for start in [starts[0]] + [st for st in starts[1:] if st.route]:  # found: the first start (the
                self.retimed_track(start)  # search's fastest member) and the routes, timed from it, at the pace
                # of their lengths, unless a route start at that pace gave a track already
        t_fast = time.perf_counter() - t0
        if self.tracks:
            T_min = min(c.T for c in self.found)
            grid = sweep_times(T_min, o.span, o.points)
            self.sweep(grid)
            self.walks(np.concatenate([[T_min * (1.0 + T_SLACK)], grid]))
            floor = self.walk_floor()
            if all(track.walk for track in self.tracks) and floor is not None:  # no least time found: on
                self.walks_below(floor)  # below the least found, towards the route's bound
        self.extended = self.ended_copies()  # (none where no track's sweep ended)
        if self.found and o.fill > 0.0:
            self.split_gaps(min(c.T for c in self.found), self.extended)
        return t_fast

    # -- 1. starts ---------------------------------------------------------------------------------

    def starts(self, front_X, front_F) -> list:
        """The starts (step 1): front members spread along the front; in ``full`` mode the straight
        line and the routes (``route_starts``)."""
        o = self.options
        starts = [from_decision_vector(self.problem.model, front_X[i], o.factor, f"front member {i}")
                  for i in spread_members(front_F, o.starts)]
        if o.mode == "full":
            T0 = None  # the routes' own times (``route_starts``) where the search found nothing feasible
            if len(front_F):
                fastest = int(np.argmin(front_F[:, 0]))
                if np.all(self.problem.model.evaluate(front_X[fastest][None]).G <= 0.0):
                    T0 = float(front_F[fastest, 0])
            if T0 is None and self.long_path:  # infeasible members of a long path: no least time from
                self.infeasible = tuple(starts)  # them first (``fastest``)
            starts.append(straight_line(self.scene, o.factor, straight_line_time(self.scene)))
            self.member_infeasible = T0 is None  # the routes timed by their own lengths: ``paced_track``
            if o.routes > 0:
                starts += self.route_starts(starts, T0)
        return starts

    def route_starts(self, starts, T0: float | None) -> list:
        """Up to ``routes`` starts along routes through the map whose homotopy class (winding angles
        around every fixed obstacle, ``world.routes``) differs from every other start's: the ways
        round the obstacles that the search's front did not take.  Each is timed at the search's
        fastest time ``T0`` times its length over the start-goal distance, or where ``T0`` is None
        (the search's member is infeasible, so its time says nothing of what is feasible) at
        ``starts.start_time`` of its length, as the straight line.  On a long path (``long_path``)
        its control points are spread by arc length (``from_route``'s ``even``)."""
        refs = homotopy_refs(self.scene)
        if len(refs) == 0:
            return []
        u = np.linspace(0.0, self.model.curve.n_spans, 200)

        def signature(ctrl):
            return winding_angles(self.model.curve.evaluate_at(ctrl, u, order=0)[0], refs)

        seen = [signature(st.ctrl) for st in starts]
        chord = float(np.linalg.norm(self.scene.goal - self.scene.start))
        out = []
        for route in find_routes(self.scene, k=self.options.routes + len(starts)):
            sig = winding_angles(route.points, refs)
            if any(np.max(np.abs(sig - other)) < np.pi for other in seen):
                continue
            if T0 is None:
                T = start_time(self.scene, route.length)
            else:
                T = T0 * max(1.0, route.length / chord) if chord > 0 else T0
            start = from_route(self.scene, self.model.curve, route, self.options.factor, T, even=self.long_path)
            out.append(start)
            seen.append(signature(start.ctrl))
            if len(out) == self.options.routes:
                break
        return out

    def nlp_obstacles(self, starts) -> tuple:
        """The obstacles' convex pieces the NLP constrains.  Up to ``MAX_NLP_PIECES`` pieces: all of
        them.  Beyond (maps, meshes, clutter): every moving piece and every fixed piece within
        ``NEAR_PIECES`` footprint radii, or a quarter of the start-goal distance if that is more, of
        some start's path; the dense check still judges every result against every obstacle."""
        pieces = self.pieces
        if len(pieces) <= MAX_NLP_PIECES or not starts:
            return pieces
        R = self.scene.robot.radius
        near = max(NEAR_PIECES * R, 0.25 * float(np.linalg.norm(self.scene.goal - self.scene.start)))
        u = np.linspace(0.0, self.model.curve.n_spans, 400)
        P = np.concatenate([self.model.curve.evaluate_at(st.ctrl, u, order=0)[0] for st in starts])
        return tuple(ob for ob in pieces
                     if ob.moving or float(np.min(ob.signed_distance(P))) < near)

    def build_nlp(self, starts, walls=()) -> None:
        """The NLP of the starts (``nlp_obstacles``; the workspace ``walls``, names of ``nlp.WALLS``),
        its derivatives, and the ``solver`` on it."""
        o = self.options
        self.nlp = TrajectoryNLP(self.scene, self.S, self.weights, degree=o.degree, m=o.m,
                                 free_geometry=o.mode == "full", obstacles=self.nlp_obstacles(starts),
                                 walls=walls, max_iter=o.max_iter, fields=self.fields, reach=self.reach(starts))
        self.nlp.derivatives()
        if self.nlp.compiled and self.nlp.compile_time > 0.5:  # not found in the cache: say where the time went
            self.progress(f"  refine: compiled the NLP's derivatives in {self.nlp.compile_time:.1f} s (once per NLP; "
                          f"kept in {native.storage_dir()})")
        self.solver = Solver(self.nlp, self.check, o.max_tightenings, self.stop_asked, self.stats)

    def reach(self, starts) -> float:
        """The fraction of the between-samples reach the NLP's clearance rows keep
        (``policies.reach_fraction``): 1 unless the starts' paths go through a passage whose spare
        per side (``policies.passage_spare``, against the fixed obstacles' convex pieces, at 200
        points of each start's path) the full reach would halve, and there a function of the NLP's
        mean sample spacing along the straight line from the start to the goal (``S (m - 1)``
        intervals) and the footprint's radius: one of two values per scene and structure, so that
        the NLP's code, compiled once, serves every run of the scene.  On a long path (``long_path``)
        at most ``policies.long_path_reach``, a constant of the options: a new start or goal on the map
        compiles nothing new."""
        long = long_path_reach(self.options.spacing, self.options.dense) if self.long_path else 1.0
        fixed = [ob for ob in self.pieces if not ob.moving]
        if not fixed or not starts:
            return long
        chord = float(np.linalg.norm(self.scene.goal - self.scene.start))
        spacing = chord / (self.S * (self.options.m - 1))
        R = self.scene.robot.radius
        u = np.linspace(0.0, self.model.curve.n_spans, 200)
        P = np.concatenate([self.model.curve.evaluate_at(st.ctrl, u, order=0)[0] for st in starts])
        spare = passage_spare(lambda Q: np.stack([ob.signed_distance(Q) for ob in fixed]), P, R,
                              2.0 * R + 4.0 * spacing)
        return min(long, reach_fraction(spacing, R, self.options.dense, spare))

    # -- 2. fastest --------------------------------------------------------------------------------

    def fastest_tracks(self, starts) -> list:
        """The tracks of the starts (``fastest``, step 2), in the starts' order: of two whose first
        points run along one path (``same_path``), the one of less effort."""
        tracks = []
        for start in starts:
            track = self.fastest(start)
            if track is not None:
                self.keep_better(tracks, track)
        return tracks

    def keep_better(self, tracks, track) -> None:
        """Add ``track`` to ``tracks``, or, where one of them runs along its path (``same_path``),
        keep the one of less effort in that one's place (one path, two starts: carry the better)."""
        twin = next((t for t in tracks if self.same_path(t.last, track.last)), None)
        if twin is None:
            tracks.append(track)
        elif track.effort < twin.effort:
            tracks[tracks.index(twin)] = track

    def fastest(self, start) -> Track | None:
        """A start's track (step 2): its least time T* and its least effort at T* (1 + ``T_SLACK``).
        Should the minimum-time solve fail from the start, the least effort at a fixed travel time (a
        better-conditioned problem) is solved first and the minimum-time solve warm-started from it:
        at the time where the failed solve stopped if it stopped nearly feasible
        (``RESCUE_VIOLATION``) and slower than the start, else at the start's own time, else there if
        it stopped nearly feasible faster than the start (from its result; kept only if it converged),
        else (where obstacles move) at ``RESCUE_SLOWER`` times the start's; should the minimum-time
        solve fail again, the track begins at that fixed time.  Its first point is recorded in ``found``;
        ``Track.walk`` says whether it is to be walked down (its least time was not found, or not to
        IPOPT's tolerance: below a local least time nothing near it is feasible).  None if no solve
        succeeded.  On a long path (``long_path``) a member of a search that found nothing feasible
        (``infeasible``) is solved at its own time first: on trajectories of several minutes the
        minimum-time solves overshoot their steps in the durations (the 100 m warehouse: pair 1's
        capped at 267 iterations, 4.1 s of CPU, pair 2's stopped at a violation of 19.2).  Not
        elsewhere: arena_1's query q005 (a 12 m path) has no feasible member either, and there the
        cold least time converged (71.26 s) where the fixed-time solve stalled."""
        track = Track(start)
        # a member of a search that found nothing feasible (``infeasible``): its fixed-time rescue first
        fast = self.solve("min_time", track) if not any(start is s for s in self.infeasible) else None
        fixed = None  # where the track begins if its least time is never found
        if fast is None or not fast.ok:
            stop, rescue = (None if fast is None else fast.failed), None
            near = stop is not None and stop.violation < RESCUE_VIOLATION  # stopped nearly feasible
            if near and stop.law.T > start.law.T:
                rescue = self.solve("min_effort", track, T=stop.law.T, origin=stop)
            if rescue is None or not rescue.ok:
                rescue = self.solve("min_effort", track, T=start.law.T)
            if not rescue.ok and near and stop.law.T < start.law.T:  # faster than the start, nearly there:
                faster = self.solve("min_effort", track, T=stop.law.T, origin=stop)  # (kept if converged)
                rescue = faster if faster.ok and faster.solution.converged else rescue
            if not rescue.ok and self.moving:  # where obstacles move, whether a fixed time is feasible
                # depends on when the robot meets them: slower, it meets them elsewhere, and the limits
                # leave more room (speeds fall as 1 / c, accelerations and torques as 1 / c^2)
                rescue = self.solve("min_effort", track, T=RESCUE_SLOWER * start.law.T)
            if not rescue.ok:
                return None
            fast = self.solve("min_time", track, warm=rescue.solution)
            if not fast.ok:  # still not faster: the track begins at the rescue's time, and is walked
                fixed = rescue  # down towards the least time found after the fastest phase
        track.walk = not fast.ok or not fast.solution.converged
        point = fixed if fixed is not None else self.solve("min_effort", track, T=fast.F[0] * (1.0 + T_SLACK),
                                                           warm=fast.solution)
        self.advance(track, point if point.ok else fast, f"fastest from {start.name}")
        track.first = track.last
        return track

    def paced_track(self) -> bool:
        """Whether a track began from a route start timed by its own length (``Start.route``, where the
        search's fastest member is infeasible: ``member_infeasible``, ``route_starts``): that start is what ``retimed_track``
        would add, a path at the pace of its length (``START_SLOWDOWN`` times its least rest-to-rest
        time, the durations in proportion to its segments' arc lengths).  The 100 m warehouse's pair 1
        (seed 1): its route start's track began at 762.9 s, and the member re-timed to 789.7 s, 10-11 R
        into the racks, capped both its solves at 267 iterations (10.1 s of CPU) for no track."""
        return self.member_infeasible and any(track.start.route for track in self.tracks)

    def retimed_track(self, start) -> None:
        """Where no start's least time was found: a start (the first, and each route, which is timed
        from it) re-timed to the pace of its length (``starts.retimed``) as one more start (``fastest``),
        if that is faster than the start itself; its track joins ``tracks`` (``keep_better``, as in
        ``fastest_tracks``) -- a route's only if its first point is faster than every track's so far
        (its first point stays in ``found``).  The arena of seed 2's pair 1: the re-timed route's track
        began at 106.38 s, slower than the re-timed member's, stayed 4-7 % above its efforts and walked
        to 105.50 s against the run's 102.03 s (17 solves, nothing on the front); the arena of seed 4's
        pair 2, whose re-timed route began at 108.5 s before the re-timed member's 114.9 s, keeps it."""
        faster = retimed(self.scene, self.model.curve, start, self.options.factor)
        if faster.law.T >= start.law.T * (1.0 - T_SLACK) or self.stopped:
            return
        track = self.fastest(faster)
        if track is None or (start.route and any(t.first.law.T <= track.first.law.T for t in self.tracks)):
            return
        self.keep_better(self.tracks, track)

    # -- 3. sweep ----------------------------------------------------------------------------------

    def sweep(self, grid) -> None:
        """The epsilon-constraint sweep (step 3): ``sweep_step`` at each time of ``grid``, in order."""
        self.efforts = np.empty((len(self.tracks), 0))
        self.sweep_end = float(grid[-1]) if len(grid) else None
        for T in grid:
            self.sweep_step(T)

    def sweep_step(self, T) -> None:
        """One sweep time: the tracks not dropped are carried to T (``sweep_point``); should none
        reach it, the dropped ones are tried and those that do are carried on again (``ACTIVE``),
        else the tracks are pruned by their efforts at T (``policies.prune``).  The efforts at T
        join ``efforts`` as a column (NaN where a track has none: failed, not yet reached or not
        carried), and a redundant track is dropped (``drop_redundant``)."""
        rows = [i for i, t in enumerate(self.tracks) if t.state is not TrackState.DROPPED]
        efforts, reached = self.sweep_point([self.tracks[i] for i in rows], T)
        if np.all(np.isnan(efforts)):  # nothing carried reached T: try the dropped tracks
            dropped = [i for i, t in enumerate(self.tracks) if t.state is TrackState.DROPPED]
            revived, _ = self.sweep_point([self.tracks[i] for i in dropped], T)
            for i, e in zip(dropped, revived):
                if not np.isnan(e):
                    self.tracks[i].state = TrackState.ACTIVE
            rows, efforts = rows + dropped, np.concatenate([efforts, revived])
        else:
            states = prune([self.tracks[i].state for i in rows], efforts[:, None], reached[:, None])
            for i, state in zip(rows, states):
                self.tracks[i].state = state
        column = np.full(len(self.tracks), np.nan)
        column[rows] = efforts
        self.efforts = np.hstack([self.efforts, column[:, None]])
        self.drop_redundant(rows)

    def sweep_point(self, tracks, T) -> tuple:
        """The least effort at T of each track, carried from its last point (``carry``): an array
        (NaN where it fails) and whether each track's own time lies below T (where not, it is not
        carried: neither a result nor a failure).  Where carrying fails, the step is halved once:
        the track is carried to the time halfway and from there to T.  Where nothing moves
        (``static``), a solve that needs no less than the track's last point slowed down to T
        (``policies.sweep_ends``) ends the track's sweep (``Track.ended``; the solve is recorded, the
        last point stays the track's): from then on its effort at a sweep time is that point's slowed
        down, with no solve, and its copies fill the front up to the sweep's end (``ended_copies``)."""
        efforts, reached = np.full(len(tracks), np.nan), np.ones(len(tracks), bool)
        for k, track in enumerate(tracks):
            if track.ended:  # its last point slowed down to T stands for it
                efforts[k] = slowed_effort(track.effort, track.last.law.T, T)
                continue
            if T <= track.last.law.T * (1.0 + T_SLACK):  # not yet reached
                reached[k] = False
                continue
            r = self.carry(track, T)
            if not r.ok and not self.stopped:
                half = self.carry(track, 0.5 * (track.last.law.T + T))
                self.stats.n_halved += 1
                if half.ok:
                    self.advance(track, half, f"{track.start.name} (half step)")
                    r = self.carry(track, T)
            if r.ok and self.static and sweep_ends(track.effort, track.last.law.T, r.F[1], r.F[0]):
                self.record(r, track, f"{track.start.name} (no lower than its last point slowed down: its sweep ends)")
                track.ended = True
                self.stats.n_ended += 1
                self.ends.append(Candidate(track.last.law.T, track.effort, track.last.ctrl, track.last.law,
                                           track.start.name, track.last, track))
                efforts[k] = slowed_effort(track.effort, track.last.law.T, T)
            elif r.ok:
                efforts[k] = self.advance(track, r, track.start.name)
        return efforts, reached

    def drop_redundant(self, rows) -> None:
        """Drop the tracks (of the rows ``rows``, in that order) that another shadows at the last two
        sweep times (``policies.drop_redundant``, on ``efforts`` and the tracks' space-time classes,
        ``signature``)."""
        states = [t.state for t in self.tracks]
        last = self.efforts[:, -2:]
        eligible = [i for i in rows if states[i] is not TrackState.DROPPED and last.shape[1] == 2
                    and not np.isnan(last[i]).any()]
        signatures = [None] * len(self.tracks)
        if len(eligible) >= 2:  # (only pairs of these reach the class test)
            for i in eligible:
                signatures[i] = self.signature(self.tracks[i].last)
        for track, state in zip(self.tracks, drop_redundant(self.efforts, states, signatures, order=rows)):
            track.state = state

    def carry(self, track, T) -> Outcome:
        """The least effort at T of a track, from its last point: warm-started (its variables and
        multipliers), else from its trajectory alone, both stopped past ``GIVE_UP``; else (or should
        the effort have risen by more than ``RESTART_RISE``) from the start re-timed."""
        r = self.solve("min_effort", track, T=T, warm=track.last, give_up=GIVE_UP)
        if not r.ok:  # the multipliers of the last point misled it: from its trajectory alone
            r = self.solve("min_effort", track, T=T, origin=track.last, give_up=GIVE_UP)
            self.stats.n_restarts += 1
        if r.ok and r.F[1] > (1.0 + RESTART_RISE) * track.effort:  # stuck above its effort at
            # a lower time (a slower trajectory needs less effort, unless moving obstacles say
            # otherwise): the start itself, re-timed to T
            cold = self.solve("min_effort", track, T=T)
            self.stats.n_restarts += 1
            if cold.ok and cold.F[1] < r.F[1]:
                r = cold
        return r

    # -- 4. walks ----------------------------------------------------------------------------------

    def walk_floor(self) -> float | None:
        """How far below the least time found the walks go where no track found its own: the route's
        time bound (``world.routes.route_time_bound``, a lower bound of every trajectory's) times
        1 + ``T_SLACK``; None where there is no bound (a moving goal)."""
        bound = route_time_bound(self.scene)
        return None if bound is None else bound["time"] * (1.0 + T_SLACK)

    def walks(self, times) -> None:
        """Every track whose least time was not found (``Track.walk``) walked down ``times``
        (``walk_down``, step 4), the sweep's efforts there at hand."""
        for track in self.tracks:
            if track.walk and not self.stopped:
                self.walk_down(track, times)

    def walks_below(self, floor: float) -> None:
        """Every track walked on from its own fastest point found so far towards ``floor`` (s: the
        route's time bound, ``walk_floor``), after the walks of step 4, which it leaves as they were
        (``walk_on``)."""
        top = min(c.T for c in self.found)  # the least time found: the walks begin below it
        for track in self.tracks:
            own = [c for c in self.found if c.track is track and c.solution is not None]
            if own and not self.stopped:
                self.walk_on(track, min(own, key=lambda c: c.T), top, floor)

    def walk_on(self, track, point, top: float, floor: float) -> None:
        """Least-effort solves below ``top`` (s, the least time found on any track), the first at
        ``WALK_RATIO`` times it warm from the track's fastest point found (``point``, a ``Candidate``),
        each next at ``WALK_RATIO`` times the one before, warm from it, or, where that would leave less
        than half the gap to ``floor`` (s, the route's bound), at half that gap (so a least time within
        1 / ``WALK_RATIO`` of the bound is still walked towards it: the 100 m warehouse's pair 1, 762.9 s
        against 693.4 s), until within ``WALK_NEAR`` of the floor; a step that fails is tried at the
        square root of its ratio and of its share of the gap, at most ``WALK_HALVINGS`` times (then the
        walk ends); then the least time from the lowest point
        reached, and the least effort there, as ``walk_down``'s.  The walk stops early as
        ``walk_down``'s does (``policies.walk_stops``)."""
        warm, T, ratio, keep, halvings = point.solution, min(top, point.T), WALK_RATIO, 0.5, 0
        walked, others, lowest = [], [], None
        while T > floor * (1.0 + WALK_NEAR) and not self.stopped:
            T_next = max(T * ratio, floor + keep * (T - floor))  # near the floor: half the gap to it
            r = self.solve("min_effort", track, T=T_next, warm=warm)
            if not r.ok:
                if halvings == WALK_HALVINGS:
                    break
                ratio, keep, halvings = float(np.sqrt(ratio)), float(np.sqrt(keep)), halvings + 1
                continue
            T, warm, lowest = T_next, r.solution, r.solution
            if self.walked_to(r, T, track, walked, others):
                return
        if lowest is not None:
            self.fastest_below(track, lowest)

    def walk_down(self, track, times, origin=None) -> None:
        """Least-effort solves at the given times below a track's first point, from the highest
        down, each warm-started from the one above, until one fails, then the least time from the
        lowest point reached (a continuation towards the least time for a track whose minimum-time
        solve did not converge); from ``origin`` (a solution of the track's; default its first
        point).  The walk stops early, with no least-time solve, once the track's effort is more
        than ``PRUNE_FACTOR`` times the least another track found at the same time (the sweep's, to
        ``REPEAT_T``) at two times in a row (``policies.walk_stops``), as the sweep drops such a
        track."""
        origin = track.first if origin is None else origin  # where the walk begins
        warm, walked, others = None, [], []
        for T in np.sort(times[times < origin.law.T * (1.0 - T_SLACK)])[::-1]:
            r = self.solve("min_effort", track, T=T, warm=origin if warm is None else warm)
            if not r.ok:
                break
            warm = r.solution
            if self.walked_to(r, T, track, walked, others):
                return
        if warm is not None:
            self.fastest_below(track, warm)

    def walked_to(self, r, T, track, walked, others) -> bool:
        """Record a walk's converged step ``r`` at ``T`` (s) and its effort beside the least another
        track found there; True where the walk stops (``policies.walk_stops``)."""
        self.record(r, track, f"{track.start.name} (down)")
        walked.append(r.F[1])
        others.append(self.least_other_effort(T, track))
        if walk_stops(walked, others):
            self.stats.n_walks_stopped += 1
            return True
        return False

    def fastest_below(self, track, lowest) -> None:
        """The end of a walk: from its lowest point reached (``lowest``, a solution), the least time,
        which may lie lower still, and, if it does, the least effort at it (1 + ``T_SLACK``)."""
        r = self.solve("min_time", track, warm=lowest)
        if r.ok and r.F[0] < lowest.law.T * (1.0 - T_SLACK):
            r2 = self.solve("min_effort", track, T=r.F[0] * (1.0 + T_SLACK), warm=r.solution)
            self.record(r2 if r2.ok else r, track, f"{track.start.name} (down, fastest)")

    def least_other_effort(self, T, track) -> float:
        """The least effort found at T (to ``REPEAT_T``) on another track than ``track``; inf if none."""
        return min((c.effort for c in self.found
                    if c.track is not None and c.track is not track and abs(c.T - T) <= REPEAT_T), default=np.inf)

    # -- 5. gaps and copies ------------------------------------------------------------------------

    def split_gaps(self, T_min, extra=()) -> None:
        """Solve in the middle of every gap of the front that the faster neighbour's time-scaled
        copy does not fill: where that copy, slowed to the slower neighbour's time, needs more than
        ``GAP_RATIO`` times the slower neighbour's effort (``policies.choose_gaps``: the front falls
        faster there than slowing down does, as where the geometry changes or a moving goal shears
        every copy), carried from the faster neighbour (``carry``); again on the new gaps, at most
        ``points`` solves in all.  Gaps no wider than the copies' spacing are left alone
        (``policies.wide_gaps``), and a gap is looked at once.  ``extra``: checked copies that join
        the front looked at (``ended_copies``: where a track's sweep ended, its slowed last point's
        copies, from which no gap is solved: the rule ended those solves)."""
        budget, tried = self.options.points, set()
        width = max(self.options.fill, 1e-3) * T_min
        extra = list(extra)
        while budget > 0 and not self.stopped:
            pool = self.found + extra
            F, keep = front(pool)
            wide = wide_gaps(F[keep, 0], width)
            slowed = np.full(len(wide), np.nan)  # the faster neighbour's copy's effort (NaN: failed its check)
            looked = []
            for k, (i, j) in enumerate(zip(keep[:-1], keep[1:])):
                c = pool[i]
                if c.solution is None or (c, pool[j]) in tried or not wide[k]:
                    continue
                tried.add((c, pool[j]))
                looked.append(k)
                E, ok, _, _ = self.check(*self.slowed(c.ctrl, c.law, pool[j].T))
                if ok:
                    slowed[k] = E[1]
            chosen = choose_gaps(F[keep, 1], slowed)
            gaps = [k for k in looked if chosen[k]]
            if not gaps:
                return
            for k in gaps[:budget]:
                c, T = pool[keep[k]], 0.5 * (pool[keep[k]].T + pool[keep[k + 1]].T)
                probe = Track(c.track.start, margins=c.track.margins, last=c.solution, effort=float(c.effort))
                r = self.carry(probe, T)
                self.stats.n_split += 1
                budget -= 1
                if r.ok:
                    self.advance(probe, r, f"{c.track.start.name} (gap)")

    def slowed(self, ctrl, law, T):
        """The trajectory (ctrl, law) slowed down to the travel time T >= its own: the same path and
        local time laws, every duration times T / law.T.  Where the goal moves, the path must end
        where the goal is at T: in ``full`` mode the control polygon is sheared, control point i
        moved by w_i times the goal's displacement, w_i rising linearly in i from 0 at the start to
        1 at the goal (0 for the first two and 1 for the last two with a start or goal heading, whose
        directions then stay as they were); in ``retime`` mode, whose paths are the search's, only
        the last control point moves, as in the NLP."""
        law = PiecewiseLaw(law.h * (T / law.T), law.A)
        if np.any(self.scene.goal_velocity != 0.0):
            shift = self.scene.goal_at(law.T) - ctrl[-1]
            n = len(ctrl)
            if self.options.mode == "retime":
                w = (np.arange(n) == n - 1).astype(float)
            else:
                first = 1 if self.scene.start_heading is not None else 0
                if self.scene.start_departure is not None:  # the straight stretch's points stay on their ray
                    first = (n - 3) // self.scene.segments + 2
                last = n - 2 if self.scene.goal_heading is not None else n - 1
                w = np.clip((np.arange(n) - first) / (last - first), 0.0, 1.0)
            ctrl = ctrl + w[:, None] * shift
        return ctrl, law

    def ended_copies(self) -> list:
        """Checked time-scaled copies (``Candidate`` s with no solution) of the last point of every
        track whose sweep ended (``ends``, ``sweep_point``), up to the sweep's last time
        (``sweep_end``), at evenly spaced times no more than ``fill`` T_min apart, the last at the
        sweep's end: they stand for the solves the track no longer makes (the same path and local time
        laws, ``slowed``; in a static scene every copy passes its check, which is made as for any
        other).  None where no track's sweep ended."""
        out = []
        if not self.ends or self.sweep_end is None:
            return out
        step = self.options.fill * min(c.T for c in self.found)
        for end in self.ends:
            n = int(np.ceil((self.sweep_end - end.T) / step))
            if not self.checked_copies(end, end.T + (self.sweep_end - end.T) * np.arange(1, n + 1) / max(n, 1), out):
                break
        return out

    def fill_in(self, candidates, keep) -> list:
        """Checked time-scaled copies (``Candidate`` s with no solution) of the front members ``keep``
        (indices into ``candidates``, sorted by travel time): each gap between neighbours wider than
        ``fill`` T_min gets copies of the faster neighbour at evenly spaced times, as few as leave no
        gap wider (the same path and local time laws, ``slowed``: speeds fall as T_i / T,
        accelerations and torques as (T_i / T)^2, the effort exactly as (T_i / T)^3).  Each copy is
        checked like any NLP result (moving obstacles may now be in the way) and kept only if it
        passes."""
        out = []
        if self.options.fill <= 0.0 or len(keep) < 2:
            return out
        step = self.options.fill * candidates[keep[0]].T
        for i, j in zip(keep[:-1], keep[1:]):
            T_i, T_j = candidates[i].T, candidates[j].T
            n = int(np.ceil((T_j - T_i) / step)) - 1
            if not self.checked_copies(candidates[i], T_i + (T_j - T_i) * np.arange(1, n + 1) / (n + 1), out):
                break
        return out

    def checked_copies(self, c, times, out) -> bool:
        """Append to ``out`` the copies of candidate ``c`` slowed down to each of ``times`` (``slowed``)
        that pass the check (``Candidate`` s with no solution, named after ``c``); False where a stop
        was asked before the last of them (the copies made until then are kept)."""
        for T in times:
            if self.stop_asked():
                return False
            ctrl, law = self.slowed(c.ctrl, c.law, T)
            F, ok, _, _ = self.check(ctrl, law)
            self.stats.n_copies += 1
            if ok:
                out.append(Candidate(F[0], F[1], ctrl, law, f"{c.name}, slowed"))
        return True

    # -- 6. the exported front ---------------------------------------------------------------------

    def exported_front(self, candidates) -> tuple:
        """The front of ``candidates`` whose every member passes the planner's last check
        (``verify``, on a grid ``VERIFY_FACTOR`` times the NLP's samples, which the check of each
        solve, ``check``, does not contain): a member that fails it is left out and the front taken
        again without it, so that a point it dominated takes its place.  Objectives (n, 2) of
        ``candidates``, the front's indices sorted by travel time, its trajectories and their
        ``verify`` results."""
        failed, checks, built = np.zeros(len(candidates), bool), {}, {}
        while True:
            F, keep = front(candidates, ~failed)
            fresh = [i for i in keep if i not in checks]
            if not fresh:
                return F, keep, [built[i] for i in keep], [checks[i] for i in keep]
            for i in fresh:
                built[i] = Trajectory.from_law(self.model, candidates[i].ctrl, candidates[i].law)
                checks[i] = verify(built[i])
                failed[i] = not checks[i]["feasible"]
                self.stats.n_failed_final_check += int(failed[i])

    # -- solves, checks and what the phases share --------------------------------------------------

    def solve(self, kind, track, T=None, warm=None, origin=None, give_up=None) -> Outcome:
        """One solve for a track (``Solver.solve``, or the ``solve`` hook)."""
        if self._solve is not None:
            return self._solve(self, kind, track, T=T, warm=warm, origin=origin, give_up=give_up)
        return self.solver.solve(kind, track, T=T, warm=warm, origin=origin, give_up=give_up)

    def stop_asked(self) -> bool:
        """Whether the refinement is to stop (``options.stop`` said so, now or before)."""
        self.stopped = self.stopped or (self.options.stop is not None and bool(self.options.stop()))
        return self.stopped

    def check(self, ctrl, law):
        """Objectives on the dense grid, whether every limit and clearance holds there, and per-limit
        excess ratios (speed, acceleration, jerk, torque) and the clearance shortfall (m): against
        the limits themselves and the clearance with the between-samples margin (the check's
        ``TrajectoryModel`` has no margin), on a grid ``options.dense`` times the NLP's.  Where the
        workspace's edge is a wall, its gap counts as a clearance (the NLP's wall rows share the
        clearance margin), and a result too near it is counted (``n_wall_checks_failed``)."""
        ev = self.check_model.evaluate_law(ctrl, law)
        G = ev.G[0]
        ok = bool(np.all(G <= 0.0) and np.all(np.isfinite(ev.F)))
        R = self.scene.robot.radius
        nk = self.check_model.n_kinematic  # the four limits and the optional ones, then the clearances
        clear = G[self.check_model.clearance_columns]
        wall = self.check_model.workspace_column
        if wall is not None:
            self.stats.n_wall_checks_failed += int(G[wall] > 0.0)
            clear = np.append(clear, G[wall])
        shortfall = float(max(0.0, clear.max() * R)) if clear.size else 0.0
        return ev.F[0], ok, fold_excess(np.exp(np.maximum(G[:nk], 0.0)), self.check_model.optional_limits), shortfall

    def advance(self, track, outcome: Outcome, label) -> float:
        """Make a solve's result the track's last point, record it; its effort."""
        track.last, F = outcome.solution, outcome.F
        track.effort = float(F[1])
        self.record(outcome, track, label)
        return track.effort

    def record(self, outcome: Outcome, track, label) -> None:
        """Add a checked solve's result for a track to ``found`` (with the solution and the track,
        which a solve in a gap after it starts from), and report it as ``label``."""
        sol, F = outcome.solution, outcome.F
        self.found.append(Candidate(F[0], F[1], sol.ctrl, sol.law, track.start.name, sol, track))
        self.progress(f"  refine: {label}: T = {F[0]:.3f} s, effort = {F[1]:.4g}")

    def same_path(self, a, b) -> bool:
        """Whether two trajectories (starts or solutions) run along the same path: within one footprint
        radius of each other at every one of 64 evenly spread path parameters."""
        u = np.linspace(0.0, self.model.curve.n_spans, 64)
        pa = self.model.curve.evaluate_at(a.ctrl, u, order=0)[0]
        pb = self.model.curve.evaluate_at(b.ctrl, u, order=0)[0]
        return bool(np.max(np.linalg.norm(pa - pb, axis=1)) < self.scene.robot.radius)

    def signature(self, sol) -> np.ndarray:
        """The space-time class of a trajectory: the angles it turns around every obstacle, each
        obstacle's interior point moving with it (``world.routes.winding_angles`` with times), on
        33 samples per span."""
        law = sol.law.local(np.linspace(0.0, 1.0, 33))
        u = (np.arange(law.t.shape[1])[:, None] + law.xi[0]).ravel()
        P = self.model.curve.evaluate_at(sol.ctrl, u, order=0)[0]
        return winding_angles(P, self.class_refs[0], law.t[0].ravel(), self.class_refs[1])


def refine(problem, front_X, front_F, options: RefineOptions | None = None, progress=None) -> RefineResult:
    """Refine an evolutionary front of a ``WMRProblem`` into a near-optimal front (see the module docstring).

    Parameters
    ----------
    problem : WMRProblem
    front_X : ndarray, shape (n, n_var)
        Feasible decision vectors of the evolutionary front (may be empty: ``full`` then starts from
        the straight line only).
    front_F : ndarray, shape (n, 2)
    options : RefineOptions, optional
    progress : callable, optional
        Called with one line of text per trajectory found.

    Returns
    -------
    RefineResult
    """
    options = RefineOptions() if options is None else options
    front_X = np.asarray(front_X, dtype=float).reshape(-1, problem.n_var)
    factor = span_factor(problem, front_X, options)
    long_path = factor != options.factor
    if long_path:
        progress = progress or (lambda line: None)
        max_iter = long_path_iterations(options.max_iter, factor, options.factor)
        progress(f"  refine: {factor} spans per segment (not {options.factor}), for samples at most "
                 f"{options.spacing:g} footprint radii apart along the front's longest path; IPOPT's "
                 f"iteration cap {max_iter} (not {options.max_iter}), the clearance rows' reach "
                 f"{long_path_reach(options.spacing, options.dense):.3g} of the full")
        options = replace(options, factor=factor, max_iter=max_iter)
    return Sweep(problem, options, progress, long_path=long_path).run(front_X, front_F)


def long_path_iterations(max_iter: int, factor: int, base: int) -> int:
    """IPOPT's iteration cap per solve where ``span_factor`` raised the spans per segment from ``base``
    to ``factor``: ``max_iter`` times factor / base (rounded up), the same cap per span."""
    return int(np.ceil(max_iter * factor / base)) if factor > base else int(max_iter)


def span_factor(problem, front_X, options: RefineOptions) -> int:
    """Spans of the refined path per segment: ``options.factor``, or more where the NLP's samples
    (``options.m`` per span) would lie more than ``options.spacing`` footprint radii apart along the
    longest path among the decision vectors ``front_X`` (n, n_var) (its polyline through the search's
    samples; the straight line where there are none)."""
    if not np.isfinite(options.spacing):
        return options.factor
    scene = problem.scene
    if len(front_X):
        pos = problem.model.sample(np.asarray(front_X, dtype=float)).pos.reshape(len(front_X), -1, 2)
        length = float(np.max(np.sum(np.linalg.norm(np.diff(pos, axis=1), axis=-1), axis=1)))
    else:
        length = float(np.linalg.norm(np.asarray(scene.goal) - np.asarray(scene.start)))
    per_span = scene.robot.radius * options.spacing * (options.m - 1)  # m of path per span at that spacing
    return int(max(options.factor, np.ceil(length / (scene.segments * per_span))))
