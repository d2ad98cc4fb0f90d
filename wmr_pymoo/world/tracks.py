"""Obstacle tracks: an obstacle's reference point over time, from time-stamped samples (plain NumPy).

A moving obstacle either translates at a constant ``velocity`` or follows a ``ObstacleTrack``: samples
(t_i, x_i, y_i) with t strictly increasing, interpolated piecewise linearly in time, held at the
first sample before it and at the last after it.  The obstacle's shape is given at t = 0, as for a
constant velocity; the track moves it by its displacement d(t) = p(t) - p(0), p the interpolated
position (so d(0) = 0 and a track of a constant velocity v gives d(t) = t v on its time span).

Between samples the obstacle moves at most ``max_speed`` (the fastest segment's speed): p is
piecewise linear, so |p(t) - p(s)| <= max_i |p_{i+1} - p_i| / (t_{i+1} - t_i) |t - s| for all t, s
(the triangle inequality over the segments between s and t, each at most its own speed; a held part
moves at 0).  That bound is the speed the between-samples margins use (docs/formulation.md).

With headings that change (``turning``) a polygon also turns by ``rotation(t)`` = theta(t) - theta(0)
about the track's point at t = 0 (``geometry._Motion.place``), theta the unwrapped heading
interpolated and held as the position; ``max_turn_rate`` bounds its rate as ``max_speed`` bounds
the position's.

``read_csv_track`` reads the CSV file of a scenario's ``track = "FILE.csv"`` (columns t, x, y and an
optional heading); ``check_track`` validates samples from any source (the bag reader's too,
``world/bags.py``), each failure one line naming the file, the row and the column.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass

import numpy as np

from wmr_pymoo.validation import RANGES

#: The CSV columns of a track file, in this order; ``heading`` is optional.
CSV_COLUMNS = ("t", "x", "y")
CSV_HEADING = "heading"
#: Most samples read from one track (a 10 Hz track of a day is 864,000).
MAX_SAMPLES = 1_000_000
#: Largest track time, s (``RANGES["duration"]``'s upper end is the longest a segment may last).
MAX_TIME = 1e6


class TrackError(ValueError):
    """A track that cannot be used: the one-line message names the file, the row and the column."""


@dataclass(frozen=True, eq=False)
class ObstacleTrack:
    """Time-stamped positions of an obstacle's reference point, in SI.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Times, s, strictly increasing, n >= 2.
    xy : ndarray, shape (n, 2)
        Positions of the reference point (a disc's or rectangle's centre), m.
    heading : ndarray, shape (n,), optional
        Headings, rad: a polygon turns with them about the track's point (a disc turns into itself);
        unwrapped, then interpolated like the positions.
    source : str
        Where the samples came from (a file, a bag and topic), for messages and ``scene.json``.
    """

    t: np.ndarray
    xy: np.ndarray
    heading: np.ndarray | None = None
    source: str = ""

    def __post_init__(self):
        object.__setattr__(self, "t", np.asarray(self.t, dtype=float).reshape(-1))
        object.__setattr__(self, "xy", np.asarray(self.xy, dtype=float).reshape(-1, 2))
        if self.heading is not None:
            object.__setattr__(self, "heading", np.asarray(self.heading, dtype=float).reshape(-1))
        check_track(self.t, self.xy, self.heading, self.source or "track")
        step = np.diff(self.xy, axis=0)
        speed = np.sqrt(step[:, 0] ** 2 + step[:, 1] ** 2) / np.diff(self.t)
        object.__setattr__(self, "_max_speed", float(np.max(speed)))
        object.__setattr__(self, "_origin", self.position(0.0))
        # the heading unwrapped (a turn through +-pi is a small step, not a jump of 2 pi) and its
        # fastest segment's rate; turning: it changes anywhere by more than 1e-12 rad
        theta = None if self.heading is None else np.unwrap(self.heading)
        object.__setattr__(self, "_theta", theta)
        turning = theta is not None and float(np.max(np.abs(theta - theta[0]))) > 1e-12
        object.__setattr__(self, "_turning", turning)
        object.__setattr__(self, "_max_turn_rate",
                           float(np.max(np.abs(np.diff(theta)) / np.diff(self.t))) if turning else 0.0)
        object.__setattr__(self, "_theta0", float(np.interp(0.0, self.t, theta)) if turning else 0.0)

    def __repr__(self) -> str:
        return (f"ObstacleTrack({self.n_samples} samples, t in [{self.t[0]:g}, {self.t[-1]:g}] s, "
                f"max speed {self.max_speed:.6g} m/s, source={self.source!r})")

    @property
    def n_samples(self) -> int:
        return len(self.t)

    @property
    def max_speed(self) -> float:
        """The fastest segment's speed, m/s: a bound of |p(t) - p(s)| / |t - s| for all t != s."""
        return self._max_speed

    @property
    def origin(self) -> np.ndarray:
        """p(0), shape (2,), m: where the reference point is at t = 0."""
        return self._origin

    def position(self, t) -> np.ndarray:
        """p(t), shape (..., 2), m: piecewise linear in t, held before the first and after the last sample."""
        t = np.asarray(t, dtype=float)
        return np.stack([np.interp(t, self.t, self.xy[:, 0]), np.interp(t, self.t, self.xy[:, 1])], axis=-1)

    def displacement(self, t) -> np.ndarray:
        """d(t) = p(t) - p(0), shape (..., 2), m: how far the obstacle has moved since t = 0."""
        t = np.asarray(t, dtype=float)
        out = np.empty(t.shape + (2,))
        out[..., 0] = np.interp(t, self.t, self.xy[:, 0])
        out[..., 1] = np.interp(t, self.t, self.xy[:, 1])
        out -= self._origin
        return out

    @property
    def turning(self) -> bool:
        """Whether the heading changes (by more than 1e-12 rad): the shape then turns with it."""
        return self._turning

    @property
    def max_turn_rate(self) -> float:
        """The fastest segment's heading rate, rad/s (0 unless ``turning``): a bound of
        |theta(t) - theta(s)| / |t - s| for all t != s."""
        return self._max_turn_rate

    @property
    def unwrapped_heading(self) -> np.ndarray | None:
        """The headings unwrapped (steps of at most pi), shape (n,), rad; None without headings."""
        return self._theta

    @property
    def rotation_origin(self) -> float:
        """theta(0), the unwrapped heading interpolated at t = 0, rad (0 unless ``turning``)."""
        return self._theta0

    def rotation(self, t) -> np.ndarray:
        """The turn since t = 0, theta(t) - theta(0), shape (...), rad: the unwrapped heading
        interpolated piecewise linearly and held at both ends, as the position; 0 unless ``turning``."""
        t = np.asarray(t, dtype=float)
        if not self._turning:
            return np.zeros(t.shape)
        return np.interp(t, self.t, self._theta) - self._theta0

    def to_json(self) -> dict:
        """The samples as ``scene.json`` keeps them (SI, full precision): a run folder needs no track file."""
        out = {"t": self.t.tolist(), "x": self.xy[:, 0].tolist(), "y": self.xy[:, 1].tolist()}
        if self.heading is not None:
            out["heading"] = self.heading.tolist()
        out["source"] = self.source
        return out

    @classmethod
    def from_json(cls, data: dict, where: str = "track") -> "ObstacleTrack":
        heading = data.get("heading")
        return cls(np.asarray(data["t"], float), np.column_stack([np.asarray(data["x"], float),
                                                                  np.asarray(data["y"], float)]),
                   None if heading is None else np.asarray(heading, float), str(data.get("source", where)))


