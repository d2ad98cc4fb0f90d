"""The refinement sweep's rules, as pure functions of tables of efforts (``sweep.py`` applies them).

* ``prune``: which tracks the sweep stops carrying, from their efforts at each sweep time (a track
  that failed or was more than ``PRUNE_FACTOR`` times the best twice running);
* ``drop_redundant``: which tracks repeat another's trade-offs (``TWIN_EFFORT``) or lose to one of
  their own space-time class, at the last two sweep times;
* ``slowed_effort``, ``sweep_ends``: what a trajectory slowed down needs, and whether a static track's
  sweep ends (a solve no lower than its last point slowed down to that time);
* ``walk_stops``: whether a walk down stops (``PRUNE_FACTOR`` times another track's efforts twice
  running);
* ``wide_gaps``, ``choose_gaps``: which gaps of the front are solved in (``GAP_RATIO``);
* ``front_indices``: the non-dominated members of a set of objectives, by travel time;
* ``reach_fraction``: how much of the between-samples reach the NLP's clearance rows keep
  (``REACH_SAFETY``).

Efforts are float arrays with NaN where there is none (a failed solve, a time not reached, a track
not carried); no function here solves, checks or reads a trajectory.
"""
from __future__ import annotations

import numpy as np

from wmr_pymoo.indicators import non_dominated_mask
from wmr_pymoo.refine.tracks import TrackState

#: In the sweep, a start whose effort exceeds this many times the best start's at two travel times in
#: a row is not carried further (its neighbours of the front are another start's).
PRUNE_FACTOR = 2.0

#: Two tracks whose efforts agree to this relative tolerance at two sweep times in a row are one
#: trade-off: only the better is carried on (``drop_redundant``).
TWIN_EFFORT = 0.02

#: After the sweep, a gap of the front is solved in its middle when the faster neighbour slowed to
#: the slower neighbour's time needs more than this many times the slower neighbour's effort
#: (``choose_gaps``): the time-scaled copies then leave the front that far above its trade-offs, at
#: worst.
GAP_RATIO = 1.25

#: The NLP's clearance rows keep this many times what the dense check needs of the between-samples
#: reach (``reach_fraction``): 1, no more than the check and a straight chord's dip need (on
#: corridor_bend, seeds 1-3: effort at equal T 1.487 x the reference's on every seed with 1, 1.482-1.537
#: with 1.5; HV 0.985 against 0.975-0.977; 22-23 solves against 27-28).
REACH_SAFETY = 1.0

#: ... where the full reach would take at least this share of the spare per side of the narrowest
#: passage the starts go through (``reach_fraction``); elsewhere they keep the full reach.
NARROW_SHARE = 0.5

_NEXT = {TrackState.ACTIVE: TrackState.BEHIND, TrackState.BEHIND: TrackState.DROPPED}


def prune(states, efforts, reached=None, factor: float = PRUNE_FACTOR) -> list:
    """The tracks' states after the sweep times of ``efforts``.

    ``efforts``: (n_tracks, n_times), each column one sweep time in order, NaN where a track has
    no effort (its solve failed); ``reached`` (same shape, default all True): False where a track's
    own time lay above the sweep time (neither a result nor a failure: its state stays).  At each
    time, among the tracks not ``DROPPED``, one that failed or whose effort exceeds ``factor`` times
    the least there falls one state (``ACTIVE`` -> ``BEHIND`` -> ``DROPPED``), any other becomes
    ``ACTIVE``.  A time where no track has an effort changes nothing (the sweep then tries the
    dropped tracks).
    """
    states = list(states)
    efforts = np.asarray(efforts, dtype=float).reshape(len(states), -1)
    reached = np.ones(efforts.shape, bool) if reached is None else np.asarray(reached, bool).reshape(efforts.shape)
    for j in range(efforts.shape[1]):
        carried = [i for i, s in enumerate(states) if s is not TrackState.DROPPED]
        values = [efforts[i, j] for i in carried if reached[i, j] and not np.isnan(efforts[i, j])]
        if not values:
            continue
        best = min(values)
        for i in carried:
            if reached[i, j]:
                e = efforts[i, j]
                states[i] = _NEXT[states[i]] if (np.isnan(e) or e > factor * best) else TrackState.ACTIVE
    return states


