"""HMODE: heterogeneous multi-objective differential evolution as a pymoo algorithm.

Implements Section 3.2 and the Appendix pseudo-code of

    "Multi-objective optimal trajectory planning of a wheeled mobile robot
    using HMODE and NSGA-II" (the paper in ``/work/shared/paper``,
    file ``wmr_trajectory_hmode_nsga2.txt``; cited below as *the paper*).

Every generation the NP parents are split into ``len(variants)`` sub-populations
("nodes", five by default); node ``k`` produces one trial vector per member with
its own DE mutation (DE/rand/1, DE/rand/2, DE/current-to-best/1,
DE/rand-to-best/1, DE/TSDE), the scaling factors ``K`` and ``F`` are drawn anew
from ``U[F_range]`` once per generation, out-of-bounds mutants are generated
again, the trial vector is obtained by binomial crossover with ``CR`` and the
2 NP parents+trials are reduced to NP by pymoo's :class:`RankAndCrowding`
survival (constrained domination, crowding distance), i.e. the elitism of step
(5) of the pseudo-code.

The numerical kernels are plain NumPy functions that take an explicit
``random_state`` (:class:`numpy.random.Generator`); the pymoo classes
(:class:`HMODEMating`, :class:`HMODE`) only move data between pymoo
populations and the kernels.  Only the generator that pymoo 0.6.2 creates in
``Algorithm.setup`` (``np.random.default_rng(seed)``) and passes to
``mating.do(..., random_state=...)`` / ``survival.do(..., random_state=...)`` is
used, never the global ``np.random`` state, so equal seeds give identical runs
and a deep copy / pickle of the algorithm taken mid-run resumes identically.

See ``docs/hmode.md`` for the choices made where the paper is ambiguous.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pymoo.algorithms.base.genetic import GeneticAlgorithm
from pymoo.core.duplicate import DefaultDuplicateElimination, NoDuplicateElimination
from pymoo.core.infill import InfillCriterion
from pymoo.core.population import Population
from pymoo.core.repair import NoRepair
from pymoo.operators.sampling.rnd import FloatRandomSampling
from pymoo.operators.survival.rank_and_crowding import RankAndCrowding
from pymoo.util.display.multi import MultiObjectiveOutput
from pymoo.util.display.single import SingleObjectiveOutput
from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

__all__ = [
    "VARIANTS",
    "DEFAULT_VARIANTS",
    "HMODE",
    "HMODEMating",
    "MutationResult",
    "assign_nodes",
    "binomial_crossover",
    "bounce_back",
    "constrained_first_front",
    "de_mutation",
    "draw_best_indices",
    "draw_distinct_indices",
    "draw_scaling_factors",
    "generate_mutants",
    "hmode_trials",
]

# ---------------------------------------------------------------------------------------------
# Variant table
# ---------------------------------------------------------------------------------------------
#
# All five mutations of the paper have the form
#
#     N = X[A] + c1 * (X[B] - X[C]) + c2 * (X[D] - X[E])
#
# where A..E are columns of the per-mutant "source" index matrix S of shape (m, 8):
#
#     S[:, 0] = i (the target),  S[:, 1:6] = r1..r5,  S[:, 6] = best (= best1),  S[:, 7] = best2
#
# and c1 in {0, K}, c2 = F.  X[A] is the *base vector* (used by the bound fallback).

COL_I, COL_R1, COL_R2, COL_R3, COL_R4, COL_R5, COL_B1, COL_B2 = range(8)

#: name -> (A, B, C, D, E, uses_K, number of random indices r needed)
VARIANTS: dict[str, tuple[int, int, int, int, int, bool, int]] = {
    # N = X_r1 + F (X_r2 - X_r3)
    "rand/1": (COL_R1, COL_R1, COL_R1, COL_R2, COL_R3, False, 3),
    # N = X_r1 + K (X_r2 - X_r3) + F (X_r4 - X_r5)
    "rand/2": (COL_R1, COL_R2, COL_R3, COL_R4, COL_R5, True, 5),
    # N = X_i + K (X_best - X_r1) + F (X_r2 - X_r3)
    "current-to-best/1": (COL_I, COL_B1, COL_R1, COL_R2, COL_R3, True, 3),
    # N = X_r1 + K (X_best - X_i) + F (X_r2 - X_r3)
    "rand-to-best/1": (COL_R1, COL_B1, COL_I, COL_R2, COL_R3, True, 3),
    # N = X_r1 + K (X_best1 - X_r2) + F (X_best2 - X_r3)
    "tsde": (COL_R1, COL_B1, COL_R2, COL_B2, COL_R3, True, 3),
}

#: The five nodes of the paper, in the order of the Appendix (node 1 .. node 5).
DEFAULT_VARIANTS: tuple[str, ...] = (
    "rand/1",
    "rand/2",
    "current-to-best/1",
    "rand-to-best/1",
    "tsde",
)

_VARIANT_NAMES = tuple(VARIANTS)
_COLMAP = np.array([VARIANTS[v][:5] for v in _VARIANT_NAMES], dtype=np.intp)  # (n_variants, 5)
_USES_K = np.array([VARIANTS[v][5] for v in _VARIANT_NAMES], dtype=bool)


def variant_code(name: str) -> int:
    """Integer code of a variant name (index into :data:`VARIANTS`).

    Raises
    ------
    ValueError
        If ``name`` is not one of the keys of :data:`VARIANTS`.
    """
    try:
        return _VARIANT_NAMES.index(name)
    except ValueError:
        raise ValueError(
            f"unknown DE variant {name!r}; valid names are {list(_VARIANT_NAMES)}"
        ) from None


def n_random_indices(codes) -> int:
    """Number of mutually distinct random indices (r1, r2, ...) the given variants need."""
    return max(VARIANTS[_VARIANT_NAMES[c]][6] for c in np.unique(np.asarray(codes)))


# ---------------------------------------------------------------------------------------------
# Kernels (plain NumPy)
# ---------------------------------------------------------------------------------------------


def draw_scaling_factors(F_range, random_state):
    """Draw the generation's scaling factors ``K`` and ``F``.

    The paper (Appendix, step 4c): "K and F are scaling factors = rand[0.3, 0.9] = a
    random number in between 0.3 and 0.9 generated in every iteration"; Section 3.2:
    "The values of the scaling factors K and F are not same".  They are drawn
    independently, ``K`` first, then ``F``.

    Parameters
    ----------
    F_range : tuple of float
        ``(low, high)`` with ``0 <= low <= high``.
    random_state : numpy.random.Generator

    Returns
    -------
    K, F : float
        Each uniform in ``[low, high)`` (``low`` if ``low == high``).
    """
    lo, hi = float(F_range[0]), float(F_range[1])
    K, F = random_state.uniform(lo, hi, size=2)
    return float(K), float(F)


def draw_distinct_indices(targets, n_pop, k, random_state):
    """Draw ``k`` mutually distinct population indices per target, all different from it.

    For every row ``t`` an ordered uniform random sample without replacement of size
    ``k`` from ``{0, ..., n_pop - 1} \\ {targets[t]}`` (the random indices
    ``r1 .. rk`` of the DE mutations, drawn from the whole population).  Vectorised
    sequential sampling: column ``c`` is drawn uniformly from the ``n_pop - 1``
    non-target indices and the rows where it collides with an earlier column are
    re-drawn (only those rows) until all are distinct, which makes column ``c``
    uniform on the indices not used yet.

    Parameters
    ----------
    targets : array_like of int, shape (m,)
        Target indices ``i`` in ``[0, n_pop)``.
    n_pop : int
        Population size, ``n_pop >= k + 1``.
    k : int
        Number of indices per row, ``k >= 1``.
    random_state : numpy.random.Generator

    Returns
    -------
    R : ndarray of int, shape (m, k)
    """
    targets = np.asarray(targets, dtype=np.intp)
    m = len(targets)
    if k + 1 > n_pop:
        raise ValueError(f"need n_pop >= k + 1 distinct individuals, got n_pop={n_pop}, k={k}")
    R = random_state.integers(0, n_pop - 1, size=(m, k))
    R += R >= targets[:, None]  # skip the target: uniform on the other n_pop - 1
    for c in range(1, k):
        rows = np.flatnonzero(np.any(R[:, c : c + 1] == R[:, :c], axis=1))
        while len(rows) > 0:
            v = random_state.integers(0, n_pop - 1, size=len(rows))
            v += v >= targets[rows]
            R[rows, c] = v
            rows = rows[np.any(R[rows, c : c + 1] == R[rows, :c], axis=1)]
    return R


def draw_best_indices(pool, m, random_state):
    """Draw ``best1`` and ``best2`` for ``m`` mutants from the first front ``pool``.

    ``best`` (DE/current-to-best/1, DE/rand-to-best/1) and ``best1`` (DE/TSDE) are the
    first column, ``best2`` the second.  Both uniform on ``pool``; ``best1 != best2``
    whenever ``len(pool) >= 2`` (then ``best2`` is uniform on ``pool \\ {best1}``).

    Parameters
    ----------
    pool : array_like of int, shape (p,), p >= 1
        Population indices of the first non-dominated front.
    m : int
        Number of mutants.
    random_state : numpy.random.Generator

    Returns
    -------
    B : ndarray of int, shape (m, 2)
    """
    pool = np.asarray(pool, dtype=np.intp)
    p = len(pool)
    if p == 0:
        raise ValueError("the first-front pool must not be empty")
    j1 = random_state.integers(0, p, size=m)
    if p >= 2:
        j2 = (j1 + random_state.integers(1, p, size=m)) % p
    else:
        j2 = j1
    return np.stack([pool[j1], pool[j2]], axis=1)


def constrained_first_front(F, CV):
    """Indices of the first front under pymoo's constrained domination.

    If at least one individual is feasible (``CV <= 0``) this is the non-dominated
    front of the feasible individuals; otherwise (every individual infeasible, where
    constrained domination compares by violation only) the individuals with the least
    constraint violation.

    Parameters
    ----------
    F : ndarray, shape (n, n_obj)
    CV : ndarray, shape (n,) or (n, 1)
        Aggregated constraint violation (pymoo's ``CV``; 0 for feasible).

    Returns
    -------
    pool : ndarray of int, shape (p,), p >= 1
    """
    F = np.asarray(F, dtype=float)
    CV = np.asarray(CV, dtype=float).reshape(len(F))
    feas = np.flatnonzero(CV <= 0.0)
    if len(feas) == 0:
        return np.flatnonzero(CV == CV.min())
    if F.shape[1] == 1:
        f = F[feas, 0]
        return feas[f == f.min()]
    front = NonDominatedSorting().do(F[feas], only_non_dominated_front=True)
    return feas[np.asarray(front, dtype=np.intp)]


def assign_nodes(n_pop, n_nodes, mode, random_state, order=None):
    """Split the population into ``n_nodes`` sub-populations ("nodes").

    ``mode="random"``: a fresh random permutation of the population each generation is
    cut into ``n_nodes`` consecutive chunks.  ``mode="sorted"``: the chunks are cut
    from ``order`` (the population sorted best-first by rank, then crowding), so node 1
    receives the best-ranked targets.  If ``n_pop`` is not divisible by ``n_nodes`` the
    first ``n_pop % n_nodes`` nodes get one member more (``numpy.array_split``).

    Parameters
    ----------
    n_pop : int
        Population size, ``n_pop >= n_nodes``.
    n_nodes : int
    mode : {"random", "sorted"}
    random_state : numpy.random.Generator
        Used by ``"random"`` only.
    order : array_like of int, shape (n_pop,), optional
        Permutation used by ``"sorted"`` (default: ``0 .. n_pop - 1``, the population
        order).

    Returns
    -------
    node : ndarray of int, shape (n_pop,)
        ``node[i]`` in ``[0, n_nodes)`` is the node of population member ``i``.
    """
    if mode == "random":
        perm = random_state.permutation(n_pop)
    elif mode == "sorted":
        perm = np.arange(n_pop) if order is None else np.asarray(order, dtype=np.intp)
    else:
        raise ValueError(f"unknown node_assignment {mode!r}; use 'random' or 'sorted'")
    sizes = np.full(n_nodes, n_pop // n_nodes)
    sizes[: n_pop % n_nodes] += 1
    node = np.empty(n_pop, dtype=np.intp)
    node[perm] = np.repeat(np.arange(n_nodes), sizes)
    return node


def de_mutation(X, S, codes, K, F):
    """Evaluate the DE mutation formulas (no randomness).

    ``N[t] = X[A] + c1 (X[B] - X[C]) + c2 (X[D] - X[E])`` with ``(A, .., E)`` and
    ``c1 in {0, K}``, ``c2 = F`` given by :data:`VARIANTS` for variant ``codes[t]``
    and the columns of ``S`` (``i, r1..r5, best1, best2``).

    Parameters
    ----------
    X : ndarray, shape (n_pop, n_var)
    S : ndarray of int, shape (m, 8)
        Source indices per mutant; unused columns may hold any valid index.
    codes : ndarray of int, shape (m,)
        Variant codes (see :func:`variant_code`).
    K, F : float
        Scaling factors of the generation.

    Returns
    -------
    mutant : ndarray, shape (m, n_var)
    base : ndarray, shape (m, n_var)
        The base vector ``X[A]`` of each mutant.
    """
    codes = np.asarray(codes, dtype=np.intp)
    cols = _COLMAP[codes]  # (m, 5)
    P = np.take_along_axis(S, cols, axis=1)  # (m, 5)
    c1 = np.where(_USES_K[codes], K, 0.0)[:, None]
    base = X[P[:, 0]]
    mutant = base + c1 * (X[P[:, 1]] - X[P[:, 2]]) + F * (X[P[:, 3]] - X[P[:, 4]])
    return mutant, base


def bounce_back(mutant, base, xl, xu, random_state):
    """Bound fallback: replace every violating variable by a random point between the
    base vector and the violated bound.

    For ``mutant[t, j] < xl[j]``: ``xl[j] + u (base[t, j] - xl[j])``; for
    ``mutant[t, j] > xu[j]``: ``xu[j] - u (xu[j] - base[t, j])`` with ``u ~ U[0, 1)``
    drawn for every entry of the array.  Variables inside the bounds are unchanged
    (no clipping of the whole vector).  The base is first clipped into the bounds, so
    the result is always inside ``[xl, xu]``.

    Parameters
    ----------
    mutant, base : ndarray, shape (m, n_var)
    xl, xu : ndarray, shape (n_var,)
        Bounds (``-inf`` / ``inf`` allowed).
    random_state : numpy.random.Generator

    Returns
    -------
    repaired : ndarray, shape (m, n_var)
    """
    base = np.clip(base, xl, xu)
    u = random_state.random(mutant.shape)
    out = mutant.copy()
    lo = mutant < xl
    hi = mutant > xu
    XL = np.broadcast_to(xl, mutant.shape)
    XU = np.broadcast_to(xu, mutant.shape)
    out[lo] = XL[lo] + u[lo] * (base[lo] - XL[lo])
    out[hi] = XU[hi] - u[hi] * (XU[hi] - base[hi])
    return out


@dataclass
class MutationResult:
    """Outcome of :func:`generate_mutants`.

    Attributes
    ----------
    mutant : ndarray, shape (m, n_var)
        Final (in-bounds) noisy vectors.
    S : ndarray of int, shape (m, 8)
        Source indices of the last draw of each mutant (``i, r1..r5, best1, best2``).
    n_draws : ndarray of int, shape (m,)
        How often each mutant was drawn, ``1 .. max_retries + 1``.
    fallback : ndarray of bool, shape (m,)
        Mutants still out of bounds after ``max_retries`` re-draws, repaired by
        :func:`bounce_back`.
    """

    mutant: np.ndarray
    S: np.ndarray
    n_draws: np.ndarray
    fallback: np.ndarray


def _draw_sources(targets, n_pop, k, pool, random_state):
    m = len(targets)
    S = np.empty((m, 8), dtype=np.intp)
    S[:, COL_I] = targets
    R = draw_distinct_indices(targets, n_pop, k, random_state)
    S[:, 1 : 1 + k] = R
    S[:, 1 + k : 6] = R[:, :1]  # unused columns: any valid index
    S[:, 6:8] = draw_best_indices(pool, m, random_state)
    return S


def _out_of_bounds(M, xl, xu):
    return np.any((M < xl) | (M > xu), axis=1)


def generate_mutants(X, targets, codes, pool, K, F, xl, xu, max_retries, random_state, k=None):
    """Create one noisy vector per target, re-drawing out-of-bounds ones.

    Appendix step 4c: "If N > X_max or N < X_min then once again create a new N by
    using above mutation schemes."  A mutant with at least one variable outside
    ``[xl, xu]`` is created again with fresh random indices (r's and best's; ``K`` and
    ``F`` stay those of the generation); only the out-of-bounds mutants are re-drawn,
    vectorised, at most ``max_retries`` times.  The ones still out of bounds are
    repaired with :func:`bounce_back`.

    Parameters
    ----------
    X : ndarray, shape (n_pop, n_var)
    targets : ndarray of int, shape (m,)
    codes : ndarray of int, shape (m,)
        Variant code of each target.
    pool : ndarray of int, shape (p,)
        First front (candidates for best / best1 / best2).
    K, F : float
    xl, xu : ndarray, shape (n_var,) or None
        Bounds; ``None`` means unbounded (no re-draw).
    max_retries : int, >= 0
    random_state : numpy.random.Generator
    k : int, optional
        Number of random indices to draw per mutant (default: what ``codes`` need).

    Returns
    -------
    MutationResult
    """
    targets = np.asarray(targets, dtype=np.intp)
    codes = np.asarray(codes, dtype=np.intp)
    n_pop = len(X)
    if k is None:
        k = n_random_indices(codes)
    S = _draw_sources(targets, n_pop, k, pool, random_state)
    mutant, base = de_mutation(X, S, codes, K, F)
    n_draws = np.ones(len(targets), dtype=np.intp)
    fallback = np.zeros(len(targets), dtype=bool)
    if xl is None and xu is None:
        return MutationResult(mutant, S, n_draws, fallback)
    xl = np.full(X.shape[1], -np.inf) if xl is None else np.asarray(xl, dtype=float)
    xu = np.full(X.shape[1], np.inf) if xu is None else np.asarray(xu, dtype=float)

    bad = np.flatnonzero(_out_of_bounds(mutant, xl, xu))
    for _ in range(max_retries):
        if len(bad) == 0:
            break
        S_new = _draw_sources(targets[bad], n_pop, k, pool, random_state)
        m_new, b_new = de_mutation(X, S_new, codes[bad], K, F)
        S[bad], mutant[bad], base[bad] = S_new, m_new, b_new
        n_draws[bad] += 1
        bad = bad[_out_of_bounds(m_new, xl, xu)]

    if len(bad) > 0:
        fallback[bad] = True
        mutant[bad] = bounce_back(mutant[bad], base[bad], xl, xu, random_state)
    return MutationResult(mutant, S, n_draws, fallback)


def binomial_crossover(target, mutant, CR, random_state):
    """Binomial (``bin``) crossover of the paper's Appendix step 4e.

    For each dimension a uniform number ``u`` is drawn: "if random no. > CR, trial
    value = target value, else trial value = noisy vector value"; in addition one
    dimension ``j_rand`` per trial is always taken from the mutant, so that no trial
    equals its target.  Draw order: ``u = random((m, n_var))`` then
    ``j_rand = integers(0, n_var, m)``.

    Parameters
    ----------
    target, mutant : ndarray, shape (m, n_var)
    CR : float in [0, 1]
    random_state : numpy.random.Generator

    Returns
    -------
    trial : ndarray, shape (m, n_var)
    mask : ndarray of bool, shape (m, n_var)
        ``True`` where the gene comes from the mutant.
    """
    m, n = target.shape
    u = random_state.random((m, n))
    j_rand = random_state.integers(0, n, size=m)
    mask = u <= CR
    mask[np.arange(m), j_rand] = True
    return np.where(mask, mutant, target), mask


def hmode_trials(X, F_obj, CV, xl, xu, codes_of_nodes, CR, F_range, max_retries,
                 random_state, node_assignment="random", order=None):
    """One HMODE generation of trial vectors (Appendix step 4), pure NumPy.

    Parameters
    ----------
    X : ndarray, shape (n_pop, n_var)
        Parent (target) vectors.
    F_obj : ndarray, shape (n_pop, n_obj)
        Objective values of the parents.
    CV : ndarray, shape (n_pop,) or (n_pop, 1)
        Constraint violation of the parents (0 = feasible).
    xl, xu : ndarray, shape (n_var,) or None
        Bounds.
    codes_of_nodes : sequence of int, length n_nodes
        Variant code of each node.
    CR : float in [0, 1]
    F_range : (float, float)
    max_retries : int >= 0
    random_state : numpy.random.Generator
    node_assignment : {"random", "sorted"}
    order : ndarray of int, shape (n_pop,), optional
        Best-first order of the parents for ``"sorted"``.

    Returns
    -------
    trial : ndarray, shape (n_pop, n_var)
        ``trial[i]`` is the trial vector of target ``i``.
    info : dict
        ``K``, ``F`` (floats), ``node`` (n_pop,), ``codes`` (n_pop,), ``pool``,
        ``mutation`` (:class:`MutationResult`), ``mask`` (crossover mask).

    Notes
    -----
    Random draws, in order: ``K, F``; the node permutation (``"random"`` only); the
    mutation indices (and re-draws, fallback); the crossover numbers.
    """
    n_pop = len(X)
    codes_of_nodes = np.asarray(codes_of_nodes, dtype=np.intp)
    K, F = draw_scaling_factors(F_range, random_state)
    node = assign_nodes(n_pop, len(codes_of_nodes), node_assignment, random_state, order=order)
    codes = codes_of_nodes[node]
    pool = constrained_first_front(F_obj, CV)
    targets = np.arange(n_pop)
    res = generate_mutants(X, targets, codes, pool, K, F, xl, xu, max_retries, random_state,
                           k=n_random_indices(codes_of_nodes))
    trial, mask = binomial_crossover(X, res.mutant, CR, random_state)
    info = dict(K=K, F=F, node=node, codes=codes, pool=pool, mutation=res, mask=mask)
    return trial, info


# ---------------------------------------------------------------------------------------------
# pymoo classes
# ---------------------------------------------------------------------------------------------


def _float_attr(pop, name):
    vals = pop.get(name)
    if vals is None:
        return np.full(len(pop), np.nan)
    vals = np.asarray(vals)
    if vals.dtype == object:
        return np.array([np.nan if v is None else float(v) for v in vals])
    return vals.astype(float).reshape(len(pop))


def sorted_order(pop):
    """Best-first order of a population: feasible by (rank asc, crowding desc), then
    infeasible by CV asc.  Falls back to the population order where ``rank`` is
    missing.  Ties keep the population order (stable sort)."""
    n = len(pop)
    cv = _float_attr(pop, "CV")
    cv = np.where(np.isnan(cv), 0.0, cv)
    rank = _float_attr(pop, "rank")
    crowd = _float_attr(pop, "crowding")
    feas = cv <= 0.0
    rank = np.where(np.isnan(rank), np.inf, rank)
    crowd = np.where(np.isnan(crowd), -np.inf, crowd)
    k1 = np.where(feas, rank, np.inf)
    k2 = np.where(feas, -crowd, cv)
    return np.lexsort((np.arange(n), k2, k1, ~feas))


class HMODEMating(InfillCriterion):
    """pymoo infill that produces the NP HMODE trial vectors of one generation.

    Thin wrapper around :func:`hmode_trials`; stores ``K``, ``F`` and the re-draw
    statistics of the last generation in ``algorithm.data`` (keys ``"K"``, ``"F"``,
    ``"n_redrawn"``, ``"n_fallback"``, ``"node"``).  Offspring ``t`` is the trial vector of
    target ``pop[t]``.
    """

    def __init__(self, variants, CR, F_range, max_retries, node_assignment,
                 repair=None, eliminate_duplicates=None, **kwargs):
        super().__init__(repair=repair, eliminate_duplicates=eliminate_duplicates, **kwargs)
        self.variants = tuple(variants)
        self.codes = np.array([variant_code(v) for v in self.variants], dtype=np.intp)
        self.CR = CR
        self.F_range = F_range
        self.max_retries = max_retries
        self.node_assignment = node_assignment

    def do(self, problem, pop, n_offsprings=None, random_state=None, algorithm=None, **kwargs):
        if random_state is None:
            random_state = algorithm.random_state if algorithm is not None else None
        if random_state is None:
            raise ValueError("HMODEMating needs a numpy Generator (random_state)")
        X, F_obj, CV = pop.get("X", "F", "CV")
        xl, xu = (problem.xl, problem.xu) if problem.has_bounds() else (None, None)
        order = sorted_order(pop) if self.node_assignment == "sorted" else None
        trial, info = hmode_trials(
            X.astype(float), F_obj, CV, xl, xu, self.codes, self.CR, self.F_range,
            self.max_retries, random_state, node_assignment=self.node_assignment, order=order,
        )
        off = Population.new(X=trial)
        off = self.repair(problem, off, random_state=random_state, algorithm=algorithm)
        off = self.eliminate_duplicates.do(off, pop)
        if algorithm is not None:
            res = info["mutation"]
            algorithm.data["K"] = info["K"]
            algorithm.data["F"] = info["F"]
            algorithm.data["n_redrawn"] = int(np.count_nonzero(res.n_draws > 1))
            algorithm.data["n_fallback"] = int(np.count_nonzero(res.fallback))
            algorithm.data["node"] = info["node"]
        return off


class HMODE(GeneticAlgorithm):
    """Heterogeneous multi-objective differential evolution (HMODE) of the paper.

    Each generation the NP parents are split into ``len(variants)`` nodes; every node
    creates one trial vector per member with its DE mutation (random indices from the
    whole population, ``best``/``best1``/``best2`` uniformly from the first front
    under constrained domination), ``K, F ~ U[F_range]`` drawn once per generation,
    re-draw of out-of-bounds mutants then :func:`bounce_back`, binomial crossover with
    ``CR``; parents + trials (2 NP) are reduced to NP by ``survival`` (pymoo's
    :class:`RankAndCrowding`, i.e. constrained non-dominated sorting and crowding
    distance: Appendix step 5).  With ``variants=("rand/1",)`` this is MODE
    (DE/rand/1/bin) of Babu and Anbarasu with a per-generation random ``F``.

    Parameters
    ----------
    pop_size : int
        NP.  Must be ``>= len(variants)`` and ``>= 1 +`` the number of distinct random
        indices the variants need (6 with ``"rand/2"``, else 4).  Paper: 100.
    CR : float in [0, 1]
        Crossover constant of the binomial crossover.  Paper: 0.95.
    variants : sequence of str
        DE variant of node 1, 2, ...; names from :data:`VARIANTS`
        (``"rand/1"``, ``"rand/2"``, ``"current-to-best/1"``, ``"rand-to-best/1"``,
        ``"tsde"``); repeats allowed.  Default: the paper's five nodes.
    node_assignment : {"random", "sorted"}
        ``"random"``: random permutation of the parents each generation (default);
        ``"sorted"``: consecutive chunks of the parents sorted by rank then crowding
        (node 1 gets the best-ranked).  If NP is not divisible by the number of nodes
        the first ``NP % n_nodes`` nodes get one member more.
    F_range : (float, float)
        ``0 <= low <= high``; ``K`` and ``F`` are drawn independently from
        ``U[low, high]`` every generation.  Paper: (0.3, 0.9).
    max_retries : int >= 0
        Re-draws of an out-of-bounds mutant before the bounce-back fallback.
    sampling : pymoo Sampling, optional
        Initial population (default ``FloatRandomSampling()``).
    survival : pymoo Survival, optional
        Default ``RankAndCrowding()``.
    repair : pymoo Repair, optional
        Applied to the trial vectors after crossover.
    eliminate_duplicates : bool or DuplicateElimination
        Default ``False`` (the paper has none; a DE trial differs from its target in
        at least one gene).  If enabled, duplicate trials are dropped (fewer than NP
        trials that generation).
    output : pymoo Output, optional
        Default ``MultiObjectiveOutput()`` (``SingleObjectiveOutput()`` for one
        objective).
    **kwargs
        Passed to :class:`pymoo.core.algorithm.Algorithm` (``termination``,
        ``callback``, ``save_history``, ``verbose``, ``seed``, ...).

    Raises
    ------
    ValueError
        For an invalid parameter (the message names the value).

    Examples
    --------
    >>> from pymoo.optimize import minimize
    >>> from pymoo.problems import get_problem
    >>> res = minimize(get_problem("zdt1"), HMODE(), ("n_gen", 100), seed=1)
    """

    def __init__(self, pop_size=100, CR=0.95, variants=DEFAULT_VARIANTS,
                 node_assignment="random", F_range=(0.3, 0.9), max_retries=3,
                 sampling=None, survival=None, repair=None, eliminate_duplicates=False,
                 output=None, **kwargs):
        if isinstance(variants, str):
            variants = (variants,)
        variants = tuple(variants)
        if len(variants) == 0:
            raise ValueError("variants must name at least one DE variant, got ()")
        codes = [variant_code(v) for v in variants]

        if isinstance(CR, bool) or not isinstance(CR, (int, float, np.integer, np.floating)) \
                or not (0.0 <= float(CR) <= 1.0):
            raise ValueError(f"CR must be a number in [0, 1], got CR={CR!r}")
        CR = float(CR)

        try:
            lo, hi = (float(v) for v in F_range)
        except (TypeError, ValueError):
            raise ValueError(f"F_range must be a pair (low, high), got F_range={F_range!r}") from None
        if not (np.isfinite(lo) and np.isfinite(hi) and 0.0 <= lo <= hi):
            raise ValueError(f"F_range must satisfy 0 <= low <= high < inf, got F_range={F_range!r}")

        if node_assignment not in ("random", "sorted"):
            raise ValueError(
                f"node_assignment must be 'random' or 'sorted', got node_assignment={node_assignment!r}"
            )

        if isinstance(max_retries, bool) or not isinstance(max_retries, (int, np.integer)) \
                or max_retries < 0:
            raise ValueError(f"max_retries must be an integer >= 0, got max_retries={max_retries!r}")

        need = max(n_random_indices(codes) + 1, len(variants))
        if isinstance(pop_size, bool) or not isinstance(pop_size, (int, np.integer)) or pop_size < need:
            raise ValueError(
                f"pop_size must be an integer >= {need} for variants {variants} "
                f"(distinct random indices and one member per node), got pop_size={pop_size!r}"
            )

        if isinstance(eliminate_duplicates, bool):
            eliminate_duplicates = (DefaultDuplicateElimination() if eliminate_duplicates
                                    else NoDuplicateElimination())
        if repair is None:
            repair = NoRepair()

        mating = HMODEMating(variants, CR, (lo, hi), int(max_retries), node_assignment,
                             repair=repair, eliminate_duplicates=eliminate_duplicates)

        super().__init__(
            pop_size=int(pop_size),
            sampling=FloatRandomSampling() if sampling is None else sampling,
            survival=RankAndCrowding() if survival is None else survival,
            mating=mating,
            repair=repair,
            eliminate_duplicates=eliminate_duplicates,
            output=output,
            advance_after_initial_infill=True,
            **kwargs,
        )
        self.CR = CR
        self.variants = variants
        self.node_assignment = node_assignment
        self.F_range = (lo, hi)
        self.max_retries = int(max_retries)

    def setup(self, problem, **kwargs):
        if self.output is None:
            self.output = MultiObjectiveOutput() if problem.n_obj > 1 else SingleObjectiveOutput()
        return super().setup(problem, **kwargs)

    def _set_optimum(self, **kwargs):
        # same rule as pymoo's NSGA2: the first front if anything is feasible, else the
        # least-violating individual
        # least-violating individual (RankAndCrowding stores the rank of the feasible ones)
        cv, rank = self.pop.get("CV", "rank")
        cv = np.asarray(cv, dtype=float).reshape(-1)
        feas = cv <= 0.0
        if not np.any(feas):
            self.opt = self.pop[[int(np.argmin(cv))]]
            return
        rank = np.asarray(rank)
        if rank.dtype == object:
            rank = np.array([np.nan if r is None else float(r) for r in rank])
        rank = rank.astype(float).reshape(-1)
        if np.all(np.isfinite(rank[feas])):
            self.opt = self.pop[feas & (rank == 0)]
        else:  # a survival that does not set "rank"
            super()._set_optimum()
