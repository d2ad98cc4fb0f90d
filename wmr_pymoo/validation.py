"""Checks of user-given values: one-line ``ValueError`` naming the parameter and the value.

Every check raises ``ValueError("KEY: what is wrong (got VALUE)")``: one line, the key as the user
wrote it (a scenario key such as ``robot.tau_max``, an option such as ``--pop``, a parameter such as
``pop_size``), the value printed plainly (``plain``: a NumPy scalar as its number, a long list cut
short).  ``ScenarioError`` prefixes the file.  The accepted ranges of physical quantities are in
``RANGES`` (SI units); ``docs/validation.md`` says why each range is what it is.
"""
from __future__ import annotations

import math
import os
from numbers import Integral, Real

import numpy as np

#: Longest value printed in a message, characters; longer ones are cut with " ... (N items)".
MAX_VALUE_CHARS = 120

#: Accepted closed ranges ``(low, high, unit)`` of the physical quantities, SI.  Outside them the
#: float arithmetic of the planner (squares of lengths, torque ratios squared times durations) is no
#: longer trustworthy or the value is not a robot's; docs/validation.md gives the reasons.
RANGES = {
    "coordinate": (-1e5, 1e5, "m"),        # |x|, |y| of workspace, start, goal, obstacles: 100 km
    "extent": (1e-3, 2e5, "m"),            # workspace width and height
    "size": (1e-4, 1e5, "m"),              # obstacle sizes and radii
    "velocity": (-1e3, 1e3, "m/s"),       # each component of an obstacle's or the goal's velocity
    "robot_length": (1e-3, 1e2, "m"),      # wheel radius, half track, footprint radius
    "mass": (1e-3, 1e6, "kg"),
    "inertia": (1e-10, 1e9, "kg*m^2"),
    "tau_max": (1e-6, 1e6, "N*m"),
    "v_max": (1e-4, 1e2, "m/s"),
    "a_max": (1e-4, 1e3, "m/s^2"),
    "j_max": (1e-4, 1e5, "m/s^3"),
    "duration": (1e-3, 1e5, "s"),          # bounds of one segment's duration
    "weight": (1e-3, 1e3, ""),             # NURBS control-point weights
    "angle": (-360.0, 360.0, "deg"),
    "scale": (1e-6, 1e6, ""),              # mesh scale factor
}
#: Most NURBS segments of a scenario's path (each adds three decision variables and m samples).
MAX_SEGMENTS = 1000
#: Most NURBS spans of a ``Scene`` built directly (the refinement multiplies the segments).
MAX_SPANS = 100_000
#: Nearest a static goal may be to the start, m: closer, there is nothing to plan.
MIN_TRAVEL = 1e-3
#: Most memory a run may plan to take, bytes: 8 GiB (a laptop's), or the machine's RAM if smaller.
MEMORY_CAP = 8 * 2**30
#: Bytes one trajectory sample takes during a population's evaluation, and per obstacle on top
#: (tracemalloc peak of ``TrajectoryModel.evaluate``: 327 B on app1, 2 obstacles; 497 B on app3, 9).
EVAL_BYTES_PER_SAMPLE, EVAL_BYTES_PER_OBSTACLE = 330.0, 20.0
#: Bytes one sample of ``Trajectory.sample`` takes (tracemalloc peak: 1057-1064 B, 1e4 and 1e5 samples).
EXPORT_BYTES_PER_SAMPLE = 1100.0

