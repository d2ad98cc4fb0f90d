"""IGD+ to a reference front after a fixed normalisation (pymoo ``IGDPlus``; not in the paper).

All objectives are minimised. ``F`` is always an ``(n, m)`` array of objective values (one row per
solution), ``G`` an ``(n, k)`` array of inequality constraints with ``G <= 0`` meaning feasible
(pymoo's convention).  See ``docs/metrics.md`` for the choices made where the paper is silent.
"""
from __future__ import annotations

from wmr_pymoo.indicators._checks import _as_F
from wmr_pymoo.indicators.normalization import Normalization

__all__ = ["igd_plus"]


def igd_plus(F, pf, ideal, nadir):
    """IGD+ of ``F`` w.r.t. reference front ``pf`` after a fixed normalisation.

    Both sets are mapped by ``(F - ideal) / (nadir - ideal)``, then
    ``IGD+ = mean_{z in pf} min_{a in F} || max(a - z, 0) ||_2`` (pymoo
    ``IGDPlus``). Lower is better; 0 iff every ``z`` is weakly dominated.

    Parameters
    ----------
    F : array_like, shape (n, m)
        May be empty (result ``inf``: no point approximates the front).
    pf : array_like, shape (p, m), p >= 1
    ideal, nadir : array_like, shape (m,)

    Returns
    -------
    float
    """
    from pymoo.indicators.igd_plus import IGDPlus

    norm = Normalization(ideal, nadir)
    F = _as_F(F, allow_empty=True, n_obj=norm.n_obj)
    P = _as_F(pf, name="pf", n_obj=norm.n_obj)
    if F.shape[0] == 0:
        return float("inf")
    return float(IGDPlus(norm.forward(P))(norm.forward(F)))
