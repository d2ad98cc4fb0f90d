"""AFMF, the paper's best compromise solution (Section 4.1, eq. 23): fuzzy memberships, their
average, and common bounds for comparing fronts (Tables IV-VIII).

All objectives are minimised. ``F`` is always an ``(n, m)`` array of objective values (one row per
solution), ``G`` an ``(n, k)`` array of inequality constraints with ``G <= 0`` meaning feasible
(pymoo's convention).  See ``docs/metrics.md`` for the choices made where the paper is silent.

``AFMFDecision`` offers the same choice as a pymoo ``DecisionMaking``, beside pymoo's own
(``PseudoWeights``, ``HighTradeoffPoints``): ``res.X[AFMFDecision().do(res.F)]``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pymoo.core.decision_making import DecisionMaking

from wmr_pymoo.indicators._checks import _as_F, _as_vec
from wmr_pymoo.indicators.nondominated import non_dominated_mask

__all__ = ["AFMFDecision", "Compromise", "afmf", "fuzzy_membership", "union_bounds"]


@dataclass(frozen=True, eq=False)
class Compromise:
    """Best compromise solution selected by AFMF.

    Attributes
    ----------
    index : int
        Row of ``F`` with the highest ``mu_avg`` (lowest index on ties).
    mu : ndarray, shape (m,)
        Fuzzy membership of each objective for that row.
    mu_avg : ndarray, shape (n,)
        Average membership of every row (eq. 23).
    """

    index: int
    mu: np.ndarray
    mu_avg: np.ndarray


def _bounds(F, F_min, F_max):
    m = F.shape[1]
    lo = F.min(axis=0) if F_min is None else _as_vec(F_min, "F_min", m)
    hi = F.max(axis=0) if F_max is None else _as_vec(F_max, "F_max", m)
    bad = hi < lo
    if np.any(bad):
        raise ValueError(
            f"F_max must be >= F_min in every objective, got F_min={lo.tolist()}, F_max={hi.tolist()}"
        )
    return lo, hi


def fuzzy_membership(F, F_min=None, F_max=None):
    """Fuzzy membership of each objective value (Section 4.1, minimisation).

    ``mu_ij = (F_max_j - F_ij) / (F_max_j - F_min_j)``, clipped to [0, 1]:
    1 at the best value, 0 at the worst.

    Parameters
    ----------
    F : array_like, shape (n, m)
        Objective values.
    F_min, F_max : array_like, shape (m,), optional
        Bounds per objective. Default: column minimum / maximum of ``F``
        (i.e. bounds over the given set). To compare several fronts on common
        bounds, as Tables IV-VIII do, pass :func:`union_bounds` of them.
        Values outside the bounds are clipped to 0 or 1.

    Returns
    -------
    mu : ndarray, shape (n, m)
        A degenerate objective (``F_max_j == F_min_j``) gets ``mu = 1`` for
        every row: it does not discriminate, and no solution is penalised.
    """
    F = _as_F(F)
    lo, hi = _bounds(F, F_min, F_max)
    span = hi - lo
    degenerate = span == 0
    safe = np.where(degenerate, 1.0, span)
    mu = (hi - F) / safe
    mu = np.clip(mu, 0.0, 1.0)
    mu[:, degenerate] = 1.0
    return mu


def afmf(F, F_min=None, F_max=None):
    """Average fuzzy membership (eq. 23) and the best compromise solution.

    Parameters
    ----------
    F : array_like, shape (n, m)
    F_min, F_max : array_like, shape (m,), optional
        As in :func:`fuzzy_membership` (default: bounds of ``F`` itself).

    Returns
    -------
    Compromise
        ``index`` of the row with the highest ``mu_avg`` (ties: lowest index),
        ``mu`` (m,) of that row, ``mu_avg`` (n,) for all rows.
    """
    mu = fuzzy_membership(F, F_min, F_max)
    mu_avg = mu.mean(axis=1)
    index = int(np.argmax(mu_avg))  # argmax returns the first maximum
    return Compromise(index=index, mu=mu[index].copy(), mu_avg=mu_avg)


class AFMFDecision(DecisionMaking):
    """The best compromise (highest average fuzzy membership, eq. 23) as a pymoo ``DecisionMaking``.

    ``AFMFDecision().do(F)`` returns the row index that ``afmf(F).index`` gives, so it can stand where
    pymoo's decision makers do::

        k = AFMFDecision().do(res.F)          # or PseudoWeights(w).do(res.F)
        x_best = res.X[k]

    Parameters
    ----------
    ideal, nadir : array_like, shape (m,), optional
        The bounds ``F_min`` and ``F_max`` of the memberships (default: those of ``F``; pass
        ``union_bounds`` of several fronts to compare them on common bounds).

    Notes
    -----
    ``do(F, return_compromise=True)`` returns ``(index, Compromise)``.  An empty ``F`` gives ``None``
    (pymoo's ``default_if_empty`` of a decision maker).
    """

    def __init__(self, ideal=None, nadir=None, **kwargs):
        super().__init__(ideal=ideal, nadir=nadir, **kwargs)

    def _do(self, F, return_compromise=False, **kwargs):
        best = afmf(F, self.ideal, self.nadir)
        return (best.index, best) if return_compromise else best.index


def union_bounds(*fronts):
    """Objective bounds ``(F_min, F_max)`` over the non-dominated union of fronts.

    Use these as common AFMF bounds when comparing algorithms (Tables IV-VIII
    report one ``F_min``/``F_max`` row shared by NSGA-II and HMODE).
    ``F_min`` equals the minimum over the plain union; ``F_max`` is the nadir
    of the non-dominated union, so dominated points do not stretch the scale.

    Parameters
    ----------
    *fronts : array_like, each shape (n_k, m)

    Returns
    -------
    F_min, F_max : ndarray, shape (m,)
    """
    if len(fronts) == 0:
        raise ValueError("union_bounds needs at least one front, got fronts=()")
    arrs = [_as_F(f, name=f"fronts[{k}]", allow_empty=True) for k, f in enumerate(fronts)]
    m = arrs[0].shape[1]
    for k, a in enumerate(arrs):
        if a.shape[1] != m:
            raise ValueError(f"fronts[{k}] must have {m} columns, got shape {a.shape}")
    U = np.vstack(arrs)
    if U.shape[0] == 0:
        raise ValueError("union_bounds needs at least one point, got only empty fronts")
    ND = U[non_dominated_mask(U)]
    return ND.min(axis=0), ND.max(axis=0)
