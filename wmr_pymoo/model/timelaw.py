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
import math

import numpy as np

from wmr_pymoo.model.physics import power_law
from wmr_pymoo.validation import plain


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


def paper_law_coefficients(h: np.ndarray) -> np.ndarray:
    """Power coefficients, in the local time x, of the local path parameter of ``time_law``.

    On each segment xi(x) = h (c_a x + (c_b - c_a) IS(x) + beta IB(x)) with IS = x^3 - x^4/2 and
    IB = x^3/3 - x^4/2 + x^5/5 is a quintic in x; this returns its coefficients, so that
    ``PiecewiseLaw(h, paper_law_coefficients(h))`` is the paper's time law exactly.

    Parameters
    ----------
    h : ndarray, shape (S,), or (k, S) for k time laws at once
        Segment durations, s.

    Returns
    -------
    ndarray, shape (S, 6), or (k, S, 6)
        ``xi_s(x) = sum_k A[s, k] x**k``.  Element by element the same arithmetic for one law or
        many (the adaptive subdivision asks for the laws of many trajectories at once).
    """
    h = np.asarray(h, dtype=float)
    one = h.ndim < 2
    h = h.reshape(1, -1) if one else h
    c = junction_rates(h)
    ca, cb = c[:, :-1], c[:, 1:]
    beta = 30.0 * (1.0 / h - 0.5 * (ca + cb))
    dc = cb - ca
    A = np.zeros(h.shape + (6,))
    A[..., 1] = h * ca
    A[..., 3] = h * (dc + beta / 3.0)
    A[..., 4] = -0.5 * h * (dc + beta)
    A[..., 5] = 0.2 * h * beta
    return A[0] if one else A


def bernstein_to_power(d: int) -> np.ndarray:
    """Matrix P, shape (d + 1, d + 1), with power coefficients a = P @ b of Bernstein coefficients b:
    sum_i b_i B_i,d(x) = sum_k a_k x^k (the refinement NLP's laws are in Bernstein form)."""
    P = np.zeros((d + 1, d + 1))
    for i in range(d + 1):
        for k in range(i, d + 1):
            P[k, i] = math.comb(d, i) * math.comb(d - i, k - i) * (-1) ** (k - i)
    return P


def _compose_affine(a: np.ndarray, x0: float, x1: float) -> np.ndarray:
    """Power coefficients in y of p(x0 + (x1 - x0) y) for p with coefficients a."""
    out = np.zeros_like(a)
    span = x1 - x0
    for k, ak in enumerate(a):  # (x0 + span y)^k by the binomial theorem
        j = np.arange(k + 1)
        binom = np.array([math.comb(k, i) for i in j], dtype=float)
        out[:k + 1] += ak * binom * x0 ** (k - j) * span ** j
    return out


