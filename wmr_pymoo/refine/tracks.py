"""The refinement sweep's data: tracks, candidates, solve outcomes and the sweep's counters.

* ``Track``: one start carried along the sweep (its last point, the margins that passed, its
  ``TrackState``).
* ``Candidate``: a trajectory found (solved, or a time-scaled copy), with its objectives on the
  check's grid: what the refined front is taken from.
* ``Outcome``: what one solve gave (``SolveStatus``, the NLP's ``Solution``, the objectives on the
  check's grid, the margins that passed).
* ``SweepStats``: the counters that ``info`` reports.

The tracks' efforts at the sweep times are a table (``Sweep.efforts``: one row per track, one column
per sweep time, NaN where a track has no effort there) read by the rules of ``policies.py``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import enum

import numpy as np

from wmr_pymoo.model.timelaw import PiecewiseLaw
from wmr_pymoo.refine.nlp import DEFAULT_MARGINS, Solution
from wmr_pymoo.refine.starts import Start


class TrackState(enum.Enum):
    """Where a track stands in the sweep (``policies.prune``, ``policies.drop_redundant``).

    ``ACTIVE``: carried on; ``BEHIND``: carried on, but it failed or was more than ``PRUNE_FACTOR``
    times the best track at the last sweep time it reached; ``DROPPED``: so twice running, or
    redundant: no longer carried (tried again at a sweep time that no carried track reaches)."""

    ACTIVE = "active"
    BEHIND = "behind"
    DROPPED = "dropped"


@dataclass(eq=False)
class Track:
    """One start carried along the sweep: its last solution, the margins that passed, its state.
    Compared and hashed by identity (``eq=False``)."""

    start: Start
    margins: np.ndarray = field(default_factory=lambda: np.array(DEFAULT_MARGINS, dtype=float))
    last: Solution | None = None
    first: Solution | None = None  # its first point (``Sweep.fastest``), where its walk down begins
    effort: float = np.inf  # its last point's effort
    state: TrackState = TrackState.ACTIVE
    walk: bool = False  # its least time was not found (its minimum-time solves failed or did not
    # converge): walked down from its own time (``Sweep.walk_down``)
    ended: bool = False  # its sweep ended (a static scene's solve came out no lower than its last point
    # slowed down to that time, ``policies.sweep_ends``): no longer solved for; its last point's
    # time-scaled copies stand for it at the later sweep times (``Sweep.sweep_point``, ``Sweep.ended_copies``)


@dataclass(frozen=True, eq=False)
class Candidate:
    """A trajectory found: its objectives on the check's grid (T in s, effort), path and time law, the
    name of its start (``"<name>, slowed"`` for a time-scaled copy), and for a solved one the NLP's
    solution and the track it was found on (a gap's solve is carried from them; None for a copy)."""

    T: float
    effort: float
    ctrl: np.ndarray
    law: PiecewiseLaw
    name: str
    solution: Solution | None = None
    track: Track | None = None


class SolveStatus(enum.Enum):
    """How a solve ended (``Outcome.status``)."""

    SOLVED = "solved"  # the NLP succeeded and its result passed the dense check
    FAILED = "failed"  # the NLP failed (``Outcome.solution``: its result, where a rescue may begin)
    REJECTED = "rejected"  # every result, margins raised ``max_tightenings`` times, failed the check
    STOPPED = "stopped"  # ``RefineOptions.stop`` asked to stop before a solve


@dataclass(frozen=True, eq=False)
class Outcome:
    """What one solve gave.  ``solution``: the NLP's result (the checked one where ``SOLVED``, the
    failed one where ``FAILED``, the last one where ``REJECTED``; None where ``STOPPED``);
    ``F``: its objectives on the check's grid (T, effort) and ``margins``: the margins it passed
    with, both where ``SOLVED``."""

    status: SolveStatus
    solution: Solution | None = None
    F: np.ndarray | None = None
    margins: np.ndarray | None = None

    @property
    def ok(self) -> bool:
        return self.status is SolveStatus.SOLVED

    @property
    def failed(self) -> Solution | None:
        """The NLP's failed result (``FAILED``), else None."""
        return self.solution if self.status is SolveStatus.FAILED else None


@dataclass
class SweepStats:
    """The sweep's counters (``info`` of ``RefineResult``, under the same names)."""

    n_solves: int = 0  # NLP solves
    n_checks_failed: int = 0  # results that failed the dense check (solved again, margins raised)
    n_restarts: int = 0  # sweep solves made again from the last trajectory alone or from the start (``carry``)
    n_given_up: int = 0  # solves stopped by ``give_up``
    n_stalled: int = 0  # solves stopped stalled infeasible (``nlp.stalled``)
    n_halved: int = 0  # sweep steps halved after a failure (``Sweep.sweep_point``)
    n_walks_stopped: int = 0  # walks down stopped far above another track's efforts (``Sweep.walk_down``)
    n_split: int = 0  # solves in gaps of the front (``Sweep.split_gaps``)
    n_ended: int = 0  # tracks whose sweep ended above their slowed last point (``Sweep.sweep_point``)
    n_repeats: int = 0  # solves posed again, answered from what they gave (``Solver``)
    n_copies: int = 0  # time-scaled copies checked (``Sweep.fill_in``)
    n_failed_final_check: int = 0  # front members left out by ``Sweep.exported_front``
    n_wall_checks_failed: int = 0  # results whose footprint the dense check found too near a wall (``Sweep.check``)
