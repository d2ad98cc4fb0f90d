"""HMODE: heterogeneous multi-objective differential evolution as a pymoo algorithm.

Implements Section 3.2 and the Appendix pseudo-code of Jeyaraj et al., "Evolutionary
algorithms-based multi-objective optimal mobile robot trajectory planning" (cited below as
*the paper*).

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
``random_state`` (:class:`numpy.random.Generator`), grouped by role in
``wmr_pymoo.operators``: ``selection`` (the random indices and the best of the
first front), ``mutation`` (the five variants, re-draws, bounce-back) and
``crossover`` (binomial); this module adds the split into nodes and one
generation of trials (:func:`hmode_trials`).  The pymoo classes
(:class:`HMODEMating`, :class:`HMODE`) only move data between pymoo
populations and the kernels.  Only the generator that pymoo 0.6.2 creates in
``Algorithm.setup`` (``np.random.default_rng(seed)``) and passes to
``mating.do(..., random_state=...)`` / ``survival.do(..., random_state=...)`` is
used, never the global ``np.random`` state, so equal seeds give identical runs
and a deep copy / pickle of the algorithm taken mid-run resumes identically.

See ``docs/hmode.md`` for the choices made where the paper is ambiguous.
"""

from __future__ import annotations

import difflib
import inspect

import numpy as np
from pymoo.algorithms.base.genetic import GeneticAlgorithm
from pymoo.core.algorithm import Algorithm
from pymoo.core.duplicate import DefaultDuplicateElimination, NoDuplicateElimination
from pymoo.core.infill import InfillCriterion
from pymoo.core.population import Population
from pymoo.core.repair import NoRepair
from pymoo.operators.mutation.pm import mut_pm
from pymoo.operators.survival.rank_and_crowding import RankAndCrowding
from pymoo.operators.survival.rank_and_crowding.metrics import calc_crowding_distance
from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting
from pymoo.util.display.single import SingleObjectiveOutput

from wmr_pymoo.algorithms.output import PlanningOutput
from wmr_pymoo.operators.crossover import binomial_crossover, check_CR
from wmr_pymoo.operators.adaptation import (Adaptation, allocate_islands, improvement, new_state,
                                            sample_parameters, update_archive, update_memory, update_quality,
                                            update_quality_multiplicative)
from wmr_pymoo.operators.mutation import (DEFAULT_VARIANTS, check_F_range, check_max_retries,
                                          check_variants, draw_scaling_factors, generate_mutants, n_random_indices,
                                          variant_code)
from wmr_pymoo.operators.choice import make_sampling
from wmr_pymoo.operators.sbx_island import draw_mates, redraw_duplicates, sbx_pm_trials, tournament_parents
from wmr_pymoo.operators.selection import constrained_first_front
from wmr_pymoo.operators.time_scaling import fastest_runs, time_scaled_trials, time_structure
from wmr_pymoo.validation import plain
from wmr_pymoo.memory import require_population_fits

__all__ = ["AdaptiveHMODEMating", "HMODE", "HMODEMating", "adaptive_trials", "assign_nodes", "check_keywords",
           "hmode_trials", "island_of", "sorted_order"]


def _named_parameters(func) -> tuple:
    """The keyword-passable parameter names of ``func`` (no ``self``, ``*args``, ``**kwargs``)."""
    kinds = (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)
    return tuple(n for n, p in inspect.signature(func).parameters.items() if p.kind in kinds and n != "self")


#: The keywords HMODE passes on to pymoo's ``Algorithm`` (``termination``, ``callback``, ``seed``, ...),
#: read from the installed pymoo's signature; ``output`` is HMODE's own parameter.
ALGORITHM_KEYWORDS = tuple(n for n in _named_parameters(Algorithm.__init__) if n != "output")