@dataclass(frozen=True, eq=False)
class PiecewiseLaw:
    """A rest-to-rest time law that is a polynomial of the local time on each span.

    Span s of the path parameter (u in [s, s + 1]) is traversed in the duration ``h[s]``; at the
    normalized local time x = (t - t_s) / h_s in [0, 1] the local parameter is
    xi_s(x) = sum_k A[s, k] x^k, with xi_s(0) = 0 and xi_s(1) = 1.  Then u' = xi_s'(x) / h_s,
    u'' = xi_s''(x) / h_s^2 and u''' = xi_s'''(x) / h_s^3.  The paper's law is the quintic case
    ``PiecewiseLaw.from_durations(h)``; the refinement stage optimizes A and h freely (with u, u', u''
    continuous at the junctions and u' = u'' = 0 at both ends, so rest-to-rest with zero torque).
    ``local`` and ``at`` evaluate the law by ``physics.power_law``, as the refinement NLP's rows do.

    Parameters
    ----------
    h : ndarray, shape (S,)
        Span durations, s (positive).
    A : ndarray, shape (S, d + 1)
        Power coefficients of each span's local parameter in the local time.
    """

    h: np.ndarray
    A: np.ndarray

    def __post_init__(self) -> None:
        h = np.asarray(self.h, dtype=float).reshape(-1)
        A = np.asarray(self.A, dtype=float)
        if A.ndim != 2 or A.shape[0] != h.size or A.shape[1] < 2:
            raise ValueError(f"time law: expected coefficients of shape ({h.size}, d + 1), got {A.shape}")
        if not (np.all(np.isfinite(h)) and np.all(h > 0.0) and np.all(np.isfinite(A))):
            raise ValueError("time law: durations must be positive and finite, coefficients finite")
        object.__setattr__(self, "h", h)
        object.__setattr__(self, "A", A)

    @classmethod
    def from_durations(cls, h) -> "PiecewiseLaw":
        """The paper's time law of ``time_law`` for the segment durations h, exactly."""
        return cls(np.asarray(h, dtype=float), paper_law_coefficients(h))

    @classmethod
    def from_bernstein(cls, h, B) -> "PiecewiseLaw":
        """The law of span durations h (S,) whose local parameters have the Bernstein coefficients
        B, shape (S, d + 1) (``bernstein_to_power``)."""
        B = np.asarray(B, dtype=float)
        return cls(h, (bernstein_to_power(B.shape[1] - 1) @ B.T).T)

    def bernstein(self, d: int | None = None) -> np.ndarray:
        """The Bernstein coefficients (S, d + 1) of the spans' local parameters, the law's degree
        elevated to d (default its own)."""
        d = self.degree if d is None else int(d)
        if d < self.degree:
            raise ValueError(f"bernstein: degree {d} is below the law's {self.degree}")
        A = np.zeros((self.n_spans, d + 1))
        A[:, :self.A.shape[1]] = self.A
        return np.linalg.solve(bernstein_to_power(d), A.T).T

    @property
    def n_spans(self) -> int:
        return self.h.size

    @property
    def degree(self) -> int:
        return self.A.shape[1] - 1

    @property
    def T(self) -> float:
        """Travel time, s."""
        return float(self.h.sum())

    @property
    def edges(self) -> np.ndarray:
        """Span start times and T, shape (S + 1,), s."""
        return np.concatenate([[0.0], np.cumsum(self.h)])

    def local(self, x) -> TimeLawSamples:
        """The law at the local times ``x`` (shape (m,)) of every span, as (1, S, m) samples."""
        x = np.asarray(x, dtype=float).reshape(-1)
        vals = power_law(list(self.A.T[:, :, None]), x, self.h[:, None])  # (S, m) each
        t = self.edges[:-1, None] + self.h[:, None] * x
        return TimeLawSamples(t=t[None], xi=np.clip(vals[0], 0.0, 1.0)[None], s1=np.maximum(vals[1], 0.0)[None],
                              s2=vals[2][None], s3=vals[3][None])

    def at(self, t) -> tuple[np.ndarray, TimeLawSamples]:
        """Span index (m,) and the law at absolute times t (s, clipped to [0, T]) as (1, 1, m) samples."""
        seg, x = locate(self.h, t)
        vals = power_law(list(self.A[seg].T), x, self.h[seg])  # (m,) each
        tt = self.edges[seg] + self.h[seg] * x
        return seg, TimeLawSamples(t=tt[None, None], xi=np.clip(vals[0], 0.0, 1.0)[None, None],
                                   s1=np.maximum(vals[1], 0.0)[None, None], s2=vals[2][None, None],
                                   s3=vals[3][None, None])

    def split(self, factor: int) -> "PiecewiseLaw":
        """The same law on ``factor`` times as many spans, each old span cut at u = s + q / factor.

        Exact: the piece of a polynomial between two local times, re-parameterized by its own local
        time, is a polynomial of the same degree.  Used with ``nurbs.refine_spans`` (same factor),
        which subdivides the path's spans the same way.
        """
        if isinstance(factor, bool) or not isinstance(factor, (int, np.integer)) or factor < 1:
            raise ValueError(f"factor: expected an integer >= 1, got {plain(factor)}")
        hs, As = [], []
        for h, a in zip(self.h, self.A):
            cuts = [0.0]
            for q in range(1, factor):  # the local time where xi = q / factor (xi is increasing)
                lo, hi = cuts[-1], 1.0
                for _ in range(60):
                    mid = 0.5 * (lo + hi)
                    lo, hi = (mid, hi) if np.polynomial.polynomial.polyval(mid, a) < q / factor else (lo, mid)
                cuts.append(0.5 * (lo + hi))
            cuts.append(1.0)
            for q in range(factor):
                b = factor * _compose_affine(a, cuts[q], cuts[q + 1])
                b[0] -= q
                hs.append(h * (cuts[q + 1] - cuts[q]))
                As.append(b)
        return PiecewiseLaw(np.array(hs), np.array(As))
