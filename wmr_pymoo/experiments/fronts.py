"""Fronts of many runs: their non-dominated union (the reference front of an application), the
normalization it defines, and the indicators of one run's front against it.

The benchmark suite, the reproduction and ``benchmarks/bench_wmr_hv.py`` all measure their runs
with these: HV (reference point ``REF_FACTOR`` in normalized coordinates), IGD+ to the reference
front, and SSM with the reference front's end points as extremes.
"""
from __future__ import annotations

import numpy as np

from wmr_pymoo.indicators import Normalization, hypervolume, igd_plus, non_dominated_mask, ssm

__all__ = ["REF_FACTOR", "front_indicators", "nondominated_union", "normalization_of"]

#: HV's reference point in every normalized coordinate (the largest HV of two objectives is 1.21).
REF_FACTOR = 1.1


def nondominated_union(fronts, n_obj: int = 2) -> np.ndarray:
    """The non-dominated points of the union of ``fronts``, each once, sorted by F1 (then F2, ...).

    Parameters
    ----------
    fronts : iterable of array_like, each shape (n_k, n_obj) (or empty)
    n_obj : int

    Returns
    -------
    ndarray, shape (n, n_obj)
        (0, n_obj) if every front is empty.
    """
    U = np.vstack([np.reshape(np.asarray(F, dtype=float), (-1, n_obj)) for F in fronts] + [np.empty((0, n_obj))])
    if len(U) == 0:
        return U
    U = np.unique(U[non_dominated_mask(U)], axis=0)
    return U[np.lexsort(U.T[::-1])]


def normalization_of(front) -> Normalization:
    """``Normalization`` with ``ideal`` and ``nadir`` the column minimum and maximum of ``front``; an
    objective without spread (a single point) gets ``nadir = ideal + 1``."""
    front = np.asarray(front, dtype=float)
    ideal, nadir = front.min(axis=0), front.max(axis=0)
    nadir = np.where(nadir > ideal, nadir, ideal + 1.0)  # degenerate objective
    return Normalization(ideal, nadir)


def front_indicators(F, reference, norm: Normalization, ssm_normalized: bool = True,
                     ref_factor: float = REF_FACTOR) -> dict:
    """HV, IGD+ and SSM of one front against a reference front.

    Parameters
    ----------
    F : array_like, shape (n, 2)
        The run's feasible front (may be empty).
    reference : ndarray, shape (p, 2), or None
        Reference front: a true front, or the non-dominated union of all runs.
    norm : Normalization
        Fixed normalization of HV and IGD+ (and of SSM with ``ssm_normalized``).
    ssm_normalized : bool
        SSM on normalized objectives (the benchmark) or on the raw ones, as eq. 25 of the paper
        (the reproduction).
    ref_factor : float
        HV's reference point in normalized coordinates.

    Returns
    -------
    dict
        ``hv`` (0 for an empty front), ``igd_plus`` (inf for an empty front), ``ssm`` (extremes:
        the reference points of smallest and largest F1; None for an empty front).  Without a
        reference front: ``{"hv": 0.0, "igd_plus": inf, "ssm": None}``.
    """
    F = np.asarray(F, dtype=float).reshape(-1, 2)
    if reference is None or len(reference) == 0:
        return {"hv": 0.0, "igd_plus": float("inf"), "ssm": None}
    ends = reference[[np.argmin(reference[:, 0]), np.argmax(reference[:, 0])]]
    return {
        "hv": hypervolume(F, norm.ideal, norm.nadir, ref_factor),
        "igd_plus": igd_plus(F, reference, norm.ideal, norm.nadir),
        "ssm": ssm(F, extremes=ends, normalization=norm if ssm_normalized else None) if len(F) else None,
    }
