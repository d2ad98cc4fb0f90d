"""Occupancy-grid maps in the ROS ``map_server`` format, turned into obstacles (the only Pillow and
PyYAML imports).

A map is a YAML file (any YAML: read by PyYAML's ``safe_load``, so flow lists as below or block
lists as ``yaml.dump`` writes them, quoted strings and comments are all read)::

    image: small_flat.pgm        # relative to the YAML file; PGM, PNG, ... (whatever Pillow reads)
    resolution: 0.05             # m per cell
    origin: [0.0, 0.0, 0.0]      # pose of the lower-left cell's corner: x, y (m), yaw (rad)
    occupied_thresh: 0.65
    free_thresh: 0.196
    negate: 0                    # 0 or 1 (or false/true)
    mode: trinary                # optional: trinary (the default) or scale; raw is refused

As in ROS 2's ``map_server`` (nav2), a pixel of shade x (the mean of its channels) has the occupancy
p = (255 - x) / 255, or x / 255 with ``negate: 1``; the cell is occupied if p > occupied_thresh,
free if p < free_thresh, unknown otherwise.  The modes differ as map_server's do: ``trinary``
averages an image's alpha (its opacity) in with the colour channels; ``scale`` averages the colour
channels only and makes every pixel that is not fully opaque unknown.  (In ``scale`` map_server
gives the cells between the thresholds graded costs of 1 to 99; this planner has no graded costs and
keeps them unknown, as ``trinary`` does.)  ``raw`` (pixel values as cell values) is refused.
Numbers written as strings (``"0.05"``, ``5e-2``) are read as numbers, as map_server does.  Unknown
cells are obstacles by default (``unknown = "free"`` in the scenario frees them).

The occupied cells become obstacles exactly: every 4-connected set of occupied cells is one
obstacle (``RegionObstacle``, or ``PolygonObstacle`` when it is one rectangle) whose outline is the
union of its cells' squares (holes included, e.g. the rooms inside a flat's walls), and whose
convex parts are axis-aligned rectangles of whole cells (row runs merged down the rows, split to
at most ``MAX_PIECE`` m a side for the broadphase).  No simplification is made: the obstacles
cover every occupied cell and nothing else, so the bound "within half a cell" holds with zero
error and the map is conservative (occupied area never shrinks).  Cells touching only at a corner
are separate obstacles.
"""
from __future__ import annotations

import base64
import math
import zlib
from dataclasses import dataclass
from pathlib import Path
import re

import numpy as np
from scipy import ndimage

from wmr_pymoo.validation import plain
from wmr_pymoo.world.geometry import PolygonObstacle, RegionObstacle
from wmr_pymoo.world.polygons import union_of_boxes

#: Longest side of a rectangular piece of a map obstacle, m.  A long wall in one piece has a large
#: bounding circle, which the broadphase tests against every sample near any part of the wall.
MAX_PIECE = 1.0

_KEYS = {"image", "resolution", "origin", "occupied_thresh", "free_thresh", "negate", "mode"}


class MapError(ValueError):
    """A map file that cannot be used (the message names the file and the key)."""