def check_track(t: np.ndarray, xy: np.ndarray, heading, where: str, first_row: int = 1,
                columns=("t", "x", "y", "heading"), unit: float = 1.0, unit_name: str = "m") -> None:
    """Refuse (``TrackError``) samples that are not a track: fewer than 2, not finite, times not strictly
    increasing or out of [-``MAX_TIME``, ``MAX_TIME``] s, positions out of the coordinate range (xy in
    ``unit_name``, ``unit`` m each).  The message names ``where`` (the file), the row (``first_row``
    for sample 0) and the column."""
    t, xy = np.asarray(t, float), np.asarray(xy, float)
    n = len(t)
    if n < 2:
        raise TrackError(f"{where}: a track needs at least 2 samples, got {n}")
    if n > MAX_SAMPLES:
        raise TrackError(f"{where}: more than {MAX_SAMPLES} samples ({n})")
    lo, hi, _ = RANGES["coordinate"]
    lo, hi = lo / unit, hi / unit
    tests = [(columns[0], t, -MAX_TIME, MAX_TIME, "s"), (columns[1], xy[:, 0], lo, hi, unit_name),
             (columns[2], xy[:, 1], lo, hi, unit_name)]
    if heading is not None:
        tests.append((columns[3], np.asarray(heading, float), -1e6, 1e6, "rad"))
    for name, values, low, high, unit in tests:
        bad = np.flatnonzero(~(np.isfinite(values) & (values >= low) & (values <= high)))
        if bad.size:
            k = int(bad[0])
            raise TrackError(f"{where}: row {k + first_row}, column {name}: expected a finite number in "
                             f"[{low:g}, {high:g}] {unit}, got {float(values[k])!r}")
    step = np.flatnonzero(~(np.diff(t) > 0.0))
    if step.size:
        k = int(step[0]) + 1
        raise TrackError(f"{where}: row {k + first_row}, column {columns[0]}: times must increase strictly "
                         f"({float(t[k])!r} after {float(t[k - 1])!r})")


