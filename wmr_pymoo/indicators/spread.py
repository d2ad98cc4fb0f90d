"""SSM, the paper's solution spread measure (Section 4.3, eq. 25; Deb's spread Delta).

All objectives are minimised. ``F`` is always an ``(n, m)`` array of objective values (one row per
solution), ``G`` an ``(n, k)`` array of inequality constraints with ``G <= 0`` meaning feasible
(pymoo's convention).  See ``docs/metrics.md`` for the choices made where the paper is silent.
"""
from __future__ import annotations

import numpy as np

from wmr_pymoo.indicators._checks import _as_F

__all__ = ["ssm"]


def ssm(F, extremes=None, normalization=None):
    """Solution spread measure, eq. 25 (Deb's spread Delta, two objectives).

    ``SSM = (d_f + d_l + sum_i |d_i - d_bar|) / (d_f + d_l + (N-1) d_bar)``

    The front is sorted by F1 (ties by F2); ``d_i`` are the N-1 Euclidean
    distances between consecutive points, ``d_bar`` their mean; ``d_f``
    (``d_l``) is the distance from ``extremes[0]`` (``extremes[1]``) to the
    first (last) point of the sorted front. Lower is better (0: evenly spaced
    and reaching the extremes).

    Parameters
    ----------
    F : array_like, shape (N, 2)
        The front. Not deduplicated: duplicate points give ``d_i = 0`` and
        are penalised as lack of spread; call ``np.unique(F, axis=0)`` first
        to ignore them. Not filtered for dominance either.
    extremes : array_like, shape (2, 2), optional
        ``(e_first, e_last)``: extreme points of a reference front,
        ``e_first`` at the low-F1 end. Default: ``d_f = d_l = 0``.
    normalization : Normalization, optional
        If given, ``F`` and ``extremes`` are normalised first (eq. 25 itself
        is scale dependent; the paper uses raw objective values).

    Returns
    -------
    float >= 0
        ``1.0`` when the denominator vanishes, i.e. all points coincide (in
        particular N == 1) and ``d_f = d_l = 0``: Delta degenerates to 0/0,
        and 1.0 is its value for a collapsed front with extremes elsewhere.
    """
    F = _as_F(F, n_obj=2)
    E = None
    if extremes is not None:
        E = np.asarray(extremes, dtype=float)
        if E.shape != (2, 2) or not np.all(np.isfinite(E)):
            raise ValueError(f"extremes must be two finite 2-D points, shape (2, 2), got shape {E.shape}")
    if normalization is not None:
        F = normalization.forward(F)
        if E is not None:
            E = normalization.forward(E)
    order = np.lexsort((F[:, 1], F[:, 0]))
    S = F[order]
    d = np.linalg.norm(np.diff(S, axis=0), axis=1)
    d_bar = d.mean() if len(d) else 0.0
    if E is None:
        d_f = d_l = 0.0
    else:
        d_f = float(np.linalg.norm(E[0] - S[0]))
        d_l = float(np.linalg.norm(E[1] - S[-1]))
    num = d_f + d_l + np.abs(d - d_bar).sum()
    den = d_f + d_l + len(d) * d_bar
    if den == 0:
        return 1.0
    return float(num / den)