@dataclass(frozen=True, eq=False)
class OccupancyGrid:
    """A map's cells, classified.

    Attributes
    ----------
    occupied : ndarray of bool, shape (rows, cols)
        Row 0 is the top of the image (largest y), as in the image file.
    unknown : ndarray of bool, shape (rows, cols)
    resolution : float
        Cell side, m.
    origin : tuple (x, y, yaw)
        Pose of the lower-left corner of the lower-left cell, m and rad.
    """

    occupied: np.ndarray
    unknown: np.ndarray
    resolution: float
    origin: tuple
    name: str = "map"
    unknown_occupied: bool = True

    def ros_cells(self) -> np.ndarray:
        """The cells as ``nav_msgs/msg/OccupancyGrid.data``, int8 of shape (rows * cols,): row-major from
        the lowest row (smallest y), 100 occupied, 0 free, -1 unknown (whether or not planning treats
        unknown cells as obstacles)."""
        codes = np.where(self.unknown, -1, np.where(self.occupied, 100, 0)).astype(np.int8)
        return codes[::-1].reshape(-1)

    def to_json(self) -> dict:
        """The grid as ``scene.json`` keeps it: the ROS cell codes, zlib-compressed, in base64."""
        rows, cols = self.occupied.shape
        return {"name": self.name, "resolution": float(self.resolution), "origin": [float(v) for v in self.origin],
                "rows": int(rows), "cols": int(cols), "unknown": "occupied" if self.unknown_occupied else "free",
                "cells_zlib_base64": base64.b64encode(zlib.compress(self.ros_cells().tobytes(), 9)).decode("ascii")}

    @classmethod
    def from_json(cls, data: dict) -> "OccupancyGrid":
        """Inverse of ``to_json``; ``ValueError`` on malformed data."""
        rows, cols = int(data["rows"]), int(data["cols"])
        codes = np.frombuffer(zlib.decompress(base64.b64decode(data["cells_zlib_base64"])), dtype=np.int8)
        if codes.size != rows * cols or not np.isin(codes, (-1, 0, 100)).all():
            raise ValueError(f"map {data.get('name')!r}: expected {rows} x {cols} cells of -1, 0 or 100")
        codes = codes.reshape(rows, cols)[::-1]
        unknown_occupied = data.get("unknown", "occupied") == "occupied"
        unknown = codes == -1
        occupied = (codes == 100) | (unknown & unknown_occupied)
        origin = tuple(float(v) for v in data["origin"])
        if len(origin) != 3:
            raise ValueError(f"map {data.get('name')!r}: origin: expected [x, y, yaw]")
        return cls(occupied=occupied, unknown=unknown, resolution=float(data["resolution"]), origin=origin,
                   name=str(data.get("name", "map")), unknown_occupied=unknown_occupied)

    def corner(self, row_edge: np.ndarray, col_edge: np.ndarray) -> np.ndarray:
        """Cell corners in the map's unrotated frame, shape (k, 2), m: the corner between rows
        row_edge - 1 and row_edge and columns col_edge - 1 and col_edge (integers, so that
        neighbouring cells share their corners exactly)."""
        n_rows = self.occupied.shape[0]
        return np.column_stack([col_edge, n_rows - np.asarray(row_edge)]) * self.resolution

    def to_world(self, xy: np.ndarray) -> np.ndarray:
        """Map-frame points (relative to the origin, unrotated) to world coordinates, m."""
        x, y, yaw = self.origin
        c, s = math.cos(yaw), math.sin(yaw)
        return np.asarray(xy, dtype=float) @ np.array([[c, s], [-s, c]]) + np.array([x, y])


def parse_map_yaml(text: str, path) -> dict:
    """The map's YAML as a dict, read by PyYAML's ``safe_load`` (every YAML form: flow or block lists,
    quoted strings, comments; no tags that build Python objects).  ``MapError``, one line naming the
    file and the line, for text that is not YAML or not a mapping."""
    import yaml

    try:
        meta = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        where = f"line {mark.line + 1}: " if mark is not None else ""
        what = " ".join(str(getattr(exc, "problem", None) or exc).split())
        raise MapError(f"{path}: {where}not valid YAML ({what})") from None
    if meta is None:
        raise MapError(f"{path}: empty; expected 'key: value' lines ({', '.join(sorted(_KEYS))})")
    if not isinstance(meta, dict):
        raise MapError(f"{path}: expected 'key: value' lines (a YAML mapping), got a {type(meta).__name__}")
    return {str(k): v for k, v in meta.items()}


#: A number written as a string, as yaml-cpp (map_server's YAML library) reads one where it expects a
#: number: ``"0.05"`` quoted, or ``5e-2``, which YAML 1.1 (PyYAML) leaves a string.
_NUMBER = re.compile(r"[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?")