def plain(value, limit: int = MAX_VALUE_CHARS) -> str:
    """``value`` for a message: NumPy scalars as plain numbers, arrays as lists, cut to ``limit`` chars."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    elif isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float):
        text = repr(value)
    elif isinstance(value, (list, tuple)):
        text = repr(_plain_items(value))
    else:
        text = repr(value)
    if len(text) > limit:
        n = f" ({len(value)} items)" if isinstance(value, (list, tuple, dict, str)) else ""
        text = text[:limit] + " ..." + n
    return text


def _plain_items(seq):
    out = [_plain_items(v) if isinstance(v, (list, tuple)) else
           (v.item() if isinstance(v, np.generic) else v) for v in seq]
    return type(seq)(out) if isinstance(seq, tuple) else out


def fail(key: str, msg: str, value) -> None:
    """Raise the one-line ``ValueError`` "KEY: MSG (got VALUE)"."""
    raise ValueError(f"{key}: {msg} (got {plain(value)})")


def _is_number(value) -> bool:
    return isinstance(value, (Real, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))


def require_int(key: str, value, low: int, high: int | None = None) -> int:
    """``value`` as an int if it is an integer (not a bool) in ``[low, high]``; else ``ValueError``."""
    ok = isinstance(value, (Integral, np.integer)) and not isinstance(value, (bool, np.bool_))
    if not ok or value < low or (high is not None and value > high):
        span = f">= {low}" if high is None else f"in [{low}, {high}]"
        fail(key, f"expected an integer {span}", value)
    return int(value)


def require_number(key: str, value, low: float | None = None, high: float | None = None, unit: str = "",
                   low_open: bool = False) -> float:
    """``value`` as a finite float in ``[low, high]`` (``(low, high]`` with ``low_open``); else ``ValueError``.

    An int too large for a float is refused like any out-of-range number (not an ``OverflowError``).
    """
    if not _is_number(value):
        fail(key, "expected a number", value)
    try:
        x = float(value)
    except OverflowError:
        x = math.inf if value > 0 else -math.inf
    if not math.isfinite(x):
        fail(key, "expected a finite number", value)
    below = low is not None and (x <= low if low_open else x < low)
    above = high is not None and x > high
    if below or above:
        u = f" {unit}" if unit else ""
        if high is None:
            span = f"> {low:g}{u}" if low_open else f">= {low:g}{u}"
        elif low is None:
            span = f"<= {high:g}{u}"
        else:
            span = f"in {'(' if low_open else '['}{low:g}, {high:g}]{u}"
        fail(key, f"expected a number {span}", value)
    return x


def require_quantity(key: str, value, quantity: str) -> float:
    """``value`` checked against ``RANGES[quantity]`` (a finite float within its physical range)."""
    low, high, unit = RANGES[quantity]
    return require_number(key, value, low, high, unit)


def require_string(key: str, value, choices=None, allow_empty: bool = False) -> str:
    """``value`` if it is a string (non-empty unless ``allow_empty``; one of ``choices`` if given)."""
    if choices is not None:
        if not isinstance(value, str) or value not in choices:
            fail(key, f"expected one of {', '.join(map(repr, choices))}", value)
        return value
    if not isinstance(value, str):
        fail(key, "expected a string", value)
    if not value and not allow_empty:
        fail(key, "expected a non-empty string", value)
    return value


def require_finite_rows(key: str, X) -> np.ndarray:
    """``X`` as a float array of shape (n, d) with only finite entries; else ``ValueError`` naming the first bad entry."""
    X = np.asarray(X, dtype=float)
    bad = np.argwhere(~np.isfinite(X))
    if len(bad):
        idx = tuple(int(i) for i in bad[0])
        fail(f"{key}[{', '.join(map(str, idx))}]", f"expected finite values ({len(bad)} are not)", X[idx])
    return X


def require_within(key: str, X: np.ndarray, xl: np.ndarray, xu: np.ndarray, rtol: float = 1e-9) -> None:
    """Every ``X[i, j]`` within ``[xl[j], xu[j]]`` (up to ``rtol`` of the range); else ``ValueError`` naming i, j."""
    tol = rtol * np.maximum(xu - xl, 1.0)
    out = (X < xl - tol) | (X > xu + tol)
    if np.any(out):
        i, j = (int(v) for v in np.argwhere(out)[0])
        fail(f"{key}[{i}, {j}]", f"outside the bounds [{float(xl[j])!r}, {float(xu[j])!r}] "
                                 f"({int(out.sum())} entries are)", X[i, j])


def format_bytes(n: float) -> str:
    """``n`` bytes as a short text: ``"74.5 GiB"``."""
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if n < 1024 or unit == "TiB":
            return f"{n:.1f} {unit}" if unit != "B" else f"{int(n)} B"
        n /= 1024
    return f"{n:.1f} TiB"


def memory_limit() -> float:
    """``MEMORY_CAP`` or the machine's physical memory if that is smaller, bytes."""
    try:
        ram = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):  # not POSIX
        ram = MEMORY_CAP
    return float(min(MEMORY_CAP, ram))


def require_memory(key: str, value, nbytes: float, what: str, limit: float | None = None) -> None:
    """Refuse ``value`` of ``key`` if ``what`` would need ``nbytes`` of memory, more than ``limit``
    (default ``memory_limit()``)."""
    limit = memory_limit() if limit is None else limit
    if nbytes > limit:
        fail(key, f"too large: {what} would need {format_bytes(nbytes)} of memory "
                  f"(at most {format_bytes(limit)})", value)


def require_population_fits(key: str, pop_size: int) -> None:
    """Refuse a population whose survival's (2 pop)^2 float pair matrices (parents and offspring)
    cannot fit in memory: pymoo's NSGA-II asked for 74.5 GiB at pop 100,000."""
    require_memory(key, pop_size, 8.0 * (2.0 * pop_size) ** 2, "the survival's pair matrices over parents and offspring")


def require_run_fits(pop_size: int, n_samples: int, n_obstacles: int, export_samples: int | None = None,
                     keys: dict | None = None, evaluated_samples: int | None = None) -> None:
    """Refuse, before any work, a run whose largest arrays cannot fit in memory (``memory_limit``).

    Estimated: the survival's and duplicate check's (2 pop)^2 float pair matrices over parents and
    offspring (pymoo's NSGA-II asked for 74.5 GiB at pop 100,000: pop^2 doubles); one population's
    evaluation, pop x n_samples x (``EVAL_BYTES_PER_SAMPLE`` + ``EVAL_BYTES_PER_OBSTACLE`` per
    obstacle, at most 32: beyond, one worst-obstacle constraint); the export of ``export_samples``.
    ``keys`` maps ``pop_size``, ``n_samples``, ``export_samples`` to the names the user gave them
    (``--pop``, ...); ``evaluated_samples``: the samples the model really takes per trajectory
    (``n_samples`` rounded to odd per segment), if known.
    """
    keys = {"pop_size": "pop_size", "n_samples": "n_samples", "export_samples": "export_samples", **(keys or {})}
    require_population_fits(keys["pop_size"], pop_size)
    per_sample = EVAL_BYTES_PER_SAMPLE + EVAL_BYTES_PER_OBSTACLE * min(n_obstacles, 32)
    n_eval = n_samples if evaluated_samples is None else evaluated_samples
    require_memory(keys["n_samples"], n_samples, float(pop_size) * n_eval * per_sample,
                   f"evaluating {pop_size} trajectories of {n_eval} samples")
    if export_samples is not None:
        require_memory(keys["export_samples"], export_samples, export_samples * EXPORT_BYTES_PER_SAMPLE,
                       f"sampling the exported trajectory {export_samples} times")