def drop_redundant(efforts, states, signatures, order=None, tol: float = TWIN_EFFORT) -> list:
    """The tracks' states once every redundant one is ``DROPPED``.

    ``efforts``: (n_tracks, n_times), NaN where a track has no effort; only its last two columns
    (sweep times) are read.  Track a is dropped when another track b, neither dropped, shadows it at
    both times: both efforts within ``tol`` of each other (relative to the lower; the same trade-off
    found twice) and a's the higher (or equal) at the last, or b's lower at both while both are of
    one space-time class (``signatures[a]``, ``signatures[b]``: winding angles, every one within pi),
    two local optima of one way round and past the obstacles.  Tracks of other classes stay: where
    they cross (ahead of a moving obstacle, then behind it) the front needs both.  Pairs are taken
    in ``order`` (row indices; default all rows) twice over, a before b, a track dropped no longer
    shadowing any other; ``signatures`` is read only for pairs that reach the class test.
    """
    states = list(states)
    efforts = np.asarray(efforts, dtype=float).reshape(len(states), -1)
    if efforts.shape[1] < 2:
        return states
    last = efforts[:, -2:]
    rows = range(len(states)) if order is None else list(order)
    for a in rows:
        for b in rows:
            if a == b or states[a] is TrackState.DROPPED or states[b] is TrackState.DROPPED:
                continue
            pairs = list(zip(last[a], last[b]))
            if np.isnan(last[a]).any() or np.isnan(last[b]).any() or last[a, 1] < last[b, 1]:
                continue  # (a is the higher now)
            if all(abs(x - y) <= tol * min(x, y) for x, y in pairs):
                states[a] = TrackState.DROPPED
                continue
            if not all(x > y for x, y in pairs):
                continue
            if np.max(np.abs(signatures[a] - signatures[b]), initial=0.0) < np.pi:
                states[a] = TrackState.DROPPED
    return states


def slowed_effort(effort: float, T_from: float, T: float) -> float:
    """The effort of a trajectory of effort ``effort`` and travel time ``T_from`` (s) slowed down to
    ``T`` (s): every duration times c = T / T_from, the same path and local time laws, so the torques
    fall as 1 / c^2 over a time c times longer: effort c^-3, exactly (the torques are inertial)."""
    return float(effort) * (float(T_from) / float(T)) ** 3


def sweep_ends(effort_before: float, T_before: float, effort: float, T: float) -> bool:
    """Whether a track's sweep ends at a solve (travel time ``T``, ``effort``) carried from its last
    point (``T_before``, ``effort_before``): where the solve needs no less than that point slowed down
    to T (``slowed_effort``), which is feasible at T wherever nothing moves, the solve added nothing
    the time-scaled copies do not give, and the solves further up, each warm from the one before,
    are taken to go the same way (the 100 m warehouse's pair 1: the solve at 1,271.5 s converged at
    5.30e-8, the copy of the 1,116.1 s point needs 4.76e-8, and the three solves after it, 5.9 s of
    CPU, all stayed above the copies)."""
    return bool(effort >= slowed_effort(effort_before, T_before, T))


def walk_stops(walk, others, factor: float = PRUNE_FACTOR) -> bool:
    """Whether a walk down stops: its efforts at its last two times (``walk``, in the order walked)
    each exceed ``factor`` times the least effort another track found at the same time (``others``,
    aligned with ``walk``; inf where none)."""
    walk, others = np.asarray(walk, dtype=float), np.asarray(others, dtype=float)
    return len(walk) >= 2 and bool(np.all(walk[-2:] > factor * others[-2:]))


def wide_gaps(T, width: float) -> np.ndarray:
    """Of a front's members sorted by travel time ``T``, the gaps k (between members k and k + 1)
    wider than ``width``: a gap no wider is left to the time-scaled copies."""
    return np.diff(np.asarray(T, dtype=float)) > width


def choose_gaps(E, slowed, ratio: float = GAP_RATIO) -> np.ndarray:
    """Of a front's members sorted by travel time (efforts ``E``), the gaps k (between members k and
    k + 1) to solve in: where member k slowed down to member k + 1's time (``slowed[k]``, its effort;
    NaN where that copy fails its check, and member k's own effort counts) needs more than ``ratio``
    times member k + 1's effort (the front falls faster there than slowing down does)."""
    E, slowed = np.asarray(E, dtype=float), np.asarray(slowed, dtype=float)
    need = np.where(np.isnan(slowed), E[:-1], slowed)
    return need > ratio * E[1:]


def front_indices(F, among=None) -> np.ndarray:
    """Indices of the non-dominated rows of objectives ``F`` (n, 2), sorted by travel time (stably),
    among the rows where the mask ``among`` is True, if given."""
    F = np.asarray(F, dtype=float).reshape(-1, 2)
    pool = np.arange(len(F)) if among is None else np.flatnonzero(among)
    keep = pool[non_dominated_mask(F[pool])] if len(pool) else np.empty(0, int)
    return keep[np.argsort(F[keep, 0], kind="stable")]