def _numeric(v):
    """``v``, or the number a numeric string ``v`` spells (int when it has no point or exponent)."""
    if isinstance(v, str) and _NUMBER.fullmatch(v.strip()):
        t = v.strip()
        return int(t) if re.fullmatch(r"[-+]?[0-9]+", t) else float(t)
    return v


def load_occupancy_grid(path, unknown_occupied: bool = True) -> OccupancyGrid:
    """Read a map_server YAML and its image; ``MapError`` naming the file and key on bad input."""
    path = Path(path)
    try:
        meta = parse_map_yaml(path.read_text(), path)
    except (OSError, UnicodeDecodeError) as exc:
        raise MapError(f"{path}: cannot read: {exc}") from None
    for key in meta:
        if key not in _KEYS:
            raise MapError(f"{path}: {key}: unknown key (expected one of {', '.join(sorted(_KEYS))})")

    def need(key):
        if key not in meta:
            raise MapError(f"{path}: {key}: missing required key")
        return meta[key]

    def number(key, lo=None, hi=None, positive=False):
        v = _numeric(need(key))
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise MapError(f"{path}: {key}: expected a number (got {plain(v)})")
        if (positive and v <= 0) or (lo is not None and v < lo) or (hi is not None and v > hi):
            raise MapError(f"{path}: {key}: out of range (got {plain(v)})")
        return float(v)

    res = number("resolution", positive=True)
    occ_t, free_t = number("occupied_thresh", 0.0, 1.0), number("free_thresh", 0.0, 1.0)
    if free_t > occ_t:
        raise MapError(f"{path}: free_thresh: must not exceed occupied_thresh (got {plain(free_t)} > {plain(occ_t)})")
    negate = _numeric(need("negate"))
    if negate not in (0, 1) or isinstance(negate, float):  # 0, 1, or a YAML boolean, as map_server takes
        raise MapError(f"{path}: negate: expected 0 or 1 (got {plain(negate)})")
    origin = need("origin")
    origin = [_numeric(v) for v in origin] if isinstance(origin, list) else origin
    if not (isinstance(origin, list) and len(origin) == 3
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in origin)):
        raise MapError(f"{path}: origin: expected [x, y, yaw] (got {plain(origin)})")
    mode = meta.get("mode", "trinary")
    if mode == "raw":
        raise MapError(f"{path}: mode: raw is not supported (its cells hold pixel values, not occupancy); "
                       f"expected trinary or scale (got 'raw')")
    if mode not in ("trinary", "scale"):
        raise MapError(f"{path}: mode: expected trinary or scale (got {plain(mode)})")
    image = need("image")
    if not isinstance(image, str) or not image.strip():
        raise MapError(f"{path}: image: expected a file name (got {plain(image)})")
    channels = _read_image(path.parent / image if not Path(image).is_absolute() else Path(image), path)
    opaque = None
    if channels.shape[-1] == 4 and mode == "scale":  # scale: the colour's mean; a transparent pixel is unknown
        opaque = channels[..., 3] == 255.0
        channels = channels[..., :3]
    shade = channels.mean(axis=-1)  # trinary: alpha (opacity) averaged in with the colour, as map_server does
    p = shade / 255.0 if negate else (255.0 - shade) / 255.0
    occupied, free = p > occ_t, p < free_t
    if opaque is not None:
        occupied, free = occupied & opaque, free & opaque
    unknown = ~occupied & ~free
    if unknown_occupied:
        occupied = occupied | unknown
    return OccupancyGrid(occupied=occupied, unknown=unknown, resolution=res,
                         origin=(float(origin[0]), float(origin[1]), float(origin[2])), unknown_occupied=unknown_occupied)


