"""Time law u(t): how fast the robot runs along the path parameter, rest-to-rest and C2.

The path parameter u in [0, S] has one unit per segment; segment s is traversed in the duration
h_s (a decision variable).  The parameter rate sigma(t) = u'(t) is C1 and piecewise quartic in the
normalized local time x = (t - t_s) / h_s of each segment:

    sigma = c_a + (c_b - c_a) S(x) + beta B(x),   S(x) = 3x^2 - 2x^3,   B(x) = x^2 (1 - x)^2,

with c_0 = c_S = 0 (rest at both ends), c_j = 2 / (h_{j-1} + h_j) at the junctions, and beta
chosen so that the segment integrates to one unit of u: beta = 30 (1/h - (c_a + c_b)/2).
Because S' and B, B' vanish at x = 0 and x = 1, u' and u'' are continuous at the junctions
(u is C2 in t, so p(t) = P(u(t)) is C2), u'(0) = u''(0) = u'(T) = u''(T) = 0 (velocity and
acceleration vanish at both ends), and u''' is bounded.  sigma > 0 inside (0, T) for every choice
of positive durations (proof in docs/formulation.md), so the motion never reverses.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def junction_rates(h: np.ndarray) -> np.ndarray:
    """Parameter rates at the segment boundaries.

    Parameters
    ----------
    h : ndarray, shape (n_pop, S)
        Segment durations in s, positive.

    Returns
    -------
    c : ndarray, shape (n_pop, S + 1)
        u' at t_0 = 0, t_1, ..., t_S = T in 1/s; zero at both ends.
    """
    n_pop, S = h.shape
    c = np.zeros((n_pop, S + 1))
    c[:, 1:S] = 2.0 / (h[:, :-1] + h[:, 1:])
    return c


@dataclass(frozen=True)
class TimeLawSamples:
    """The time law at fixed normalized local times; every field has shape (n_pop, S, m)."""

    t: np.ndarray  # absolute time, s
    xi: np.ndarray  # local path parameter u - s in [0, 1]
    s1: np.ndarray  # u', 1/s
    s2: np.ndarray  # u'', 1/s^2
    s3: np.ndarray  # u''', 1/s^3


def _shape_functions(x: np.ndarray) -> np.ndarray:
    """Rows: integral, value, 1st and 2nd derivative of S and B at x; shape (4, 2, m)."""
    x2, x3 = x * x, x * x * x
    IS, IB = x3 - 0.5 * x2 * x2, x3 / 3.0 - 0.5 * x2 * x2 + 0.2 * x3 * x2
    S, B = 3 * x2 - 2 * x3, x2 * (1 - x) ** 2
    dS, dB = 6 * x - 6 * x2, 2 * x * (1 - x) * (1 - 2 * x)
    ddS, ddB = 6 - 12 * x, 2 - 12 * x + 12 * x2
    return np.array([[IS, IB], [S, B], [dS, dB], [ddS, ddB]])


def time_law(h: np.ndarray, x: np.ndarray) -> TimeLawSamples:
    """Evaluate the time law at normalized local times ``x`` on every segment.

    Parameters
    ----------
    h : ndarray, shape (n_pop, S)
        Segment durations, s.
    x : ndarray, shape (m,)
        Normalized local times in [0, 1], the same on every segment.
    """
    h = np.asarray(h, dtype=float)
    c = junction_rates(h)
    ca, cb = c[:, :-1, None], c[:, 1:, None]
    hh = h[..., None]
    beta = 30.0 * (1.0 / hh - 0.5 * (ca + cb))
    F = _shape_functions(np.asarray(x, dtype=float))
    dc = cb - ca
    xi = hh * (ca * x + dc * F[0, 0] + beta * F[0, 1])
    s1 = ca + dc * F[1, 0] + beta * F[1, 1]
    s2 = (dc * F[2, 0] + beta * F[2, 1]) / hh
    s3 = (dc * F[3, 0] + beta * F[3, 1]) / (hh * hh)
    t0 = np.concatenate([np.zeros((h.shape[0], 1)), np.cumsum(h, axis=1)[:, :-1]], axis=1)
    t = t0[..., None] + hh * x
    return TimeLawSamples(t=t, xi=np.clip(xi, 0.0, 1.0), s1=np.maximum(s1, 0.0), s2=s2, s3=s3)


def locate(h: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Segment index and normalized local time of absolute times for one trajectory.

    Parameters
    ----------
    h : ndarray, shape (S,)
        Segment durations, s.
    t : ndarray, shape (m,)
        Times in [0, T], s (clipped to that range).

    Returns
    -------
    seg : ndarray of int, shape (m,)
    x : ndarray, shape (m,)
    """
    edges = np.concatenate([[0.0], np.cumsum(h)])
    t = np.clip(np.asarray(t, dtype=float), 0.0, edges[-1])
    seg = np.clip(np.searchsorted(edges, t, side="right") - 1, 0, len(h) - 1)
    x = np.clip((t - edges[seg]) / h[seg], 0.0, 1.0)
    return seg, x
