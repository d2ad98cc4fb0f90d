"""Success-history adaptation for the adaptive HMODE: memories of CR and F per island, the weights of
a success, the island sizes and the archive of replaced parents.

Plain NumPy kernels that take an explicit ``random_state`` (``numpy.random.Generator``);
``wmr_pymoo.algorithms.hmode`` (``HMODE(adaptive=True)``) assembles them.  The rules are those of

* SHADE / L-SHADE (R. Tanabe and A. Fukunaga, "Success-history based parameter adaptation for
  differential evolution", IEEE CEC 2013; "Improving the search performance of SHADE using linear
  population size reduction", IEEE CEC 2014): every island keeps ``H`` memory cells of ``M_CR`` and
  ``M_F``; a trial draws a cell ``r`` uniformly, ``CR ~ N(M_CR[r], 0.1)`` clipped to [0, 1] and
  ``F ~ Cauchy(M_F[r], 0.1)`` drawn again while ``<= 0`` and cut at 1; after the generation the
  island's cell ``pos`` becomes the weighted Lehmer mean of its successful ``CR`` and ``F`` (both
  Lehmer means, as in L-SHADE) and ``pos`` moves on cyclically; an island without a success keeps
  its memory;
* JADE (J. Zhang and A. C. Sanderson, IEEE TEC 13(5), 2009): the parents replaced in the
  survival go to an archive of at most ``archive_rate * NP`` vectors (random ones removed when it
  overflows); the last difference vector of a mutation takes its subtracted vector from population
  and archive together.

A multi-objective survival has no one-to-one replacement, so a trial counts as a *success* when it
survives into the next population and constrained-dominates its parent (its target); its weight is
its improvement over the parent in constrained dominance (``improvement``).  The island sizes
follow the share of each island's trials that survived at all, through multiplicative weights
(``update_quality_multiplicative``, the default) or the smoothed share itself (``update_quality``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Adaptation", "AdaptiveState", "CR_SIGMA", "F_SCALE", "allocate_islands", "improvement", "new_state",
           "sample_parameters", "update_archive", "update_memory", "update_quality", "update_quality_multiplicative",
           "weighted_lehmer_mean", "QUALITY_RULES", "QUALITY_MIN"]

#: Standard deviation of the normal distribution of CR and scale of the Cauchy distribution of F
#: around a memory cell (SHADE's 0.1).
CR_SIGMA = 0.1
F_SCALE = 0.1
#: Initial value of every memory cell (SHADE: 0.5).
MEMORY_INIT = 0.5
#: Most re-draws of a non-positive F before it is set to ``F_MIN`` (a Cauchy draw around a cell
#: >= 0 is positive with probability >= 1/2, so 50 rounds leave a row with probability <= 2**-50).
MAX_F_REDRAWS = 50
F_MIN = 1e-3
#: Rules of the island qualities (``Adaptation.quality_rule``).
QUALITY_RULES = ("multiplicative", "smooth")
#: Least quality of an island under the multiplicative rule (the qualities sum to about 1), so an island
#: that lost for a long time can grow back within about ``log(1 / QUALITY_MIN) / eta`` winning generations.
QUALITY_MIN = 1e-3


@dataclass(frozen=True)
class Adaptation:
    """Settings of the adaptive HMODE (``HMODE(adaptive=Adaptation(...))``; ``adaptive=True`` is
    ``Adaptation()``).

    Parameters
    ----------
    memory_size : int in [1, 100]
        ``H``, memory cells per island.  L-SHADE's 6.
    archive_rate : float in [0, 10]
        The archive holds at most ``round(archive_rate * NP)`` replaced parents; 0 turns it off.
        JADE's 1.0.
    island_floor : float in [0, 1]
        Every island keeps at least ``max(1, round(island_floor * NP))`` members (at most
        ``NP // n_islands``), so a variant that produced no survivor for a while can come back.
        Default 0.02 (2 of 100; 0.05 before the multiplicative rule).
    quality_rule : {"multiplicative", "smooth"}
        How the islands' survivor shares become the qualities that ``allocate_islands`` divides the
        population by.  ``"multiplicative"`` (default, ``update_quality_multiplicative``): every
        generation each quality is multiplied by ``exp(quality_eta * (share - mean) / mean)``, so an
        island whose trials survive more often than the average trial keeps growing for as long as
        that lasts.  ``"smooth"`` (the rule before, ``update_quality``): the exponentially smoothed
        share itself, whose proportions stay near 1/n_islands whenever the shares are of one order
        (measured on ZDT4: the SBX island's trials survived about twice as often as the DE islands'
        and it still held only a fifth of the population).
    quality_rate : float in (0, 1]
        ``"smooth"`` only: smoothing of the islands' survivor shares (``update_quality``): 1 uses
        the last generation only.
    quality_eta : float in (0, 10]
        ``"multiplicative"`` only: the learning rate (0.5).
    pm_eta : float in [1, 1000] or None
        Polynomial mutation of every trial after the crossover, probability ``1 / n_var`` per
        variable, with this distribution index (MOEA/D-DE's DE + PM, Li and Zhang 2009, use 20);
        default None: none.  Measured (seeds 1-2, 10,000 evaluations): with eta 20 it did not help
        on ZDT1 and ZDT3 and it cost DE/rand/1 with CR = 0.1 its ZDT4 front (HV 0.65/0.15 -> 0).
    p_best : float in [0, 1]
        ``best``, ``best1``, ``best2`` are drawn from the best ``max(2, round(p_best * NP))``
        members by rank, then crowding distance (JADE's p-best, p in [0.05, 0.2]); 0: from the
        first front under constrained domination (the paper's rule), which early on a multimodal
        problem is a handful of points that pull the whole population together.
    sbx_island : bool
        A sixth island (after the DE variants' islands) whose trials are NSGA-II's variation
        (``sbx_pm_trials``: pymoo's SBX with ``sbx_eta`` and polynomial mutation with
        ``sbx_pm_eta``, probability ``1 / n_var`` per variable), re-sized by the same survivor
        shares as the DE islands, so the allocation grows it where DE stalls (multimodal ZDT4,
        DTLZ1).  Default True; False gives the five DE islands only.
    sbx_eta, sbx_pm_eta : float in [1, 1000]
        Distribution indices of that island's SBX and polynomial mutation (pymoo's NSGA-II
        defaults: 15 and 20).
    time_scaling : float in [0, 0.5]
        On a trajectory problem (one whose decision vector ends with segment durations, read by
        ``operators/time_scaling.time_structure``: a ``WMRProblem``), the share of the population
        given every generation to a last island whose trials are members' own paths with every
        duration multiplied by one scale (``time_scaled_trials``).  A fixed share, not re-sized by
        the survivors: its copies survive so often (one path gives a whole stretch of the
        time/effort front) that under the multiplicative rule it took 88 of 100 members and the
        paths stopped improving (app5 seed 7: least T 32.8 s against 26.3 s without the island,
        23.3 s with a fixed 10 %).  Default 0.2 (20 of 100); 0: no island (then bit for bit the
        adaptive HMODE before it).  Other problems never have the island.
    time_scaling_slow : float in [0, 1]
        Probability that a time-scaling trial is slower than its parent's fastest feasible run
        (``c_fast`` times up to the best members' spread of travel times); otherwise it is that
        fastest run (a parent already at its fastest gets a slower copy).  Default 0: the fast end
        decides the apps' HV, and 0.5 was no better (11 seeds: median HV within 0.03 on every app,
        the least T of the fronts later on four of five).
    time_scaling_rejected : float in [0, 1]
        The share of the time-scaling island's trials made from the trials the last survival
        rejected (``operators/time_scaling.fastest_runs``: those whose paths clear every obstacle
        and whose fastest feasible run keeps the durations in their bounds), each such parent the
        winner of a binary tournament in the order of the objectives predicted at that run, ranked
        together with the population's feasible members (non-dominated sorting, then crowding);
        the rest are members as before.  Default 1; 0: every parent a member (then bit for bit the
        adaptive HMODE before it).  Fewer than two such trials: members.  Measured (22 seeds,
        10,000 evaluations, against NSGA-II): significantly better on app1, app2 and app4 (Holm),
        least T earlier on all five apps (``docs/hmode.md``).

    Raises ``ValueError`` naming the value outside these ranges.
    """

    memory_size: int = 6
    archive_rate: float = 1.0
    island_floor: float = 0.02
    quality_rate: float = 0.5
    pm_eta: float | None = None
    p_best: float = 0.2
    sbx_island: bool = True
    sbx_eta: float = 15.0
    sbx_pm_eta: float = 20.0
    quality_rule: str = "multiplicative"
    quality_eta: float = 0.5
    time_scaling: float = 0.2
    time_scaling_slow: float = 0.0
    time_scaling_rejected: float = 1.0

    def __post_init__(self):
        m = self.memory_size
        if isinstance(m, bool) or not isinstance(m, (int, np.integer)) or not 1 <= m <= 100:
            raise ValueError(f"memory_size must be an integer in [1, 100], got memory_size={m!r}")
        for name, lo, hi, open_lo in (("archive_rate", 0.0, 10.0, False), ("island_floor", 0.0, 1.0, False),
                                      ("quality_rate", 0.0, 1.0, True), ("p_best", 0.0, 1.0, False),
                                      ("quality_eta", 0.0, 10.0, True), ("time_scaling", 0.0, 0.5, False),
                                      ("time_scaling_slow", 0.0, 1.0, False),
                                      ("time_scaling_rejected", 0.0, 1.0, False)):
            v = getattr(self, name)
            ok = isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool) \
                and np.isfinite(v) and (lo < v if open_lo else lo <= v) and v <= hi
            if not ok:
                raise ValueError(f"{name} must be a number in {'(' if open_lo else '['}{lo:g}, {hi:g}], "
                                 f"got {name}={v!r}")

        if not isinstance(self.quality_rule, str) or self.quality_rule not in QUALITY_RULES:
            raise ValueError(f"quality_rule must be one of {', '.join(QUALITY_RULES)}, "
                             f"got quality_rule={self.quality_rule!r}")
        if not isinstance(self.sbx_island, (bool, np.bool_)):
            raise ValueError(f"sbx_island must be True or False, got sbx_island={self.sbx_island!r}")
        for name in ("sbx_eta", "sbx_pm_eta"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) \
                    or not 1.0 <= v <= 1000.0:
                raise ValueError(f"{name} must be a number in [1, 1000], got {name}={v!r}")
        e = self.pm_eta
        if e is not None and (isinstance(e, bool) or not isinstance(e, (int, float, np.integer, np.floating))
                              or not 1.0 <= e <= 1000.0):
            raise ValueError(f"pm_eta must be None or a number in [1, 1000], got pm_eta={e!r}")

    def floor(self, n_pop: int, n_islands: int) -> int:
        """Smallest island size for a population of ``n_pop``."""
        return int(min(max(1, round(self.island_floor * n_pop)), n_pop // n_islands))

    def time_scaling_size(self, n_pop: int) -> int:
        """Members of the time-scaling island for a population of ``n_pop`` (0: no island)."""
        return int(round(self.time_scaling * n_pop))

    def archive_size(self, n_pop: int) -> int:
        return int(round(self.archive_rate * n_pop))


@dataclass
class AdaptiveState:
    """What the adaptive HMODE learns across generations.

    Attributes
    ----------
    M_CR, M_F : ndarray, shape (n_islands, H)
        Memory cells of each island.
    pos : ndarray of int, shape (n_islands,)
        The cell each island overwrites next.
    quality : ndarray, shape (n_islands,)
        Smoothed share of each island's trials that survived (``update_quality``).
    archive : ndarray, shape (n_archive, n_var)
        Replaced parents (JADE's archive).
    """

    M_CR: np.ndarray
    M_F: np.ndarray
    pos: np.ndarray
    quality: np.ndarray
    archive: np.ndarray


def new_state(n_islands: int, memory_size: int, n_var: int) -> AdaptiveState:
    """Fresh memories (every cell ``MEMORY_INIT``), equal qualities and an empty archive."""
    return AdaptiveState(M_CR=np.full((n_islands, memory_size), MEMORY_INIT),
                         M_F=np.full((n_islands, memory_size), MEMORY_INIT),
                         pos=np.zeros(n_islands, dtype=np.intp), quality=np.ones(n_islands),
                         archive=np.empty((0, n_var)))


def weighted_lehmer_mean(values, weights) -> float:
    """``sum(w v**2) / sum(w v)``: SHADE's mean of the successful F (L-SHADE's of CR too).

    ``weights`` need not be normalised.  0 when ``sum(w v) == 0`` (every successful value 0).
    """
    v, w = np.asarray(values, dtype=float), np.asarray(weights, dtype=float)
    den = float(np.sum(w * v))
    return float(np.sum(w * v * v) / den) if den > 0.0 else 0.0


def sample_parameters(M_CR, M_F, island, random_state):
    """CR and F of each trial from its island's memory.

    Parameters
    ----------
    M_CR, M_F : ndarray, shape (n_islands, H)
    island : ndarray of int, shape (m,)
        Island of each trial.
    random_state : numpy.random.Generator

    Returns
    -------
    CR, F : ndarray, shape (m,)
        ``CR`` in [0, 1], ``F`` in (0, 1].

    Notes
    -----
    Draws, in order: the cells ``r`` (m integers), ``CR`` (m normals), ``F`` (m uniforms turned
    into Cauchy numbers, then the re-draws of the non-positive ones).
    """
    island = np.asarray(island, dtype=np.intp)
    m, H = len(island), M_CR.shape[1]
    r = random_state.integers(0, H, size=m)
    CR = np.clip(M_CR[island, r] + CR_SIGMA * random_state.standard_normal(m), 0.0, 1.0)
    loc = M_F[island, r]
    F = loc + F_SCALE * np.tan(np.pi * (random_state.random(m) - 0.5))
    bad = np.flatnonzero(F <= 0.0)
    for _ in range(MAX_F_REDRAWS):
        if len(bad) == 0:
            break
        F[bad] = loc[bad] + F_SCALE * np.tan(np.pi * (random_state.random(len(bad)) - 0.5))
        bad = bad[F[bad] <= 0.0]
    F[bad] = F_MIN
    return CR, np.minimum(F, 1.0)


def improvement(F_parent, CV_parent, F_trial, CV_trial, f_range):
    """How much each trial improves on its parent in constrained dominance; 0 if it does not.

    * parent infeasible (``CV_parent > 0``): the relative reduction of the violation,
      ``(CV_parent - CV_trial) / CV_parent`` in (0, 1] when the trial violates less, else 0;
    * parent feasible, trial infeasible: 0 (the parent constrained-dominates it);
    * both feasible: ``sum_j (f_parent_j - f_trial_j) / f_range_j`` when the trial dominates the
      parent, else 0: the gain in every objective in units of the population's range of that
      objective.  A trial that is merely not dominated by its parent is no success: such trials
      survive often under crowding, and crediting their gain in one objective rewarded large
      random steps (measured: ZDT4, adaptive DE/rand/1 learned F 0.84 and reached g = 15.7, where a
      fixed CR = 0.1 reaches g = 1.7).

    Parameters
    ----------
    F_parent, F_trial : ndarray, shape (m, n_obj)
    CV_parent, CV_trial : ndarray, shape (m,)
    f_range : ndarray, shape (n_obj,)
        Positive range of each objective (e.g. over the feasible merged population).

    Returns
    -------
    delta : ndarray, shape (m,), >= 0
    """
    F_parent, F_trial = np.asarray(F_parent, float), np.asarray(F_trial, float)
    cvp = np.asarray(CV_parent, float).reshape(-1)
    cvt = np.asarray(CV_trial, float).reshape(-1)
    delta = np.zeros(len(cvp))
    inf_p = cvp > 0.0
    delta[inf_p] = np.maximum(0.0, cvp[inf_p] - cvt[inf_p]) / cvp[inf_p]
    both = ~inf_p & (cvt <= 0.0)
    diff = (F_parent[both] - F_trial[both]) / f_range
    dominates = np.all(diff >= 0.0, axis=1) & np.any(diff > 0.0, axis=1)
    delta[both] = np.where(dominates, np.sum(diff, axis=1), 0.0)
    return delta


def update_memory(state: AdaptiveState, island, CR, F, delta) -> None:
    """Write each island's successes (``delta > 0``) into its next memory cell, in place.

    ``M_CR[k, pos[k]] = weighted_lehmer_mean(CR_k, delta_k)`` and the same for ``F``, where ``CR_k``,
    ``F_k``, ``delta_k`` are the successful trials of island ``k``; then ``pos[k]`` advances by one
    (mod H).  Islands without a success are left as they are.
    """
    island = np.asarray(island, dtype=np.intp)
    ok = np.asarray(delta) > 0.0
    H = state.M_CR.shape[1]
    for k in np.unique(island[ok]):
        s = ok & (island == k)
        state.M_CR[k, state.pos[k]] = weighted_lehmer_mean(CR[s], delta[s])
        state.M_F[k, state.pos[k]] = weighted_lehmer_mean(F[s], delta[s])
        state.pos[k] = (state.pos[k] + 1) % H


def update_quality(quality, island, survived, n_islands: int, rate: float):
    """``(1 - rate) * quality + rate * share``: exponential smoothing of each island's share of
    surviving trials this generation (an island without trials keeps its quality).

    Parameters
    ----------
    quality : ndarray, shape (n_islands,)
    island : ndarray of int, shape (m,)
    survived : ndarray of bool, shape (m,)
    n_islands : int
    rate : float in (0, 1]

    Returns
    -------
    ndarray, shape (n_islands,)
    """
    island = np.asarray(island, dtype=np.intp)
    n = np.bincount(island, minlength=n_islands).astype(float)
    s = np.bincount(island, weights=np.asarray(survived, float), minlength=n_islands)
    share = np.divide(s, n, out=np.zeros(n_islands), where=n > 0)
    return np.where(n > 0, (1.0 - rate) * quality + rate * share, quality)


def update_quality_multiplicative(quality, island, survived, n_islands: int, eta: float, q_min: float = QUALITY_MIN):
    """Multiplicative weights on the islands' survivor shares.

    With ``share_k`` the share of island ``k``'s trials that survived this generation and ``mean``
    the share of all trials, ``q_k <- q_k * exp(eta * (share_k - mean) / mean)`` for every island with
    trials (the others keep their factor 1); then the qualities are divided by their sum and raised to
    at least ``q_min``.  When no trial survived (``mean == 0``) nothing changes.  Unlike the smoothed
    share (``update_quality``) the evidence accumulates: an island whose trials keep surviving twice
    as often as the average keeps growing, whatever the level of the shares.

    Parameters
    ----------
    quality : ndarray, shape (n_islands,), > 0
    island : ndarray of int, shape (m,)
    survived : ndarray of bool, shape (m,)
    n_islands : int
    eta : float > 0
    q_min : float >= 0

    Returns
    -------
    ndarray, shape (n_islands,)
    """
    island = np.asarray(island, dtype=np.intp)
    surv = np.asarray(survived, dtype=float)
    n = np.bincount(island, minlength=n_islands).astype(float)
    s = np.bincount(island, weights=surv, minlength=n_islands)
    q = np.asarray(quality, dtype=float)
    if n.sum() == 0 or s.sum() == 0:
        return q.copy()
    mean = s.sum() / n.sum()
    share = np.divide(s, n, out=np.zeros(n_islands), where=n > 0)
    q = q * np.exp(np.where(n > 0, eta * (share - mean) / mean, 0.0))
    return np.maximum(q / q.sum(), q_min)


def allocate_islands(quality, n_pop: int, floor: int):
    """Island sizes: ``floor`` members each, the rest of ``n_pop`` in proportion to ``quality``.

    The proportional shares are rounded by largest remainder (ties: the lower island index first),
    so the sizes are integers that sum to ``n_pop`` and every island has at least ``floor``.  Equal
    shares when every quality is 0.

    Parameters
    ----------
    quality : ndarray, shape (n_islands,), >= 0
    n_pop : int
    floor : int, ``floor * n_islands <= n_pop``

    Returns
    -------
    sizes : ndarray of int, shape (n_islands,)
    """
    q = np.asarray(quality, dtype=float)
    n = len(q)
    if floor * n > n_pop:
        raise ValueError(f"island floor {floor} x {n} islands exceeds the population {n_pop}")
    rest = n_pop - floor * n
    w = q / q.sum() if q.sum() > 0 else np.full(n, 1.0 / n)
    share = rest * w
    base = np.floor(share).astype(np.intp)
    left = rest - int(base.sum())
    order = np.lexsort((np.arange(n), -(share - base)))
    base[order[:left]] += 1
    return floor + base


def update_archive(archive, replaced, max_size: int, random_state):
    """JADE's archive: append the replaced parents, then keep ``max_size`` rows chosen at random.

    Parameters
    ----------
    archive : ndarray, shape (n_a, n_var)
    replaced : ndarray, shape (n_r, n_var)
    max_size : int >= 0
    random_state : numpy.random.Generator
        Used only when the archive overflows.

    Returns
    -------
    ndarray, shape (min(n_a + n_r, max_size), n_var)
    """
    A = np.vstack([archive, replaced]) if len(replaced) else archive
    if len(A) > max_size:
        keep = np.sort(random_state.choice(len(A), size=max_size, replace=False))
        A = A[keep]
    return A