def read_csv_track(path, unit: float = 1.0, unit_name: str = "m", angle_unit: str = "rad",
                   where: str | None = None) -> ObstacleTrack:
    """The track of a CSV file: a header row naming the columns t, x, y (and optionally heading), in
    any order, then one sample per row; t in s, x and y in the scenario's length unit (``unit`` m per
    unit), heading in its ``angle_unit``.  ``TrackError`` naming the file, row (1 = the header) and
    column otherwise."""
    where = str(path) if where is None else where
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.reader(f))
    except (OSError, UnicodeDecodeError) as exc:
        raise TrackError(f"{where}: cannot read the track: {exc}") from None
    rows = [r for r in rows if any(cell.strip() for cell in r)]  # blank lines are no samples
    if not rows:
        raise TrackError(f"{where}: empty track file (expected a header row t,x,y[,heading])")
    header = [h.strip() for h in rows[0]]
    missing = [c for c in CSV_COLUMNS if c not in header]
    unknown = [h for h in header if h not in (*CSV_COLUMNS, CSV_HEADING)]
    if missing or unknown or len(set(header)) != len(header):
        raise TrackError(f"{where}: row 1: expected the header columns t, x, y and optionally heading, "
                         f"got {','.join(header)}")
    cols = {name: header.index(name) for name in header}
    if len(rows) - 1 > MAX_SAMPLES:
        raise TrackError(f"{where}: more than {MAX_SAMPLES} samples ({len(rows) - 1})")
    values = np.empty((len(rows) - 1, len(header)))
    for i, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise TrackError(f"{where}: row {i}: expected {len(header)} columns ({','.join(header)}), got {len(row)}")
        for name, j in cols.items():
            try:
                values[i - 2, j] = float(row[j])
            except ValueError:
                raise TrackError(f"{where}: row {i}, column {name}: expected a number, got {row[j].strip()!r}") from None
    t = values[:, cols["t"]]
    xy = values[:, [cols["x"], cols["y"]]] * unit
    heading = None
    if CSV_HEADING in cols:
        heading = values[:, cols[CSV_HEADING]]
        heading = np.radians(heading) if angle_unit == "deg" else heading
    # the checks on the file's own numbers (rows from 2), before the units are applied to the ranges
    check_track(t, values[:, [cols["x"], cols["y"]]], values[:, cols[CSV_HEADING]] if heading is not None else None,
                where, first_row=2, unit=unit, unit_name=unit_name)
    return ObstacleTrack(t, xy, heading, where)
