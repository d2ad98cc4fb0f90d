"""``Normalization``: a fixed affine map of the objectives, ideal -> 0 and nadir -> 1 (for HV and
IGD+; not in the paper).

All objectives are minimised. ``F`` is always an ``(n, m)`` array of objective values (one row per
solution), ``G`` an ``(n, k)`` array of inequality constraints with ``G <= 0`` meaning feasible
(pymoo's convention).  See ``docs/metrics.md`` for the choices made where the paper is silent.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wmr_pymoo.indicators._checks import _as_vec

__all__ = ["Normalization"]


@dataclass(frozen=True, eq=False)
class Normalization:
    """Fixed affine objective normalisation ``(F - ideal) / (nadir - ideal)``.

    Parameters
    ----------
    ideal, nadir : array_like, shape (m,)
        Must be finite with ``nadir > ideal`` in every objective.
    """

    ideal: np.ndarray
    nadir: np.ndarray

    def __post_init__(self):
        ideal = np.asarray(self.ideal, dtype=float)
        if ideal.ndim != 1 or ideal.size == 0:
            raise ValueError(f"ideal must be a non-empty 1-D array, got shape {ideal.shape}")
        nadir = _as_vec(self.nadir, "nadir", ideal.size)
        ideal = _as_vec(ideal, "ideal", ideal.size)
        if np.any(nadir <= ideal):
            raise ValueError(
                f"nadir must be > ideal in every objective, got ideal={ideal.tolist()}, nadir={nadir.tolist()}"
            )
        object.__setattr__(self, "ideal", ideal)
        object.__setattr__(self, "nadir", nadir)

    @property
    def n_obj(self):
        return self.ideal.size

    def forward(self, F):
        """Normalise ``F`` (shape (n, m) or (m,)); ideal -> 0, nadir -> 1."""
        A = np.asarray(F, dtype=float)
        if A.shape[-1:] != (self.n_obj,):
            raise ValueError(f"F must have {self.n_obj} columns, got shape {A.shape}")
        return (A - self.ideal) / (self.nadir - self.ideal)
