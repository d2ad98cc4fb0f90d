"""Which population members a DE mutation combines (the "selection" of pymoode's ``des.py``).

Plain NumPy kernels that take an explicit ``random_state`` (``numpy.random.Generator``): the
mutually distinct random indices ``r1 .. rk`` of each target, the ``best`` / ``best1`` / ``best2``
drawn from the first front, and that front under pymoo's constrained domination.  They implement
the paper's Appendix, step 4c (see ``docs/hmode.md``).
"""
from __future__ import annotations

import numpy as np
from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

__all__ = ["constrained_first_front", "draw_best_indices", "draw_distinct_indices"]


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
