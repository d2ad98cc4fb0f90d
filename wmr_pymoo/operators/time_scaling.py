"""The adaptive HMODE's time-scaling island: trials that are a member's own path, run slower or faster.

On a trajectory problem whose decision vector ends with the segment durations (``WMRProblem``: the
free control points, then ``h_1 .. h_S``), multiplying every duration by the same ``c > 0`` keeps the
path and runs it ``c`` times slower: the time law of ``model/timelaw.py`` is then exactly
``u_c(t) = u(t / c)`` (its junction rates ``2 / (h_j + h_{j+1})`` and its ``beta`` scale with
``1 / c``), so ``T -> c T``, speeds scale as ``c**-1``, accelerations and torques as ``c**-2``, jerks as
``c**-3``, and the effort, ``sum_s h_s \\int (tau / tau_max)^2``, as ``c * c**-4 = c**-3``.  One path
therefore gives a whole curve of the time/effort trade-off, and the graded limit constraints ``G_k =
ln(ratio_k (1 + margin))`` move as ``G_k(c) = G_k - p_k ln c`` (``SCALING_POWERS``): every limit
with ``p_k > 0`` is just met at ``c_fast = exp(max_k G_k / p_k)``, the fastest feasible run of that
path.  The clearances are not predicted: where obstacles and goal stand still the samples' positions
are the same and the between-samples margin's ``v dt / 2`` is invariant, but its ``a_max dt^2 / 8``
grows as ``c**2``, and moving obstacles or a moving goal meet the path at other times; a scaled
trial is evaluated like any other, and the survival decides.

``time_scaled_trials`` makes one trial per parent: the parent's fastest feasible run (``c = c_fast``),
or with probability ``slow`` (``Adaptation.time_scaling_slow``, default 0) a run ``c = c_fast * rho**u``
(``u ~ U[0, 1)``), ``rho`` the spread of travel times over the best members (``T_max / T_min``), so the
trials cover the front's range from its fast end; ``c`` is kept where every duration stays within its
bounds (there the scaling is exact).
The DE and SBX islands move the paths; this island moves each path along its own trade-off curve,
which a variation of the variables one at a time or by random differences rarely does exactly.

The island's parents are mostly not members (``Adaptation.time_scaling_rejected``, default 1): they
are the trials the last survival rejected whose paths clear every obstacle, ranked by the objectives
``fastest_runs`` predicts at their fastest feasible run.  A DE trial with a good path but durations
too short for its limits is infeasible and dies in the survival (feasibility rules); run at its
``c_fast`` it meets its limits exactly, and may be faster than any member.

``time_structure(problem)`` reads that structure from a problem (``problem.model.n_coord``, the
duration bounds, ``problem.constraint_names``); None for any other problem, which then has no such
island (the standard test problems).

Plain NumPy with an explicit ``random_state`` (``numpy.random.Generator``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wmr_pymoo.trajectory.model import LIMIT_KIND

__all__ = ["SCALING_POWERS", "TimeStructure", "fastest_runs", "fastest_scale", "scale_limits", "time_scaled_trials",
           "time_structure"]

#: How a limit's ratio to its bound scales when every duration is multiplied by ``c``: ``ratio * c**-p``
#: (``trajectory.model.LIMIT_KIND``, where each limit is declared).  ``motor`` (the DC motor's line,
#: ``tau / tau_stall + omega / omega_0 <= 1``) mixes ``c**-2`` and ``c**-1``; 1 is its slower part (the
#: prediction is then exact or conservative when slowing down).  A constraint not named here
#: (clearances, workspace, straight stretches) is taken as unchanged.
SCALING_POWERS = {name: power for name, (_, power) in LIMIT_KIND.items()}
#: Relative step beyond ``c_fast``, so that the limit met exactly is not missed by rounding.
FAST_SLACK = 1e-9
#: Least ``|ln c|`` of a trial at the fastest run: a parent already at its fastest gets a spread draw
#: instead (a trial equal to its parent would waste an evaluation).
MIN_LOG_STEP = 1e-6


@dataclass(frozen=True)
class TimeStructure:
    """Where the durations are in a decision vector and how each constraint moves with the time scale.

    Attributes
    ----------
    start : int
        The durations are the columns ``start:`` of the decision vector (s).
    lo, hi : ndarray, shape (n_durations,)
        Their bounds (s).
    powers : ndarray, shape (n_constr,)
        ``p_k`` of each column of ``G`` (``SCALING_POWERS``; 0: unchanged).
    """

    start: int
    lo: np.ndarray
    hi: np.ndarray
    powers: np.ndarray


def time_structure(problem) -> TimeStructure | None:
    """The ``TimeStructure`` of a trajectory problem (it has ``model.n_coord``, the number of the
    decision vector's coordinates before the durations, and ``constraint_names``), else None."""
    model = getattr(problem, "model", None)
    names = getattr(problem, "constraint_names", None)
    start = getattr(model, "n_coord", None)
    if model is None or names is None or not isinstance(start, (int, np.integer)):
        return None
    xl, xu = np.asarray(problem.xl, float), np.asarray(problem.xu, float)
    if not 0 <= start < len(xl) or not np.all(np.isfinite(xl[start:])) or not np.all(xl[start:] > 0):
        return None
    powers = np.array([SCALING_POWERS.get(n, 0.0) for n in names], dtype=float)
    if not np.any(powers > 0):
        return None
    return TimeStructure(int(start), xl[start:].copy(), xu[start:].copy(), powers)


def fastest_scale(G, powers):
    """``c_fast = exp(max_k G_k / p_k)`` over the constraints with ``p_k > 0``: the time scale at which
    the tightest limit is just met (below 1: the trajectory can run faster).

    Parameters
    ----------
    G : ndarray, shape (m, n_constr)
        Graded constraints (``<= 0`` feasible) of the trajectories.
    powers : ndarray, shape (n_constr,)

    Returns
    -------
    ndarray, shape (m,)
    """
    G = np.asarray(G, float).reshape(len(G), -1)
    k = np.asarray(powers) > 0
    return np.exp(np.max(G[:, k] / np.asarray(powers)[k], axis=1))


def scale_limits(h, lo, hi):
    """The scales ``c`` that keep every duration within its bounds: ``[max(lo / h), min(hi / h)]``.

    ``h`` shape (m, S) (s, positive); returns two arrays of shape (m,)."""
    h = np.asarray(h, float)
    return np.max(lo / h, axis=1), np.min(hi / h, axis=1)


def fastest_runs(F, G, X, structure: TimeStructure):
    """Which evaluated trajectories have a fastest feasible run that the scaling predicts, at what
    scale, and the objectives predicted there.

    A trajectory qualifies when its objectives are finite, every constraint the scaling does not
    move (``p_k = 0``: the clearances, the workspace) is met, and ``c_fast`` keeps every duration
    within its bounds (where the scaling is exact).  Its run at ``c_fast`` then meets every limit
    (``G_k - p_k ln c_fast <= 0``) and has ``T c_fast`` and effort ``E c_fast**-3``; whether it still
    clears the obstacles is left to its evaluation (the between-samples margin's ``a dt^2 / 8``
    and moving obstacles change with the scale).

    Parameters
    ----------
    F : ndarray, shape (m, 2)
        Travel time (s) and effort of each trajectory.
    G : ndarray, shape (m, n_constr)
    X : ndarray, shape (m, n_var)
    structure : TimeStructure

    Returns
    -------
    keep : ndarray of bool, shape (m,)
    c : ndarray, shape (m,)
        ``c_fast`` of each trajectory (of every row, kept or not).
    P : ndarray, shape (m, 2)
        ``(T c_fast, E c_fast**-3)``.
    """
    F = np.asarray(F, float).reshape(len(X), -1)
    G = np.asarray(G, float).reshape(len(X), -1)
    c = fastest_scale(G, structure.powers)
    lo, hi = scale_limits(np.asarray(X, float)[:, structure.start:], structure.lo, structure.hi)
    fixed = structure.powers <= 0
    keep = np.all(np.isfinite(F), axis=1) & np.all(G[:, fixed] <= 0, axis=1) & (c >= lo) & (c <= hi)
    P = np.column_stack([F[:, 0] * c, F[:, 1] * c ** -3.0])
    return keep, c, P


def time_scaled_trials(X, G, parents, structure: TimeStructure, spread: float, random_state, slow: float = 0.0):
    """Trials that are the parents' paths with every duration multiplied by one scale per trial.

    Parameters
    ----------
    X : ndarray, shape (n_pop, n_var)
    G : ndarray, shape (n_pop, n_constr)
        The members' graded constraints.
    parents : ndarray of int, shape (m,)
    structure : TimeStructure
    spread : float >= 1
        Largest ratio of a slower draw to ``c_fast`` (``rho``: the best members' ``T_max / T_min``).
    random_state : numpy.random.Generator
    slow : float in [0, 1]
        Probability of a slower draw ``c_fast * spread**u``; otherwise the fastest run ``c_fast``.

    Returns
    -------
    trial : ndarray, shape (m, n_var)
        Paths unchanged; durations ``c h`` within their bounds.
    c : ndarray, shape (m,)
        The scale of each trial.

    Notes
    -----
    Draws, in order: ``m`` uniforms (fastest run or spread draw), ``m`` uniforms (the spread's ``u``).
    """
    parents = np.asarray(parents, dtype=np.intp)
    m = len(parents)
    trial = np.array(X[parents], dtype=float)
    if m == 0:
        return trial, np.empty(0)
    s = structure.start
    h = trial[:, s:]
    log_fast = np.log(fastest_scale(np.asarray(G)[parents], structure.powers)) + FAST_SLACK
    at_fast = random_state.random(m) >= slow
    u = random_state.random(m)
    at_fast &= np.abs(log_fast) >= MIN_LOG_STEP
    log_c = log_fast + np.where(at_fast, 0.0, u * np.log(max(float(spread), 1.0)))
    c_lo, c_hi = scale_limits(h, structure.lo, structure.hi)
    c = np.clip(np.exp(log_c), c_lo, np.maximum(c_lo, c_hi))
    trial[:, s:] = np.clip(h * c[:, None], structure.lo, structure.hi)
    return trial, c
