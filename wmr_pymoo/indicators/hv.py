"""Hypervolume after a fixed normalisation (pymoo ``HV``), and its curve over a run's generations
(not in the paper; a standard indicator for a reproducible comparison).

All objectives are minimised. ``F`` is always an ``(n, m)`` array of objective values (one row per
solution), ``G`` an ``(n, k)`` array of inequality constraints with ``G <= 0`` meaning feasible
(pymoo's convention).  See ``docs/metrics.md`` for the choices made where the paper is silent.
"""
from __future__ import annotations

import numpy as np

from wmr_pymoo.indicators._checks import _as_F, _as_scalar
from wmr_pymoo.indicators.normalization import Normalization

__all__ = ["convergence_curve", "hypervolume"]


def hypervolume(F, ideal, nadir, ref_factor=1.1):
    """Hypervolume of ``F`` after a fixed normalisation (pymoo ``HV``).

    Objectives are mapped by ``(F - ideal) / (nadir - ideal)`` and the
    reference point is ``ref_factor`` in every normalised coordinate, so the
    result lies in ``[0, ref_factor**m]``. Points that do not strictly
    dominate the reference point contribute nothing.

    Parameters
    ----------
    F : array_like, shape (n, m)
        May be empty (result 0.0).
    ideal, nadir : array_like, shape (m,)
    ref_factor : float, default 1.1
        Must be > 0.

    Returns
    -------
    float
    """
    from pymoo.indicators.hv import HV

    norm = Normalization(ideal, nadir)
    F = _as_F(F, allow_empty=True, n_obj=norm.n_obj)
    r = _as_scalar(ref_factor, "ref_factor")
    if r <= 0:
        raise ValueError(f"ref_factor must be > 0, got ref_factor={r}")
    if F.shape[0] == 0:
        return 0.0
    Fn = norm.forward(F)
    ref = np.full(norm.n_obj, r)
    # drop points that do not strictly dominate the reference point
    Fn = Fn[np.all(Fn < ref, axis=1)]
    if Fn.shape[0] == 0:
        return 0.0
    return float(HV(ref_point=ref)(Fn))


def convergence_curve(history, ideal, nadir, ref_factor=1.1):
    """Hypervolume of the feasible non-dominated set after every generation of a run.

    Parameters
    ----------
    history : sequence of pymoo algorithms
        ``res.history`` of a ``minimize(..., save_history=True)`` run.
    ideal, nadir : array_like, shape (m,)
        The fixed normalisation (see :func:`hypervolume`).

    Returns
    -------
    n_eval : ndarray of int, shape (n_gen,)
        Evaluations done after each generation.
    hv : ndarray, shape (n_gen,)
        Hypervolume then (0 while nothing is feasible).
    """
    n_eval, hv = [], []
    for algo in history:
        opt = algo.opt
        feasible = opt.get("CV")[:, 0] <= 0
        n_eval.append(int(algo.evaluator.n_eval))
        hv.append(hypervolume(opt.get("F")[feasible], ideal, nadir, ref_factor) if feasible.any() else 0.0)
    return np.asarray(n_eval), np.asarray(hv, dtype=float)
