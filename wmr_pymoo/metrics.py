"""Performance measures of Section 4 of the paper, as plain NumPy functions.

All objectives are minimised. ``F`` is always an ``(n, m)`` array of objective
values (one row per solution), ``G`` an ``(n, k)`` array of inequality
constraints with ``G <= 0`` meaning feasible (pymoo's convention).

Implemented:

* :func:`fuzzy_membership`, :func:`afmf`, :func:`union_bounds` -- AFMF, eq. 23
  (best compromise solution, Tables IV-VIII).
* :func:`rni` -- ratio of non-dominated individuals, eq. 24.
* :func:`ssm` -- solution spread measure (Deb's Delta), eq. 25.
* :func:`optimizer_overhead` -- OO, eq. 26.
* :func:`algorithm_effort` -- AE, eq. 27.
* :func:`hypervolume`, :func:`igd_plus` with a fixed :class:`Normalization`
  (not in the paper; standard indicators for a reproducible comparison).

See ``docs/metrics.md`` for the choices made where the paper is silent.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "Compromise",
    "Normalization",
    "afmf",
    "algorithm_effort",
    "fuzzy_membership",
    "hypervolume",
    "igd_plus",
    "non_dominated_mask",
    "optimizer_overhead",
    "rni",
    "ssm",
    "union_bounds",
]


# --------------------------------------------------------------------------
# input helpers
# --------------------------------------------------------------------------


def _as_F(F, name="F", allow_empty=False, n_obj=None):
    """Return ``F`` as a finite float ``(n, m)`` array or raise ValueError."""
    A = np.asarray(F, dtype=float)
    if A.ndim != 2:
        raise ValueError(f"{name} must be a 2-D array (n, m), got shape {A.shape}")
    if A.shape[1] == 0:
        raise ValueError(f"{name} must have at least one objective column, got shape {A.shape}")
    if n_obj is not None and A.shape[1] != n_obj:
        raise ValueError(f"{name} must have {n_obj} columns, got shape {A.shape}")
    if not allow_empty and A.shape[0] == 0:
        raise ValueError(f"{name} must contain at least one row, got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise ValueError(f"{name} must be finite, got non-finite values in {name}")
    return A


def _as_vec(v, name, m):
    """Return ``v`` as a finite float ``(m,)`` array or raise ValueError."""
    a = np.asarray(v, dtype=float)
    if a.shape != (m,):
        raise ValueError(f"{name} must have shape ({m},), got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {name}={a.tolist()}")
    return a


def _as_scalar(x, name):
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {name}={x!r}") from None
    if not np.isfinite(v):
        raise ValueError(f"{name} must be finite, got {name}={v}")
    return v


def non_dominated_mask(F):
    """Boolean mask of the non-dominated rows of ``F`` (minimisation).

    Row ``j`` is dominated if some row ``i`` satisfies ``F_i <= F_j`` in every
    objective and ``F_i < F_j`` in at least one. Identical rows do not dominate
    each other, so duplicates of a non-dominated point are all non-dominated.
    O(n^2 m) time, O(n m) memory.

    Parameters
    ----------
    F : array_like, shape (n, m)

    Returns
    -------
    mask : ndarray of bool, shape (n,)
    """
    F = _as_F(F, allow_empty=True)
    n = F.shape[0]
    dominated = np.zeros(n, dtype=bool)
    for i in range(n):
        le = np.all(F[i] <= F, axis=1)
        lt = np.any(F[i] < F, axis=1)
        dominated |= le & lt
    return ~dominated


# --------------------------------------------------------------------------
# 4.1 AFMF
# --------------------------------------------------------------------------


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


# --------------------------------------------------------------------------
# 4.2 RNI
# --------------------------------------------------------------------------


def rni(F, G=None, pop_size=None):
    """Ratio of non-dominated individuals, eq. 24.

    ``RNI = (#feasible non-dominated individuals) / P``. Only feasible rows
    (all ``G <= 0``) are counted, and dominance is checked among the feasible
    rows only. Duplicated non-dominated points each count.

    Parameters
    ----------
    F : array_like, shape (n, m)
        Objectives of the population (normally the final population).
    G : array_like, shape (n, k), optional
        Inequality constraints, feasible iff every entry ``<= 0``.
    pop_size : int, optional
        ``P``; default ``n``.

    Returns
    -------
    float in [0, 1]
    """
    F = _as_F(F, allow_empty=pop_size is not None)
    n = F.shape[0]
    if G is None:
        feasible = np.ones(n, dtype=bool)
    else:
        Ga = np.asarray(G, dtype=float)
        if Ga.ndim == 1 and n > 0 and Ga.shape[0] == n:
            Ga = Ga[:, None]
        if Ga.ndim != 2 or Ga.shape[0] != n:
            raise ValueError(f"G must have shape ({n}, k), got shape {Ga.shape}")
        if np.any(np.isnan(Ga)):
            raise ValueError("G must not contain NaN, got NaN in G")
        feasible = np.all(Ga <= 0, axis=1)
    if pop_size is None:
        P = n
    else:
        if isinstance(pop_size, bool) or int(pop_size) != pop_size or pop_size <= 0:
            raise ValueError(f"pop_size must be a positive integer, got pop_size={pop_size!r}")
        P = int(pop_size)
    Ff = F[feasible]
    count = int(non_dominated_mask(Ff).sum()) if len(Ff) else 0
    if count > P:
        raise ValueError(
            f"pop_size must be >= the number of non-dominated individuals ({count}), got pop_size={P}"
        )
    return count / P


# --------------------------------------------------------------------------
# 4.3 SSM
# --------------------------------------------------------------------------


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


# --------------------------------------------------------------------------
# 4.4 OO and 4.5 AE
# --------------------------------------------------------------------------


def optimizer_overhead(t_total, t_pfp):
    """Optimizer overhead, eq. 26: ``OO = (T_total - T_PFP) / T_PFP``.

    Parameters
    ----------
    t_total : float
        Total wall-clock time of the run (s).
    t_pfp : float
        Time spent in pure function evaluations (s), e.g.
        :attr:`TimedProblem.eval_time`.

    Returns
    -------
    float >= 0
    """
    t_total = _as_scalar(t_total, "t_total")
    t_pfp = _as_scalar(t_pfp, "t_pfp")
    if t_pfp <= 0:
        raise ValueError(f"t_pfp must be > 0, got t_pfp={t_pfp}")
    if t_total < t_pfp:
        raise ValueError(f"t_total must be >= t_pfp={t_pfp}, got t_total={t_total}")
    return (t_total - t_pfp) / t_pfp


def algorithm_effort(t_run, n_eval, t_first_gen=None):
    """Algorithm effort, eq. 27: ``AE = T_run / N_eval`` (s per evaluation).

    Parameters
    ----------
    t_run : float
        The fixed run time budget (s), > 0.
    n_eval : int
        Number of function evaluations done within ``t_run``, > 0.
    t_first_gen : float, optional
        Time of the first generation; the paper requires ``T_run > T_1stgen``.

    Returns
    -------
    float > 0
    """
    t_run = _as_scalar(t_run, "t_run")
    n = _as_scalar(n_eval, "n_eval")
    if t_run <= 0:
        raise ValueError(f"t_run must be > 0, got t_run={t_run}")
    if n <= 0:
        raise ValueError(f"n_eval must be > 0, got n_eval={n_eval!r}")
    if t_first_gen is not None:
        t1 = _as_scalar(t_first_gen, "t_first_gen")
        if t_run <= t1:
            raise ValueError(f"t_run must be > t_first_gen={t1}, got t_run={t_run}")
    return t_run / n


# --------------------------------------------------------------------------
# normalised HV and IGD+
# --------------------------------------------------------------------------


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
