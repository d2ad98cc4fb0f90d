"""The adaptive HMODE's sixth island: NSGA-II's variation (SBX + polynomial mutation) for its members.

DE with success-history memories stalls on multimodal problems such as ZDT4 and DTLZ1 (the memories
learn large F, the trials jump between local fronts); pymoo's NSGA-II, whose SBX children stay near
their parents and whose polynomial mutation moves one variable at a time, does not.  The adaptive
HMODE therefore keeps one island whose trials are made as NSGA-II makes its offspring, re-sized each
generation by the same survivor shares as the DE islands (``allocate_islands``; under the default
multiplicative rule it holds most of the population for as long as its trials survive more often).

Plain NumPy around pymoo's own kernels (``cross_sbx``, ``mut_pm``), with an explicit
``random_state`` (``numpy.random.Generator``).
"""
from __future__ import annotations

import numpy as np
from pymoo.operators.crossover.sbx import cross_sbx
from pymoo.operators.mutation.pm import mut_pm

__all__ = ["draw_mates", "duplicate_rows", "redraw_duplicates", "sbx_pm_trials", "tournament_parents"]


def tournament_parents(rank_pos, m: int, random_state):
    """``m`` pairs of parents, each the winner of a binary tournament: of two members drawn uniformly
    (with replacement) the one earlier in the best-first order wins (NSGA-II's selection pressure).

    Parameters
    ----------
    rank_pos : ndarray of int, shape (n_pop,)
        ``rank_pos[i]``: position of member ``i`` in the best-first order (feasible by rank then
        crowding, then infeasible by CV: ``hmode.sorted_order``).
    m : int
    random_state : numpy.random.Generator

    Returns
    -------
    ndarray of int, shape (2, m)
        First and second parent of each pair.  Draws ``4 m`` integers.
    """
    rank_pos = np.asarray(rank_pos)
    c = random_state.integers(0, len(rank_pos), size=(2, m, 2))
    return np.where(rank_pos[c[..., 0]] <= rank_pos[c[..., 1]], c[..., 0], c[..., 1])


def draw_mates(targets, n_pop: int, random_state):
    """One mate per target, uniformly among the other ``n_pop - 1`` members.

    Returns an int array of the shape of ``targets``; ``mate[i] != targets[i]`` (``n_pop >= 2``).
    Draws ``len(targets)`` integers."""
    targets = np.asarray(targets, dtype=np.intp)
    r = random_state.integers(0, n_pop - 1, size=len(targets))
    return r + (r >= targets)  # skip the target itself


def sbx_pm_trials(X, targets, mates, xl, xu, eta_c, eta_m, random_state):
    """Trials of NSGA-II's variation: SBX of ``X[targets]`` with ``X[mates]``, the child of the target,
    then polynomial mutation.

    Exactly pymoo's ``SBX(eta=eta_c)`` (``prob_var`` 0.5, ``prob_exch`` 1, ``prob_bin`` 0.5; the
    first child, the one that takes the place of parent 1 = the target) followed by
    ``PM(eta=eta_m)`` with probability ``min(0.5, 1 / n_var)`` per variable (pymoo's default), on the
    same random stream as those classes' ``_do`` (a test checks this).  Every pair is crossed
    (NSGA-II's crossover probability 0.9 is left out: a DE island's trial is also always new).

    Parameters
    ----------
    X : ndarray, shape (n_pop, n_var)
    targets, mates : ndarray of int, shape (m,)
    xl, xu : ndarray, shape (n_var,)
        Finite bounds (SBX and PM need them).
    eta_c, eta_m : float
        Distribution indices of SBX and of the polynomial mutation.
    random_state : numpy.random.Generator

    Returns
    -------
    trial : ndarray, shape (m, n_var), within ``[xl, xu]``

    Notes
    -----
    Draws, in order: the exchange numbers ``(m, 1)`` (as SBX's ``_do``), ``cross_sbx``'s, ``mut_pm``'s.
    """
    targets = np.asarray(targets, dtype=np.intp)
    mates = np.asarray(mates, dtype=np.intp)
    m = len(targets)
    if m == 0:
        return np.empty((0, X.shape[1]))
    xl, xu = np.asarray(xl, float), np.asarray(xu, float)
    n_var = X.shape[1]
    pairs = np.stack([X[targets], X[mates]]).astype(float)
    col = np.ones((m, 1))
    random_state.random((m, 1))  # SBX._do's exchange draws (prob_exch = 1: no effect)
    Q = cross_sbx(pairs, xl, xu, eta_c * col, 0.5 * col, 0.5 * col, random_state=random_state)
    prob = np.full(m, min(0.5, 1.0 / n_var))
    return mut_pm(Q[0], xl, xu, np.full(m, float(eta_m)), prob, at_least_once=False, random_state=random_state)


def duplicate_rows(T, X):
    """Rows of ``T`` equal to a row of ``X`` or to an earlier row of ``T`` (exact equality).

    Returns a bool array of shape ``(len(T),)``."""
    T, X = np.asarray(T, float), np.asarray(X, float)
    dup = np.zeros(len(T), dtype=bool)
    for i in range(len(T)):
        dup[i] = bool(np.any(np.all(X == T[i], axis=1))) or bool(np.any(np.all(T[:i][~dup[:i]] == T[i], axis=1)))
    return dup


def redraw_duplicates(T, X, xl, xu, eta_m, random_state, max_rounds=10):
    """Make the trials ``T`` differ from every row of ``X`` and from each other: a trial that repeats
    one (SBX leaves a variable unchanged with probability 1/2 and skips parents closer than 1e-14,
    the mutation touches 1/n_var of them, so on a converged population many children are copies of a
    parent) gets a polynomial mutation of at least one variable (``mut_pm(..., at_least_once=True)``),
    repeated for the rows still duplicated, at most ``max_rounds`` times.  pymoo's NSGA-II removes
    such copies (``eliminate_duplicates=True``) and refills; without that it scores HV 0 on ZDT4
    (measured: 4 of 5 seeds, 10,000 evaluations).

    Returns a new array of the shape of ``T``.  Draws only for the duplicated rows."""
    T = np.array(T, dtype=float)
    xl, xu = np.asarray(xl, float), np.asarray(xu, float)
    prob = min(0.5, 1.0 / T.shape[1]) if T.ndim == 2 and T.shape[1] else 0.0
    for _ in range(max_rounds):
        dup = np.flatnonzero(duplicate_rows(T, X))
        if len(dup) == 0:
            break
        T[dup] = mut_pm(T[dup], xl, xu, np.full(len(dup), float(eta_m)), np.full(len(dup), prob),
                        at_least_once=True, random_state=random_state)
    return T
