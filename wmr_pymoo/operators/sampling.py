"""Initial populations for ``WMRProblem``, and a pymoo Sampling from a name.

The paper samples the decision vector uniformly in its bounds.  Most such paths loop and turn
sharply, and with the paper's robot (I = 26 kg m^2, tau_max = 1 N m: angular acceleration at most
about 0.026 rad/s^2) they violate the torque limit by orders of magnitude.  ``CorridorSampling``
places the free control points near the straight start-goal segment instead, spread laterally,
and draws the durations uniformly; the optimizer then bends the paths around the obstacles.
"""
from __future__ import annotations

import numpy as np
from pymoo.core.sampling import Sampling
from pymoo.operators.sampling.rnd import FloatRandomSampling


def corridor_sample(n: int, start, goal, n_free: int, lateral: float, xl, xu, n_dur: int,
                    random_state: np.random.Generator) -> np.ndarray:
    """Decision vectors with control points around the start-goal segment.

    Control point i (1 ... n_free) is drawn at ``start + s_i (goal - start) + N(0, lateral^2) e_perp``
    with s_i = i / (n_free + 1) and a common lateral offset profile per individual (a random
    amplitude times a random smooth bump) plus independent jitter, then clipped to the bounds.

    Parameters
    ----------
    n : int
        Number of individuals.
    start, goal : array_like, shape (2,)
    n_free : int
        Number of free control points.
    lateral : float
        Standard deviation of the lateral offsets, m.
    xl, xu : ndarray, shape (n_var,)
        Bounds; the last ``n_dur`` variables are durations, drawn uniformly.
    random_state : numpy.random.Generator

    Returns
    -------
    ndarray, shape (n, 2 n_free + n_dur)
    """
    start, goal = np.asarray(start, float), np.asarray(goal, float)
    d = goal - start
    length = max(np.linalg.norm(d), 1e-12)
    e_par, e_perp = d / length, np.array([-d[1], d[0]]) / length
    s = np.arange(1, n_free + 1) / (n_free + 1)
    amp = random_state.normal(0.0, lateral, size=(n, 1))
    center = random_state.uniform(0.0, 1.0, size=(n, 1))
    width = random_state.uniform(0.2, 0.8, size=(n, 1))
    bump = np.exp(-0.5 * ((s - center) / width) ** 2)
    offset = amp * bump + random_state.normal(0.0, 0.1 * lateral, size=(n, n_free))
    along = random_state.normal(0.0, 0.05 * length, size=(n, n_free))
    pts = start + (s[None, :, None] * length + along[..., None]) * e_par + offset[..., None] * e_perp
    X = np.empty((n, 2 * n_free + n_dur))
    X[:, :2 * n_free] = pts.reshape(n, -1)
    X[:, 2 * n_free:] = random_state.uniform(xl[2 * n_free:], xu[2 * n_free:], size=(n, n_dur))
    return np.clip(X, xl, xu)


class CorridorSampling(Sampling):
    """Initial population around the straight start-goal segment (see module docstring).

    Parameters
    ----------
    lateral : float
        Standard deviation of the lateral offset in units of the start-goal distance (default 0.4).
    """

    def __init__(self, lateral: float = 0.4):
        super().__init__()
        if not lateral > 0:
            raise ValueError(f"lateral must be positive, got {lateral!r}")
        self.lateral = lateral

    def _do(self, problem, n_samples, random_state=None, **kwargs):
        scene = problem.scene
        dist = float(np.linalg.norm(scene.goal - scene.start))
        return corridor_sample(n_samples, scene.start, scene.goal, problem.model.n_free,
                               self.lateral * dist, problem.xl, problem.xu, scene.segments, random_state)


def make_sampling(sampling="corridor"):
    """A pymoo Sampling from a name ("corridor" or "uniform") or a Sampling instance (returned as is)."""
    if sampling == "corridor":
        return CorridorSampling()
    if sampling == "uniform":
        return FloatRandomSampling()
    if isinstance(sampling, str):
        raise ValueError(f"sampling: expected 'corridor' or 'uniform', got {sampling!r}")
    return sampling