def _read_image(image: Path, yaml_path) -> np.ndarray:
    """The pixels' channels as floats in [0, 255], shape (rows, cols, 3), or 4 with alpha (opacity)
    when the image has transparency."""
    from PIL import Image, UnidentifiedImageError
    if not image.exists():
        raise MapError(f"{yaml_path}: image: file {image} does not exist")
    try:
        with Image.open(image) as im:
            if im.mode in ("I", "I;16", "I;16B", "F"):
                raise MapError(f"{yaml_path}: image: {image} has {im.mode} pixels; expected 8-bit grey or colour")
            alpha = "A" in im.getbands() or "transparency" in im.info
            return np.asarray(im.convert("RGBA" if alpha else "RGB"), dtype=float)
    except (OSError, UnidentifiedImageError) as exc:
        raise MapError(f"{yaml_path}: image: cannot read {image}: {exc}") from None


def grid_rectangles(cells: np.ndarray, max_side: int | None = None) -> np.ndarray:
    """Disjoint axis-aligned rectangles of whole cells whose union is exactly the True cells.

    Each row's runs of True cells are extended down the following rows while the same run repeats
    there; rectangles longer than ``max_side`` cells are cut into equal pieces.

    Parameters
    ----------
    cells : ndarray of bool, shape (rows, cols)

    Returns
    -------
    ndarray of int, shape (k, 4)
        (row0, col0, row1, col1), half-open: rows row0..row1-1, columns col0..col1-1.
    """
    rows, cols = cells.shape
    padded = np.zeros((rows, cols + 2), dtype=np.int8)
    padded[:, 1:-1] = cells
    step = np.diff(padded, axis=1)
    open_runs = {}  # (c0, c1) -> first row
    out = []
    for r in range(rows + 1):
        if r < rows:
            starts, ends = np.flatnonzero(step[r] == 1), np.flatnonzero(step[r] == -1)
            runs = set(zip(starts.tolist(), ends.tolist()))
        else:
            runs = set()
        for run in list(open_runs):
            if run not in runs:
                out.append((open_runs.pop(run), run[0], r, run[1]))
        for run in runs:
            open_runs.setdefault(run, r)
    rects = np.array(sorted(out), dtype=np.intp).reshape(-1, 4)
    if max_side is None or len(rects) == 0:
        return rects
    pieces = []
    for r0, c0, r1, c1 in rects.tolist():
        nr, nc = -(-(r1 - r0) // max_side), -(-(c1 - c0) // max_side)
        re = np.linspace(r0, r1, nr + 1).round().astype(int)
        ce = np.linspace(c0, c1, nc + 1).round().astype(int)
        pieces += [(re[i], ce[j], re[i + 1], ce[j + 1]) for i in range(nr) for j in range(nc)]
    return np.array(pieces, dtype=np.intp).reshape(-1, 4)


def map_obstacles(grid: OccupancyGrid, name: str, max_piece: float = MAX_PIECE) -> list:
    """One obstacle per 4-connected set of occupied cells, named ``"<name>[k]"`` (k from 1, in the
    order of their first cell in the image's rows); exact, see the module docstring."""
    labels, n = ndimage.label(grid.occupied)  # 4-connectivity
    max_side = max(1, int(max_piece / grid.resolution))
    out = []
    # each component's rectangles from its bounding box of cells only (the whole grid per component
    # made a map of 2,000 x 2,000 cells and 1,800 components take minutes): the same rectangles,
    # offset back
    for k, box in enumerate(ndimage.find_objects(labels), start=1):
        rect = grid_rectangles(labels[box] == k, max_side) + np.array([box[0].start, box[1].start] * 2)
        lo = grid.corner(rect[:, 2], rect[:, 1])  # lower-left: below the last row, left of the first column
        hi = grid.corner(rect[:, 0], rect[:, 3])  # upper-right
        corners = lambda a, b: np.array([[a[0], a[1]], [b[0], a[1]], [b[0], b[1]], [a[0], b[1]]])
        parts = tuple(grid.to_world(corners(a, b)) for a, b in zip(lo, hi))
        (shell, holes), = union_of_boxes(lo, hi)
        label = f"{name}[{k}]"
        if len(parts) == 1:
            out.append(PolygonObstacle(label, parts[0]))
        else:
            out.append(RegionObstacle(label, grid.to_world(shell), tuple(grid.to_world(h) for h in holes), parts))
    return out