def reach_fraction(spacing: float, radius: float, dense: int, spare: float = np.inf,
                   safety: float = REACH_SAFETY, share: float = NARROW_SHARE) -> float:
    """The fraction of the between-samples reach r (the distance the robot covers within half a
    sample interval, r ~ spacing / 2) that the NLP's clearance rows keep above the footprint's
    radius, in (0, 1]: 1 (the full bound) unless r is at least ``share`` of ``spare`` (m, the room
    per side of the narrowest passage the starts' paths go through: its width less the footprint's
    diameter, halved), and there a fraction that still passes the sweep's dense check.

    The dense check (``dense`` times as many samples) asks r / ``dense`` at its own samples; between
    two NLP samples ``spacing`` apart on a straight chord, the distance to an obstacle's vertex dips
    below the samples' by at most spacing^2 / (8 d) <= spacing^2 / (8 radius) = r spacing / (4 radius)
    (sqrt(d^2 + (s/2)^2) <= d + s^2 / (8 d)).  So a fraction 1 / dense + spacing / (4 radius) of r
    suffices there; ``safety`` times that, at most 1 (a fraction 1: the full bound, which needs no check).
    Where the path bends towards an obstacle between samples the check finds the shortfall and the
    sweep raises the clearance margin (``Solver``), as for any limit.  Through a passage 2 cm wider
    per side than the footprint the full bound (about 1.5 cm at 13 samples per span) closed three
    quarters of it: the NLP then bent the path harder than it needed (docs/formulation.md).

    Elsewhere the full bound stays: on the shipped applications, whose ways leave far more room than
    that, a fraction moved the fronts by more than their quality allows (app2: effort at equal T
    1.19 -> 1.29 x the reference's, median over seeds, with a fraction 0.35 at a safety of 1.5).

    ``spacing``: m, the distance between neighbouring NLP samples; ``radius``: m, the footprint's.
    """
    if not (spacing >= 0.0 and radius > 0.0 and dense >= 1 and safety > 0.0 and share > 0.0 and spare == spare):
        raise ValueError(f"reach_fraction: expected spacing >= 0, radius > 0, dense >= 1, safety > 0, share > 0, "
                         f"a spare, got {spacing!r}, {radius!r}, {dense!r}, {safety!r}, {share!r}, {spare!r}")
    if spacing / 2.0 < share * spare:
        return 1.0
    return _chord_fraction(spacing / radius, dense, safety)


def _chord_fraction(spacing: float, dense: int, safety: float) -> float:
    """safety (1 / dense + spacing / 4), at most 1: the fraction of the between-samples reach that a
    dense check ``dense`` times finer completes on a straight chord between samples ``spacing``
    footprint radii apart (``reach_fraction``)."""
    return float(min(1.0, safety * (1.0 / dense + spacing / 4.0)))


def long_path_reach(spacing: float, dense: int, safety: float = REACH_SAFETY) -> float:
    """The fraction of the between-samples reach that the NLP's clearance rows keep on a long path
    (where ``refine.sweep.span_factor`` raised the spans so that the samples lie at most ``spacing``
    footprint radii apart along it): ``reach_fraction`` at that spacing, safety (1 / dense +
    spacing / 4), at most 1; 0.875 at the defaults (3 radii, a check 8 times denser).  A constant of
    the options, not of the start and goal, so that the NLP compiled for one query serves the next.

    The full reach, about half the spacing (1.5 radii at cruise), asks 2.5 radii of clearance from
    every wall at every sample: on the 100 m warehouse's pair 1 the route bends along a wall where
    the map allows 0.25 m for a 0.105 m footprint, and every solve stopped 9 mm short there
    (docs/measurements.md); the sweep's dense check keeps the guarantee, as in narrow passages
    (``reach_fraction``'s bound on a straight chord between samples)."""
    return _chord_fraction(spacing, dense, safety)


def passage_spare(distance, points, radius: float, reach: float) -> float:
    """The room per side (m) of the narrowest passage through which a path runs: at each of its
    ``points`` (n, 2) clear of the obstacles by ``radius``, the free width along the direction away
    from the nearest obstacle (the distance to it, plus the distance to the first obstacle met along
    that direction, by sphere tracing up to ``reach`` m), less the footprint's diameter, halved; the
    least over the points, inf where no point has a second obstacle within reach.

    ``distance(P)``: (n_pieces, n) signed distances of points P (n, 2) to each obstacle piece (m).
    A pure function of the geometry it is given (no solve, no trajectory)."""
    P = np.asarray(points, dtype=float).reshape(-1, 2)
    D = np.asarray(distance(P), dtype=float).reshape(-1, len(P))
    if D.size == 0:
        return np.inf
    near = D.min(axis=0)
    P, D, near = P[near >= radius], D[:, near >= radius], near[near >= radius]
    if not len(P):
        return np.inf
    j = D.argmin(axis=0)
    h = 1e-5  # the nearest piece's own gradient (smooth outside it), by central differences
    grad = np.empty_like(P)
    for axis in (0, 1):
        e = np.zeros(2)
        e[axis] = h
        grad[:, axis] = (np.asarray(distance(P + e))[j, np.arange(len(P))]
                         - np.asarray(distance(P - e))[j, np.arange(len(P))]) / (2 * h)
    n = grad / np.maximum(np.linalg.norm(grad, axis=1, keepdims=True), 1e-12)
    t = np.zeros(len(P))  # along n from each point until another obstacle's surface (or beyond reach)
    for _ in range(64):
        d = np.asarray(distance(P + t[:, None] * n)).min(axis=0)
        t = np.where(d > 1e-5, t + np.maximum(d, 1e-5), t)
        if np.all((d <= 1e-5) | (t > reach)):
            break
    hit = t <= reach
    if not np.any(hit):
        return np.inf
    return float(np.min((near[hit] + t[hit] - 2.0 * radius) / 2.0))