def check_keywords(owner: str, kwargs: dict, accepted) -> None:
    """Refuse keywords outside ``accepted`` in one line: ``TypeError`` naming the first unknown one,
    the closest accepted name if there is one, and every accepted name.

    pymoo's ``Algorithm.__init__`` takes ``**kwargs`` and ignores what it does not know, so without
    this check a typo such as ``HMODE(pop_sise=10)`` runs silently with the default population.
    """
    unknown = [k for k in kwargs if k not in accepted]
    if unknown:
        close = difflib.get_close_matches(unknown[0], accepted, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise TypeError(f"{owner}() got an unexpected keyword argument {unknown[0]!r}{hint}; "
                        f"accepted: {', '.join(accepted)}")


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
        raise ValueError(f"unknown node_assignment {plain(mode)}; use 'random' or 'sorted'")
    sizes = np.full(n_nodes, n_pop // n_nodes)
    sizes[: n_pop % n_nodes] += 1
    node = np.empty(n_pop, dtype=np.intp)
    node[perm] = np.repeat(np.arange(n_nodes), sizes)
    return node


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


def island_of(sizes, random_state):
    """Members of a random permutation cut into consecutive islands of the given ``sizes``.

    Returns ``node`` of shape ``(sum(sizes),)``: ``node[i]`` is the island of member ``i``."""
    sizes = np.asarray(sizes, dtype=np.intp)
    n_pop = int(sizes.sum())
    node = np.empty(n_pop, dtype=np.intp)
    node[random_state.permutation(n_pop)] = np.repeat(np.arange(len(sizes)), sizes)
    return node


def adaptive_trials(X, F_obj, CV, xl, xu, codes_of_nodes, state, sizes, max_retries, random_state, pm_eta=None,
                    pool=None, sbx=None, rank_pos=None, scaling=None):
    """One generation of the adaptive HMODE's trial vectors, pure NumPy.

    Parameters
    ----------
    X, F_obj, CV, xl, xu, codes_of_nodes
        As in :func:`hmode_trials`.
    state : wmr_pymoo.operators.adaptation.AdaptiveState
        Memories (read) and archive of the islands.
    sizes : ndarray of int, shape (n_nodes,)
        Island sizes (``allocate_islands``), summing to ``len(X)``.
    max_retries : int >= 0
        Re-draws of an out-of-bounds mutant as in the paper (:func:`generate_mutants`, with each
        trial's own F, which is also its K: one scaling factor per trial as in JADE and SHADE, and
        JADE's archive in the last difference).  Without them (bounce-back at once) DE/rand/1 with
        CR = 0.1 lost ZDT4 (HV 0 against 0.28 with 3 re-draws, seeds 1-2).
    random_state : numpy.random.Generator
    pool : ndarray of int, optional
        Candidates for ``best`` / ``best1`` / ``best2`` (default: the first front under constrained
        domination, as the paper's HMODE).
    pm_eta : float or None
        Distribution index of a polynomial mutation of every trial with probability ``1 / n_var``
        per variable (pymoo's ``mut_pm``), as MOEA/D-DE follows its DE step (H. Li and Q. Zhang,
        IEEE TEC 13(2), 2009: eta 20); None: none.  Needs finite bounds.
    sbx : (float, float) or None
        ``(eta_c, eta_m)``: one more island after the DE ones (index ``len(codes_of_nodes)``, so
        ``sizes`` and the state have ``len(codes_of_nodes) + 1`` rows), whose members' trials are
        NSGA-II's SBX + polynomial mutation (``sbx_pm_trials``), copies of a member re-mutated
        (``redraw_duplicates``); needs finite bounds.  None: DE islands only.
    rank_pos : ndarray of int, shape (n_pop,), optional
        Position of each member in the best-first order (``sorted_order``): the SBX island's parents
        are then binary-tournament winners as in NSGA-II (``tournament_parents``, what the adaptive
        HMODE does); None: the target and a random mate (``draw_mates``).
    scaling : (TimeStructure, G, spread, slow, rejected) or None
        One more island, the last (after the SBX island if there is one), whose trials are
        time-scaled copies of binary-tournament winners (``operators/time_scaling.time_scaled_trials``
        with the members' constraints ``G``, shape (n_pop, n_constr), ``spread`` and ``slow``); needs
        ``rank_pos``.  ``rejected`` is None or ``(RX, RG, r_pos, m)``: the first ``m`` of the
        island's trials are instead the fastest feasible runs of rejected trials ``RX`` (constraints
        ``RG``), tournament winners by their positions ``r_pos`` in a best-first order
        (``rejected_order``).  None: no such island.

    Returns
    -------
    trial : ndarray, shape (n_pop, n_var)
    info : dict
        ``node``, ``CR``, ``F`` (each shape (n_pop,)).

    Notes
    -----
    Draws, in order: the island permutation, CR and F (``sample_parameters``, for every member), the
    mutation of the DE islands' members (``generate_mutants``), their crossover numbers, the
    polynomial mutation's; then the SBX island's parents, SBX and mutation, the duplicates' re-draws;
    then the time-scaling island's parents and scales.  Without the SBX island this is the stream of
    the adaptive HMODE before it (bit-identical runs), and so is it without the time-scaling island.
    """
    n_pop = len(X)
    codes_of_nodes = np.asarray(codes_of_nodes, dtype=np.intp)
    node = island_of(sizes, random_state)
    CR, F = sample_parameters(state.M_CR, state.M_F, node, random_state)
    pool = constrained_first_front(F_obj, CV) if pool is None else pool
    n_de = len(codes_of_nodes)
    de = np.flatnonzero(node < n_de)
    codes = codes_of_nodes[node[de]]
    res = generate_mutants(X, de, codes, pool, F[de], F[de], xl, xu, max_retries, random_state,
                           k=n_random_indices(codes_of_nodes), archive=state.archive)
    trial = np.empty_like(X)
    trial[de], _ = binomial_crossover(X[de], res.mutant, CR[de], random_state)
    if pm_eta is not None and xl is not None and xu is not None:
        n_var = X.shape[1]
        trial[de] = mut_pm(trial[de], np.asarray(xl, float), np.asarray(xu, float), np.full(len(de), float(pm_eta)),
                           np.full(len(de), 1.0 / n_var), at_least_once=False, random_state=random_state)
    # the islands after the DE ones: the SBX island, then the time-scaling island (each when given)
    n_sbx = len(sizes) - 1 if scaling is not None else len(sizes)
    ga = np.flatnonzero((node >= n_de) & (node < n_sbx))
    if len(ga):
        if sbx is None or xl is None or xu is None:
            raise ValueError("the SBX island needs finite bounds and sbx=(eta_c, eta_m)")
        if rank_pos is None:  # the target and a random mate
            p1, p2 = ga, draw_mates(ga, n_pop, random_state)
        else:  # NSGA-II: two binary-tournament winners
            p1, p2 = tournament_parents(rank_pos, len(ga), random_state)
        trial[ga] = redraw_duplicates(sbx_pm_trials(X, p1, p2, xl, xu, sbx[0], sbx[1], random_state), X, xl, xu,
                                      sbx[1], random_state)
    ts = np.flatnonzero(node >= n_sbx)
    if len(ts):
        if rank_pos is None:
            raise ValueError("the time-scaling island needs rank_pos (its tournaments)")
        structure, G, spread, slow, rejected = scaling
        m = 0 if rejected is None else int(rejected[3])
        parents = tournament_parents(rank_pos, len(ts) - m, random_state)[0]
        trial[ts[m:]], _ = time_scaled_trials(X, G, parents, structure, spread, random_state, slow=slow)
        if m:  # the fastest feasible runs of rejected trials
            RX, RG, r_pos = rejected[:3]
            parents = tournament_parents(r_pos, m, random_state)[0]
            trial[ts[:m]], _ = time_scaled_trials(RX, RG, parents, structure, 1.0, random_state)
    return trial, dict(node=node, CR=CR, F=F)


def rejected_order(P, F_members):
    """Positions of points ``P`` (m, 2) in a best-first order: the fronts of non-dominated sorting of
    ``P`` together with ``F_members`` (the population's feasible objectives), then crowding distance
    within a front (larger first); the members take part in the sorting only.  Ties keep ``P``'s
    order.  Returns ``pos`` of shape (m,): ``pos[i]`` is point ``i``'s place (0 = best)."""
    P = np.asarray(P, float)
    Q = np.vstack([P, np.asarray(F_members, float).reshape(-1, P.shape[1])])
    rank = np.empty(len(Q))
    crowd = np.empty(len(Q))
    for k, front in enumerate(NonDominatedSorting().do(Q)):
        rank[front] = k
        crowd[front] = calc_crowding_distance(Q[front])
    order = np.lexsort((np.arange(len(P)), -crowd[:len(P)], rank[:len(P)]))
    pos = np.empty(len(P), dtype=np.intp)
    pos[order] = np.arange(len(P))
    return pos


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
    target ``pop[t]``.  The parameters are :class:`HMODE`'s (same defaults and checks).

    It is a pymoo mating of its own: with one variant it is that DE variant with binomial
    crossover, for any pymoo ``GeneticAlgorithm`` whose offspring count is at most its
    population, e.g. ``NSGA2(pop_size=100, mating=HMODEMating(("tsde",), CR=0.3))`` (asked for
    fewer offspring than members, it returns the trials of the first targets).
    """

    def __init__(self, variants=DEFAULT_VARIANTS, CR=0.95, F_range=(0.3, 0.9), max_retries=3,
                 node_assignment="random", repair=None, eliminate_duplicates=None, **kwargs):
        super().__init__(repair=repair, eliminate_duplicates=eliminate_duplicates, **kwargs)
        self.variants = check_variants(variants)
        self.codes = np.array([variant_code(v) for v in self.variants], dtype=np.intp)
        self.CR = check_CR(CR)
        self.F_range = check_F_range(F_range)
        if node_assignment not in ("random", "sorted"):
            raise ValueError(
                f"node_assignment must be 'random' or 'sorted', got node_assignment={plain(node_assignment)}"
            )
        self.max_retries = check_max_retries(max_retries)
        self.node_assignment = node_assignment

    def _inputs(self, problem, pop, random_state, algorithm) -> tuple:
        """What a generation's trials are made from: the random stream (the one given, else the
        algorithm's; pymoo passes it), the population's X (float), F and CV, and the bounds (None
        without them)."""
        if random_state is None:
            random_state = algorithm.random_state if algorithm is not None else None
        if random_state is None:
            raise ValueError(f"{type(self).__name__} needs a numpy Generator (random_state)")
        X, F_obj, CV = pop.get("X", "F", "CV")
        xl, xu = (problem.xl, problem.xu) if problem.has_bounds() else (None, None)
        return random_state, X.astype(float), F_obj, CV, xl, xu

    def do(self, problem, pop, n_offsprings=None, random_state=None, algorithm=None, **kwargs):
        random_state, X, F_obj, CV, xl, xu = self._inputs(problem, pop, random_state, algorithm)
        order = sorted_order(pop) if self.node_assignment == "sorted" else None
        trial, info = hmode_trials(
            X, F_obj, CV, xl, xu, self.codes, self.CR, self.F_range,
            self.max_retries, random_state, node_assignment=self.node_assignment, order=order,
        )
        if n_offsprings is not None and n_offsprings < len(trial):  # inside another algorithm
            trial = trial[:n_offsprings]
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


class AdaptiveHMODEMating(HMODEMating):
    """The adaptive HMODE's infill: :func:`adaptive_trials` with the islands' learned state, and
    :meth:`learn`, which the algorithm calls after each survival.

    Every offspring carries ``hm_target``, ``hm_island``, ``hm_CR`` and ``hm_F`` (pymoo individual
    attributes), so duplicate elimination or a repair that drops trials does not mix them up.  The
    learned state (``state``: memories, island qualities, archive) lives on this object, which is
    the algorithm's, so a deep copy or pickle of the algorithm resumes it.
    """

    def __init__(self, variants=DEFAULT_VARIANTS, adaptation=None, **kwargs):
        super().__init__(variants, **kwargs)
        self.adaptation = Adaptation() if adaptation is None else adaptation
        self.state = None
        self.sizes = None
        self.rejected = None  # the trials the last survival did not keep (``learn``)

    def do(self, problem, pop, n_offsprings=None, random_state=None, algorithm=None, **kwargs):
        random_state, X, F_obj, CV, xl, xu = self._inputs(problem, pop, random_state, algorithm)
        bounded = xl is not None and xu is not None and np.all(np.isfinite(xl)) and np.all(np.isfinite(xu))
        sbx = ((self.adaptation.sbx_eta, self.adaptation.sbx_pm_eta)
               if self.adaptation.sbx_island and bounded else None)
        structure = time_structure(problem) if self.adaptation.time_scaling > 0 else None
        if structure is not None and self.adaptation.time_scaling_size(len(X)) == 0:
            structure = None
        n_adaptive = len(self.codes) + (sbx is not None)  # the islands re-sized by their survivors
        n_isl = n_adaptive + (structure is not None)
        n_fixed = self.adaptation.time_scaling_size(len(X)) if structure is not None else 0
        if self.state is None:
            self.state = new_state(n_isl, self.adaptation.memory_size, X.shape[1])
        self.n_adaptive = n_adaptive
        self.sizes = allocate_islands(self.state.quality[:n_adaptive], len(X) - n_fixed,
                                      self.adaptation.floor(len(X), n_isl))
        if structure is not None:  # the time-scaling island: a fixed share, after the others
            self.sizes = np.append(self.sizes, n_fixed)
        pool = None
        order = sorted_order(pop)
        if self.adaptation.p_best > 0:  # JADE's p-best: the best 100 p % by rank, then crowding
            pool = order[: max(2, int(round(self.adaptation.p_best * len(X))))]
        rank_pos = np.empty(len(X), dtype=np.intp)  # the SBX island's tournaments
        rank_pos[order] = np.arange(len(X))
        scaling = None
        if structure is not None:  # the spread of travel times over the best members
            T = X[order[: max(2, int(round(self.adaptation.p_best * len(X))))], structure.start:].sum(axis=1)
            scaling = (structure, np.asarray(pop.get("G"), float), float(T.max() / T.min()),
                       self.adaptation.time_scaling_slow, self._rejected(structure, F_obj, CV, n_fixed))
        trial, info = adaptive_trials(X, F_obj, CV, xl, xu, self.codes, self.state, self.sizes, self.max_retries,
                                      random_state, pm_eta=self.adaptation.pm_eta, pool=pool, sbx=sbx, rank_pos=rank_pos,
                                      scaling=scaling)
        n = len(trial) if n_offsprings is None else min(n_offsprings, len(trial))
        off = Population.new(X=trial[:n], hm_target=np.arange(n), hm_island=info["node"][:n],
                             hm_CR=info["CR"][:n], hm_F=info["F"][:n])
        off = self.repair(problem, off, random_state=random_state, algorithm=algorithm)
        off = self.eliminate_duplicates.do(off, pop)
        if algorithm is not None:
            algorithm.data["island_sizes"] = self.sizes.copy()
            algorithm.data["node"] = info["node"]
        return off

    def _rejected(self, structure, F_obj, CV, n_island):
        """``(RX, RG, r_pos, m)`` for the time-scaling island (``adaptive_trials``' ``rejected``): of
        the trials the last survival rejected, those ``fastest_runs`` keeps, their positions by the
        objectives predicted at their fastest feasible run (``rejected_order``, with the feasible
        members), and how many of the island's ``n_island`` trials they make; None when the share
        is 0 or fewer than two qualify."""
        share, rej = self.adaptation.time_scaling_rejected, self.rejected
        m = int(round(share * n_island))
        if m == 0 or rej is None or len(rej) < 2:
            return None
        RX, RF, RG = (np.asarray(rej.get(k), float) for k in ("X", "F", "G"))
        keep, _, P = fastest_runs(RF, RG, RX, structure)
        if np.count_nonzero(keep) < 2:
            return None
        feasible = np.asarray(CV, float).reshape(-1) <= 0
        return RX[keep], RG.reshape(len(RX), -1)[keep], rejected_order(P[keep], np.asarray(F_obj, float)[feasible]), m

    def learn(self, parents, off, survivors, random_state) -> None:
        """Update memories, island qualities and archive from one survival.

        ``parents`` is the population the offspring ``off`` were made from, ``survivors`` the
        population the survival kept from both (the same individual objects)."""
        if self.state is None or len(off) == 0:
            return
        kept = {id(ind) for ind in survivors}
        surv = np.array([id(ind) in kept for ind in off], dtype=bool)
        t = np.asarray(off.get("hm_target"), dtype=np.intp)
        island = np.asarray(off.get("hm_island"), dtype=np.intp)
        CR, F = np.asarray(off.get("hm_CR"), float), np.asarray(off.get("hm_F"), float)
        Fp, CVp = parents.get("F", "CV")
        Ft, CVt = off.get("F", "CV")
        Fp, CVp = np.asarray(Fp, float)[t], np.asarray(CVp, float).reshape(-1)[t]
        Ft, CVt = np.asarray(Ft, float), np.asarray(CVt, float).reshape(-1)
        both = np.vstack([Fp[CVp <= 0], Ft[CVt <= 0]])
        f_range = np.ptp(both, axis=0) if len(both) else np.ones(Fp.shape[1])
        f_range = np.where(f_range > 0, f_range, 1.0)
        delta = np.where(surv, improvement(Fp, CVp, Ft, CVt, f_range), 0.0)
        st = self.state
        update_memory(st, island, CR, F, delta)
        na = getattr(self, "n_adaptive", len(st.quality))  # a fixed-size island learns no quality
        a = island < na
        if self.adaptation.quality_rule == "multiplicative":
            st.quality[:na] = update_quality_multiplicative(st.quality[:na], island[a], surv[a], na,
                                                            self.adaptation.quality_eta)
        else:
            st.quality[:na] = update_quality(st.quality[:na], island[a], surv[a], na, self.adaptation.quality_rate)
        self.rejected = off[~surv]  # the time-scaling island's next parents (``_rejected``)
        replaced = np.array([id(ind) not in kept for ind in parents], dtype=bool)
        st.archive = update_archive(st.archive, np.asarray(parents.get("X"), float)[replaced],
                                    self.adaptation.archive_size(len(parents)), random_state)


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
        DE variant of node 1, 2, ...; names from ``wmr_pymoo.operators.mutation.VARIANTS``
        (``"rand/1"``, ``"rand/2"``, ``"current-to-best/1"``, ``"rand-to-best/1"``,
        ``"tsde"``); repeats allowed.  Default: the paper's five nodes.
    node_assignment : {"random", "sorted"}
        ``"random"``: random permutation of the parents each generation (default);
        ``"sorted"``: consecutive chunks of the parents sorted by rank then crowding
        (node 1 gets the best-ranked).  If NP is not divisible by the number of nodes
        the first ``NP % n_nodes`` nodes get one member more.
    F_range : (float, float)
        ``0 <= low <= high <= 2`` (``MAX_SCALING_FACTOR``: DE's F is taken in [0, 2]); ``K`` and
        ``F`` are drawn independently from ``U[low, high]`` every generation.  Paper: (0.3, 0.9).
    max_retries : int in [0, 100]
        Re-draws of an out-of-bounds mutant before the bounce-back fallback (``MAX_RETRIES``).
    sampling : pymoo Sampling or {"corridor", "uniform"}, optional
        Initial population (a name as in ``make_sampling``).  Default ``DefaultSampling()``: the sampling the problem names in
        ``problem.default_sampling`` (``CorridorSampling`` for a ``WMRProblem``), else pymoo's
        uniform ``FloatRandomSampling()``.
    survival : pymoo Survival, optional
        Default ``RankAndCrowding()``.
    repair : pymoo Repair, optional
        Applied to the trial vectors after crossover.
    eliminate_duplicates : bool or DuplicateElimination
        Default ``False`` (the paper has none; a DE trial differs from its target in
        at least one gene).  If enabled, duplicate trials are dropped (fewer than NP
        trials that generation).
    output : pymoo Output, optional
        Default ``PlanningOutput()``: pymoo's ``MultiObjectiveOutput`` and, for a problem
        that names its objectives, ``min T`` (``SingleObjectiveOutput()`` for one objective).
    adaptive : bool or Adaptation
        False (default): the paper's HMODE.  True (``Adaptation()``) or an ``Adaptation``: the
        adaptive HMODE (registry name ``hmode-adaptive``; ``docs/hmode.md``): SHADE memories of CR
        and F per DE island, p-best, JADE's archive, island sizes following multiplicative weights
        on their survivor shares, and a sixth island with NSGA-II's SBX + polynomial mutation on a
        bounded problem
        (``Adaptation(sbx_island=False)``: the five DE islands only); on a trajectory problem
        (``WMRProblem``) a last island of fixed size (20 %) whose trials are paths run at their
        fastest feasible time scale (``operators/time_scaling.py``; ``Adaptation(time_scaling=0)``:
        none): the paths of the trials the last survival rejected that clear every obstacle, chosen
        by the objectives predicted at that scale (``Adaptation(time_scaling_rejected=0)``: members'
        paths).  ``CR`` and ``F_range`` are then not used.
    **kwargs
        Passed to :class:`pymoo.core.algorithm.Algorithm` (``termination``,
        ``callback``, ``save_history``, ``verbose``, ``seed``, ...: ``ALGORITHM_KEYWORDS``).

    Raises
    ------
    ValueError
        For an invalid parameter (the message names the value).
    TypeError
        For a keyword that neither HMODE nor pymoo's ``Algorithm`` has (one line naming it and
        the accepted ones; pymoo itself would ignore it silently).

    Examples
    --------
    >>> from pymoo.optimize import minimize
    >>> from pymoo.problems import get_problem
    >>> res = minimize(get_problem("zdt1"), HMODE(), ("n_gen", 100), seed=1)
    """

    def __init__(self, pop_size=100, CR=0.95, variants=DEFAULT_VARIANTS,
                 node_assignment="random", F_range=(0.3, 0.9), max_retries=3,
                 sampling=None, survival=None, repair=None, eliminate_duplicates=False,
                 output=None, adaptive=False, **kwargs):
        check_keywords(type(self).__name__, kwargs,
                       _named_parameters(HMODE.__init__) + ALGORITHM_KEYWORDS)
        if isinstance(eliminate_duplicates, bool):
            eliminate_duplicates = (DefaultDuplicateElimination() if eliminate_duplicates
                                    else NoDuplicateElimination())
        if repair is None:
            repair = NoRepair()
        # checks variants, CR, F_range, node_assignment and max_retries (one ValueError naming the value)
        if adaptive is True:
            adaptive = Adaptation()
        if adaptive is not False and not isinstance(adaptive, Adaptation):
            raise ValueError(f"adaptive must be True, False or an Adaptation, got adaptive={plain(adaptive)}")
        if adaptive and node_assignment != "random":
            raise ValueError("node_assignment must be 'random' with adaptive=True (islands are re-sized "
                             f"every generation), got node_assignment={plain(node_assignment)}")
        if adaptive:
            mating = AdaptiveHMODEMating(variants, adaptive, CR=CR, F_range=F_range, max_retries=max_retries,
                                         node_assignment=node_assignment, repair=repair,
                                         eliminate_duplicates=eliminate_duplicates)
        else:
            mating = HMODEMating(variants, CR, F_range, max_retries, node_assignment,
                                 repair=repair, eliminate_duplicates=eliminate_duplicates)
        variants = mating.variants
        need = max(n_random_indices(mating.codes) + 1, len(variants))
        if isinstance(pop_size, bool) or not isinstance(pop_size, (int, np.integer)) or pop_size < need:
            raise ValueError(
                f"pop_size must be an integer >= {need} for variants {variants} "
                f"(distinct random indices and one member per node), got pop_size={plain(pop_size)}"
            )
        require_population_fits("pop_size", int(pop_size))

        super().__init__(
            pop_size=int(pop_size),
            sampling=make_sampling(sampling),
            survival=RankAndCrowding() if survival is None else survival,
            mating=mating,
            repair=repair,
            eliminate_duplicates=eliminate_duplicates,
            output=output,
            advance_after_initial_infill=True,
            **kwargs,
        )
        self.CR = mating.CR
        self.variants = variants
        self.node_assignment = node_assignment
        self.F_range = mating.F_range
        self.max_retries = mating.max_retries
        self.adaptive = adaptive

    def _advance(self, infills=None, **kwargs):
        parents = self.pop
        super()._advance(infills=infills, **kwargs)
        if self.adaptive and infills is not None:
            self.mating.learn(parents, infills, self.pop, self.random_state)

    def setup(self, problem, **kwargs):
        if self.output is None:
            self.output = PlanningOutput() if problem.n_obj > 1 else SingleObjectiveOutput()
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
