"""Scenario files: TOML loading and validation (``ScenarioError``), and ``scene.json`` read back.

A scenario file gives the workspace, start, goal, obstacles and their velocities in its
``length_unit`` ("m", "cm" or "mm"; velocities in length_unit per second), every angle in its
``angle_unit`` ("rad" or "deg"; without it headings in rad and a rectangle's angle in deg, as before
the key), and the robot (a preset of ``model.robot_presets`` with any key overridden), the limits
and the optional timing in SI.  Everything is converted to SI here, at the boundary; every key is in
docs/scenes.md.  Validation errors are ``ScenarioError`` (a ``ValueError``) whose one-line message
names the file, the key and the value; warnings (``ScenarioWarning``) are given only for a file read
without error.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import replace
from pathlib import Path
import re
import tomllib
import warnings

import numpy as np

from wmr_pymoo.model.footprint import check_footprint, footprint_radius
from wmr_pymoo.model.nurbs import repeat_segment_weights
from wmr_pymoo.model.robot import Limits, RobotParams
from wmr_pymoo.model.robot_presets import DEFAULT_PRESET, get_preset
from wmr_pymoo.validation import MAX_SEGMENTS, MIN_TRAVEL, RANGES, plain, require_int, require_number, require_string
from wmr_pymoo.world.geometry import CircleObstacle, PolygonObstacle, RegionObstacle, rectangle_vertices
from wmr_pymoo.world.polygons import PolygonError, polygon_obstacle
from wmr_pymoo.world.scene import FOOTPRINT_WITH_TRACK, DOCKING_KEYS, DOCKING_POINTS, WORKSPACE_EDGES, Scene, derived_duration_bounds
from wmr_pymoo.world.tracks import ObstacleTrack, TrackError, read_csv_track

#: The shipped scenario files (package data).
SCENARIO_DIR = Path(__file__).resolve().parent.parent / "scenarios"
UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001}
#: ``angle_unit``: every angle of a file (headings, a rectangle's ``angle``) in it; rad inside.
ANGLE_UNITS = ("rad", "deg")
#: The scenario keys that are angles: headings (rad unless ``angle_unit = "deg"``) and a rectangle's
#: ``angle`` (deg in a file without ``angle_unit``, as before the key existed).
ANGLE_KEYS = {"start_heading": "rad", "goal_heading": "rad", "obstacles.angle": "deg"}
#: Largest scenario file read, bytes (a 20,000-obstacle file is about 2 MB).
MAX_FILE_BYTES = 32 * 2**20


def docking_min_segments(n_docking: int, n_headings: int) -> int:
    """Segments a path needs with ``n_docking`` straight stretches among its ``n_headings`` headings:
    a stretch puts ``DOCKING_POINTS`` of the S + 1 free control points on its heading ray, a heading
    without one a single point, and one free point must remain."""
    return 1 if n_docking == 0 else DOCKING_POINTS * n_docking + (n_headings - n_docking)


#: ``check_docking`` samples a straight stretch this many footprint radii apart.
DOCKING_CHECK_STEP = 0.05

#: The physical quantity (a key of ``validation.RANGES``) of each numeric scenario key, with the
#: indices left out, and whether the file gives it in its ``length_unit`` (else in SI).
KEY_QUANTITY = {
    "workspace.x": ("coordinate", True), "workspace.y": ("coordinate", True),
    "start": ("coordinate", True), "goal": ("coordinate", True), "goal_velocity": ("velocity", True),
    "robot.mass": ("mass", False), "robot.wheel_radius": ("robot_length", False),
    "robot.half_track": ("robot_length", False), "robot.radius": ("robot_length", False),
    "robot.inertia": ("inertia", False), "robot.tau_max": ("tau_max", False),
    "limits.v_max": ("v_max", False), "limits.a_max": ("a_max", False), "limits.j_max": ("j_max", False),
    "robot.wheel_speed_max": ("wheel_speed", False), "robot.motor_no_load_speed": ("wheel_speed", False),
    "limits.omega_max": ("omega_max", False),
    "timing.segment_duration": ("duration", False), "path.weights": ("weight", False),
    "obstacles.center": ("coordinate", True), "obstacles.vertices": ("coordinate", True),
    "obstacles.holes": ("coordinate", True),
    "obstacles.offset": ("coordinate", True), "obstacles.velocity": ("velocity", True),
    "obstacles.radius": ("size", True), "obstacles.size": ("size", True),
    "obstacles.scale": ("scale", False),
    "start_departure": ("extent", True), "goal_approach": ("extent", True),
}


class ScenarioError(ValueError):
    """A scenario that cannot be planned: the message names the file, the key and the value."""


class ScenarioWarning(UserWarning):
    """A scenario that plans but probably does not say what was meant (e.g. an obstacle that can
    never come near the robot)."""


def list_scenarios() -> list[str]:
    """Names of the shipped scenarios."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.toml"))


def resolve_scenario(name_or_path) -> Path:
    """Path of a shipped scenario name (``app1``) or of a scenario file.

    One rule: a string that is a shipped name (as ``list_scenarios`` gives it: no folder, no suffix)
    is always the shipped scenario, whatever the working folder holds; anything else (any other
    string, any ``Path``) is a file path, so ``./app1`` names a local file called ``app1``.
    """
    if isinstance(name_or_path, str) and name_or_path in list_scenarios():
        return SCENARIO_DIR / f"{name_or_path}.toml"
    p = Path(name_or_path)
    if p.is_dir():
        raise ScenarioError(f"{name_or_path}: is a folder, expected a scenario file or a shipped scenario "
                            f"(shipped: {', '.join(list_scenarios())})")
    if not p.exists():
        raise ScenarioError(f"{name_or_path}: no such scenario file or shipped scenario "
                            f"(shipped: {', '.join(list_scenarios())})")
    return p


def load_scenario(name_or_path) -> Scene:
    """Load and validate a scenario by shipped name or path; raises ``ScenarioError``."""
    path = resolve_scenario(name_or_path)
    return _ScenarioReader(path, _parse(path)).scene()


def _parse(path: Path) -> dict:
    """The parsed TOML of a scenario file; ``ScenarioError`` (one line) if it cannot be read or parsed."""
    try:
        return tomllib.loads(_read_text(path))
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML: {exc}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{path}: cannot read: {exc}") from None


class ScenarioFile:
    """A scenario file read once, for scenes of the same site with other endpoints.

    ``scene`` is the file's own ``Scene`` (``load_scenario``'s); ``with_endpoints`` gives the scene
    of the same file with another start, goal and headings, checked exactly as the file's own
    (inside the workspace, clear of the obstacles, the docking stretches, the headings' rays; the
    segments and the duration bounds derived again where the file leaves them to the scene), but
    with its obstacles (maps, meshes, polygons) as read the first time: a map is loaded once.
    """

    def __init__(self, name_or_path):
        self.path = resolve_scenario(name_or_path)
        self.data = _parse(self.path)
        self._loaded = {}
        self.scene = _ScenarioReader(self.path, self.data, self._loaded).scene()

    @property
    def length_unit(self) -> float:
        """Metres per length unit of the file (``length_unit``)."""
        return UNITS[self.data.get("length_unit", "m")]

    def with_endpoints(self, start, goal, start_heading=None, goal_heading=None, where: str | None = None) -> Scene:
        """The file's scene with these endpoints, given in the file's units (its ``length_unit``, and
        its angle unit for the headings; None: no heading).  A bad endpoint raises ``ScenarioError``
        naming ``where`` (e.g. a query's row) beside the file."""
        data = {k: v for k, v in self.data.items() if k not in ("start_heading", "goal_heading")}
        data["start"], data["goal"] = list(start), list(goal)
        for key, value in (("start_heading", start_heading), ("goal_heading", goal_heading)):
            if value is not None:
                data[key] = value
        # the file's own obstacle tuple from the start: what is kept per map knows it by that tuple (the
        # routes' graph and their cache, asked by the segment count while the scene is read, then by
        # the sampling and the refinement: one class search per query, not two)
        return _ScenarioReader(self.path, data, self._loaded, where, own_obstacles=self.scene.obstacles).scene()


def _read_text(path: Path) -> str:
    """The text of a regular file of at most ``MAX_FILE_BYTES`` (never a device such as /dev/zero)."""
    if not path.is_file():
        raise ScenarioError(f"{path}: not a regular file")
    with open(path, "rb") as f:
        raw = f.read(MAX_FILE_BYTES + 1)
    if len(raw) > MAX_FILE_BYTES:
        raise ScenarioError(f"{path}: larger than {MAX_FILE_BYTES // 2**20} MiB: not a scenario file")
    return raw.decode("utf-8")


class _ScenarioReader:
    """Reads one parsed TOML file into a ``Scene``; every check fails with a ``ScenarioError``."""

    def __init__(self, path: Path, data: dict, loaded: dict | None = None, where: str | None = None,
                 own_obstacles: tuple | None = None):
        self.path, self.data = path, data
        self.own_obstacles = own_obstacles  # a tuple to use if the obstacles read are its very objects
        self.label = str(path) if where is None else f"{path} ({where})"  # where a message says it is
        # obstacles[i] -> (its obstacles, its maps) as read before (``ScenarioFile``: the same file's
        # obstacles for other endpoints, read once); None: read every obstacle
        self.loaded = loaded
        self.unit_name, self.unit = "m", 1.0  # until length_unit is read
        self.maps = []  # the occupancy grids of the occupancy_grid obstacles, for Scene.maps
        self.angle_unit = None  # until angle_unit is read: None, the rule of files without it
        self.legacy_angle_warned = False
        self.pending = []  # warnings, given when the file has been read without error

    def fail(self, key: str, msg: str, value) -> None:
        raise ScenarioError(f"{self.label}: {key}: {msg} (got {plain(value)})")

    def checked(self, check, *args, **kwargs):
        """A ``validation`` check whose ``ValueError`` becomes this file's ``ScenarioError``."""
        try:
            return check(*args, **kwargs)
        except ValueError as exc:
            raise ScenarioError(f"{self.label}: {exc}") from None

    def warn(self, key: str, msg: str) -> None:
        """A ``ScenarioWarning`` located at the scenario file (one line: no source line is shown),
        given once the whole file is read (``flush_warnings``): a file refused says one line only."""
        self.pending.append(f"{key}: {msg}")

    def flush_warnings(self) -> None:
        for text in self.pending:
            warnings.warn_explicit(text, ScenarioWarning, self.label, 0)
        self.pending = []

    def get(self, table: dict, key: str, where: str, default=None, required=True):
        if key not in table:
            if required:
                raise ScenarioError(f"{self.label}: {where}{key}: missing required key")
            return default
        return table[key]

    def number(self, value, key: str, positive=False, nonneg=False) -> float:
        """A finite number, within the physical range of its key (``KEY_QUANTITY``) if it has one."""
        quantity, is_length = KEY_QUANTITY.get(re.sub(r"\[\d+\]", "", key), (None, False))
        if quantity is None:
            low = 0.0 if (positive or nonneg) else None
            return self.checked(require_number, key, value, low, None, low_open=positive)
        low, high, unit = RANGES[quantity]
        if is_length:  # the range in the file's length unit
            low, high, unit = low / self.unit, high / self.unit, unit.replace("m", self.unit_name, 1)
        return self.checked(require_number, key, value, low, high, unit)

    def angle(self, value, key: str) -> float:
        """An angle key (``ANGLE_KEYS``) in the file's unit, checked within one turn either way; rad.

        The unit is ``angle_unit``; a file without it keeps the rule of the files written before the
        key: headings in rad, a rectangle's ``angle`` in deg.
        """
        unit = self.angle_unit or ANGLE_KEYS[re.sub(r"\[\d+\]", "", key)]
        turn = 360.0 if unit == "deg" else 2.0 * np.pi
        x = self.checked(require_number, key, value)
        if abs(x) > turn:
            hint = "" if unit == "deg" else "; for degrees write angle_unit = \"deg\" at the top of the file"
            self.fail(key, f"expected an angle in [-{turn:.6g}, {turn:.6g}] {unit} (one turn either way{hint})",
                      value)
        return float(np.radians(x)) if unit == "deg" else x

    def vector(self, value, key: str, n=2) -> np.ndarray:
        if not isinstance(value, list) or len(value) != n:
            self.fail(key, f"expected a list of {n} numbers", value)
        return np.array([self.number(v, f"{key}[{i}]") for i, v in enumerate(value)])

    def table(self, key: str, required=True) -> dict:
        value = self.data.get(key, None)
        if value is None:
            if required:
                raise ScenarioError(f"{self.label}: {key}: missing required table")
            return {}
        if not isinstance(value, dict):
            self.fail(key, "expected a table", value)
        return value

    KNOWN = {"": {"name", "description", "length_unit", "angle_unit", "start", "goal", "goal_velocity", "robot", "limits",
                  "workspace", "workspace_edge", "path", "timing", "obstacles", "start_heading",
                  "goal_heading", "start_departure", "goal_approach"},
             "robot.": {"preset", "mass", "wheel_radius", "half_track", "inertia", "tau_max", "radius",
                        "wheel_speed_max", "motor_no_load_speed", "footprint"},
             "workspace.": {"x", "y"}, "limits.": {"v_max", "a_max", "j_max", "omega_max"}, "timing.": {"segment_duration"},
             "path.": {"segments", "weights", "between_samples", "sampling"}}
    #: The keys of every obstacle table, whatever its kind (a map refuses a velocity or a track).
    COMMON_OBSTACLE_KEYS = {"name", "kind", "velocity", "track", "track_topic"}
    OBSTACLE_KEYS = {"rectangle": {"center", "size", "angle"}, "circle": {"center", "radius"},
                     "polygon": {"vertices", "holes"}, "mesh": {"file", "scale", "offset", "z_max"},
                     "occupancy_grid": {"file", "unknown"}}

    def check_keys(self, table: dict, where: str, known: set) -> None:
        """A misspelt key would otherwise be ignored silently: reject unknown keys."""
        for key in table:
            if key not in known:
                self.fail(f"{where}{key}", f"unknown key (expected one of {', '.join(sorted(known))})", table[key])

    def scene(self) -> Scene:
        d = self.data
        self.check_keys(d, "", self.KNOWN[""])
        for prefix in ("workspace.", "limits.", "timing.", "path."):
            if isinstance(d.get(prefix[:-1]), dict):
                self.check_keys(d[prefix[:-1]], prefix, self.KNOWN[prefix])
        name = self.checked(require_string, "name",
                            self.get(d, "name", "", default=self.path.stem, required=False))
        description = self.checked(require_string, "description", d.get("description", ""),
                                   allow_empty=True)
        unit_name = self.checked(require_string, "length_unit",
                                 self.get(d, "length_unit", "", default="m", required=False), sorted(UNITS))
        unit = UNITS[unit_name]
        self.unit_name, self.unit = unit_name, unit

        angle_unit = d.get("angle_unit", None)
        if angle_unit is not None:
            self.angle_unit = self.checked(require_string, "angle_unit", angle_unit, ANGLE_UNITS)
        robot, limits, preset = self.robot_and_limits()
        ws = self.table("workspace")
        xs = self.vector(self.get(ws, "x", "workspace."), "workspace.x") * unit
        ys = self.vector(self.get(ws, "y", "workspace."), "workspace.y") * unit
        lo, hi, _ = RANGES["extent"]
        for key, (a, b) in (("workspace.x", xs), ("workspace.y", ys)):
            if not lo <= b - a <= hi:
                self.fail(key, f"expected [min, max] with {lo / unit:g} <= max - min <= {hi / unit:g} {unit_name}",
                          ws[key.split(".")[1]])
        workspace = (xs[0], xs[1], ys[0], ys[1])
        edge = self.get(d, "workspace_edge", "", "wall", False)
        if not isinstance(edge, str) or edge not in WORKSPACE_EDGES:
            self.fail("workspace_edge", f"expected {' or '.join(map(repr, WORKSPACE_EDGES))}", edge)

        start = self.vector(self.get(d, "start", ""), "start") * unit
        goal = self.vector(self.get(d, "goal", ""), "goal") * unit
        goal_velocity = self.vector(self.get(d, "goal_velocity", "", [0.0, 0.0], False), "goal_velocity") * unit
        headings = {}
        for key in ("start_heading", "goal_heading"):  # rad, the robot's heading when it leaves / arrives
            value = self.get(d, key, "", None, False)
            headings[key] = None if value is None else self.angle(value, key)
        docking = {}
        for key, heading in DOCKING_KEYS.items():  # m, the straight stretches at the ends
            value = self.get(d, key, "", None, False)
            if value is not None:
                if headings[heading] is None:
                    self.fail(key, f"needs {heading} (the direction of the straight stretch)", value)
                docking[key] = self.number(value, key) * unit
        if "goal_approach" in docking and np.any(goal_velocity != 0.0):
            self.fail("goal_approach", "needs a goal at rest (goal_velocity = [0, 0])", d["goal_approach"])
        least = docking_min_segments(len(docking), sum(v is not None for v in headings.values()))

        path = self.table("path", required=False)
        segments = self.get(path, "segments", "path.", "auto", False)
        auto = isinstance(segments, str) and segments == "auto"
        if auto:
            segments = 4  # until the routes are known (below)
            if "weights" in path:
                self.fail("path.weights", "give path.segments as a number with explicit weights", path["weights"])
        else:
            segments = self.checked(require_int, "path.segments", segments, 1, MAX_SEGMENTS)
            if segments < least:
                self.fail("path.segments", f"a straight stretch at {' and '.join(docking)} needs at least {least} "
                                           "segments (its end span on the heading ray, a free point beside it)",
                          segments)
        sampling = self.get(path, "sampling", "path.", "routes", False)
        if not isinstance(sampling, str) or sampling not in ("routes", "corridor", "uniform"):
            self.fail("path.sampling", "expected 'routes', 'corridor' or 'uniform'", sampling)
        weights = self.get(path, "weights", "path.", None, False)
        if weights is None:
            weights = repeat_segment_weights(segments)
        else:
            if not isinstance(weights, list) or len(weights) != segments + 3:
                self.fail("path.weights", f"expected a list of {segments + 3} weights (segments + 3)", weights)
            weights = tuple(self.number(w, f"path.weights[{i}]", positive=True) for i, w in enumerate(weights))

        between = self.get(path, "between_samples", "path.", "adaptive", False)
        if between not in ("adaptive", "margin"):
            self.fail("path.between_samples", "expected 'adaptive' or 'margin'", between)

        timing = self.table("timing", required=False)
        db = None  # derived from the scene below when the file gives none
        if "segment_duration" in timing:
            db = self.vector(timing["segment_duration"], "timing.segment_duration")
            if db[1] <= db[0]:
                self.fail("timing.segment_duration", "expected [min, max] with 0 < min < max (s)",
                          timing["segment_duration"])

        raw = d.get("obstacles", [])
        if not isinstance(raw, list):
            self.fail("obstacles", "expected an array of tables [[obstacles]]", raw)
        obstacles = []
        for i, ob in enumerate(raw):
            obstacles.extend(self.obstacle_once(ob, i, unit))
        repeated = [n for n, k in Counter(o.name for o in obstacles).items() if k > 1]  # linear in obstacles
        if repeated:
            self.fail("obstacles", "obstacle names must be unique", repeated[0])

        tracked = [ob.name for ob in obstacles if getattr(ob, "track", None) is not None]
        if robot.footprint is not None and tracked:
            self.fail("robot.footprint", FOOTPRINT_WITH_TRACK.format(name=tracked[0]), d["robot"].get("footprint"))
        own = self.own_obstacles
        if own is not None and len(own) == len(obstacles) and all(a is b for a, b in zip(obstacles, own)):
            obstacles = own  # the same objects: the same tuple (``ScenarioFile.with_endpoints``)
        scene = Scene(name=name, robot=robot, limits=limits, workspace=workspace, start=start, goal=goal,
                      goal_velocity=goal_velocity, obstacles=tuple(obstacles), segments=segments,
                      weights=tuple(weights), duration_bounds=(1.0, 2.0) if db is None else (db[0], db[1]),
                      description=description, source=str(self.path), robot_preset=preset,
                      between_samples=between, sampling=sampling, maps=tuple(self.maps), workspace_edge=edge,
                      **headings, **docking)
        self.check_endpoints(scene, unit)
        self.check_docking(scene, unit)
        if auto:
            from wmr_pymoo.world.routes import auto_segments
            # a straight stretch takes the end span: one span more for each
            S = min(max(auto_segments(scene) + len(docking), least), MAX_SEGMENTS)
            scene = replace(scene, segments=S, weights=repeat_segment_weights(S), segments_auto=True)
        if db is None:  # the bounds follow from the scene, its segments known (docs/scenes.md)
            scene = replace(scene, duration_bounds=derived_duration_bounds(scene), duration_bounds_derived=True)
        for key, value in headings.items():
            if value is not None and scene.heading_ray(key[:-len("_heading")])[1] <= 0.01 * robot.radius:
                self.fail(key, "the heading ray leaves the workspace at once (no room to leave or arrive "
                               "with this heading)", value)
        self.flush_warnings()
        return scene

    def robot_and_limits(self) -> tuple[RobotParams, Limits, str | None]:
        """``[robot]`` (a preset, default the paper's robot, with any key overridden) and ``[limits]``
        (each key given, else the preset's), and the preset's name."""
        d = self.data
        if "robot" not in d:
            self.warn("robot", f"no [robot] table: planning for the paper's robot (preset '{DEFAULT_PRESET}'); "
                               f"name yours with [robot] preset = \"...\" ('wmr-plan robots' lists them)")
        rob = self.table("robot", required=False)
        self.check_keys(rob, "robot.", self.KNOWN["robot."])
        preset = self.checked(get_preset, rob.get("preset", DEFAULT_PRESET))
        given = {k: self.number(v, f"robot.{k}", positive=True) for k, v in rob.items()
                 if k not in ("preset", "footprint")}
        if "footprint" in rob:
            given["footprint"] = self.footprint(rob["footprint"], preset)
            if "radius" not in given:  # the disc that bounds it in every heading (broadphase, heuristics)
                given["radius"] = footprint_radius(given["footprint"])
        robot = self.checked(replace, preset.robot, **given)
        lim = self.table("limits", required=any(k not in preset.limits for k in ("v_max", "a_max", "j_max")))
        values = {}
        if "omega_max" in lim or "omega_max" in preset.limits:  # optional: absent, no turn-rate limit
            values["omega_max"] = (self.number(lim["omega_max"], "limits.omega_max", positive=True)
                                   if "omega_max" in lim else preset.limits["omega_max"])
        for k in ("v_max", "a_max", "j_max"):
            if k not in lim and k not in preset.limits:
                raise ScenarioError(f"{self.label}: limits.{k}: missing required key (robot preset "
                                    f"'{preset.name}' gives none)")
            values[k] = self.number(lim[k], f"limits.{k}", positive=True) if k in lim else preset.limits[k]
        return robot, Limits(**values), preset.name

    def obstacle_once(self, ob, i: int, unit: float) -> list:
        """``obstacle``, or what it gave for this file's obstacle i before (``self.loaded``)."""
        if self.loaded is None:
            return self.obstacle(ob, i, unit)
        if i not in self.loaded:
            n_maps = len(self.maps)
            self.loaded[i] = (tuple(self.obstacle(ob, i, unit)), tuple(self.maps[n_maps:]))
        else:
            self.maps.extend(self.loaded[i][1])
        return list(self.loaded[i][0])

    def footprint(self, raw, preset) -> tuple:
        """``[robot] footprint``: a convex polygon in the robot's frame (x forward) in the file's length
        unit, or "preset" for the preset's own; its vertices in m, counter-clockwise
        (``model.footprint.check_footprint``: one line per mistake)."""
        key = "robot.footprint"
        if raw == "preset":
            if preset.footprint is None:
                self.fail(key, f"robot preset '{preset.name}' gives no footprint", raw)
            V = preset.footprint
        else:
            if not isinstance(raw, list) or not all(isinstance(p, list) and len(p) == 2 for p in raw):
                self.fail(key, "expected a list of [x, y] points (the robot's frame, x forward, in the "
                               "file's length unit) or \"preset\"", raw)
            V = [[self.checked(require_number, f"{key}[{i}][{j}]", c) * self.unit for j, c in enumerate(p)]
                 for i, p in enumerate(raw)]
        try:
            V = check_footprint(V)
        except ValueError as exc:
            self.fail(key, str(exc).split(": ", 1)[1].rsplit(" (got ", 1)[0], raw)
        return tuple((float(x), float(y)) for x, y in V)

    def obstacle(self, ob, i: int, unit: float) -> list:
        where = f"obstacles[{i}]."
        if not isinstance(ob, dict):
            self.fail(f"obstacles[{i}]", "expected a table", ob)
        name = self.get(ob, "name", where, f"obstacle {i + 1}", False)
        if not isinstance(name, str) or not name:
            self.fail(where + "name", "expected a non-empty string", name)
        kind = self.get(ob, "kind", where)
        if isinstance(kind, str) and kind in self.OBSTACLE_KEYS:  # any other kind ends in the last line's message
            self.check_keys(ob, where, self.COMMON_OBSTACLE_KEYS | self.OBSTACLE_KEYS[kind])
        velocity = self.vector(self.get(ob, "velocity", where, [0.0, 0.0], False), where + "velocity") * unit
        track = self.track(ob, where, kind, unit)
        if kind == "circle":
            center = self.center(ob, where, track, unit)
            radius = self.number(self.get(ob, "radius", where), where + "radius", positive=True) * unit
            return [CircleObstacle(name, center, radius, velocity, track)]
        if kind == "rectangle":
            center = self.center(ob, where, track, unit)
            size = self.vector(self.get(ob, "size", where), where + "size")
            for j in range(2):
                self.number(size[j], f"{where}size[{j}]", positive=True)
            angle_deg = 0.0
            if "angle" in ob:
                if self.angle_unit is None and not self.legacy_angle_warned:
                    self.legacy_angle_warned = True
                    self.warn(where + "angle", "read in degrees, the rule of files without angle_unit; write "
                                               "angle_unit = \"deg\" (or \"rad\") at the top so that every "
                                               "angle of the file is in one stated unit")
                rad = self.angle(ob["angle"], where + "angle")
                angle_deg = float(ob["angle"]) if (self.angle_unit or "deg") == "deg" else float(np.degrees(rad))
            return [PolygonObstacle(name, rectangle_vertices(center, size * unit, angle_deg), velocity, track)]
        if kind == "polygon":
            raw = self.get(ob, "vertices", where)
            v = self.points(raw, where + "vertices") * unit
            raw_holes = self.get(ob, "holes", where, [], False)
            if not isinstance(raw_holes, list):
                self.fail(where + "holes", "expected a list of rings, each a list of [x, y] points", raw_holes)
            holes = [self.points(h, f"{where}holes[{j}]") * unit for j, h in enumerate(raw_holes)]
            return [self.polygon(name, v, holes, velocity, where + "vertices", raw, track)]
        if kind == "mesh":
            from wmr_pymoo.world.meshes import mesh_footprints  # trimesh is imported there only
            mesh_path = self.file_of(ob, where)
            scale = self.number(self.get(ob, "scale", where, 1.0, False), where + "scale", positive=True)
            offset = self.vector(self.get(ob, "offset", where, [0.0, 0.0], False), where + "offset") * unit
            z_max = self.get(ob, "z_max", where, None, False)
            z_max = None if z_max is None else self.number(z_max, where + "z_max")
            try:
                footprints = mesh_footprints(mesh_path, scale, z_max)
            except ValueError as exc:
                self.fail(where + "file", str(exc), ob["file"])
            out = []
            for k, (shell, holes) in enumerate(footprints):
                label = name if len(footprints) == 1 else f"{name}[{k + 1}]"
                out.append(self.polygon(label, shell * unit + offset, [h * unit + offset for h in holes], velocity,
                                        where + "file", ob["file"], track))
            return out
        if kind == "occupancy_grid":
            from wmr_pymoo.world.maps import MapError, load_occupancy_grid, map_obstacles
            map_path = self.file_of(ob, where)
            unknown = self.get(ob, "unknown", where, "occupied", False)
            if unknown not in ("occupied", "free"):
                self.fail(where + "unknown", "expected 'occupied' or 'free'", unknown)
            if np.any(velocity):
                self.fail(where + "velocity", "a map does not move", ob["velocity"])
            if track is not None:
                self.fail(where + "track", "a map does not move", ob["track"])
            try:
                grid = load_occupancy_grid(map_path, unknown_occupied=unknown == "occupied")
            except MapError as exc:
                raise ScenarioError(f"{self.label}: {where}file: {exc}") from None
            out = map_obstacles(grid, name)
            self.maps.append(replace(grid, name=name))
            if not out:
                self.warn(where + "file", f"map {map_path} has no occupied cell")
            return out
        self.fail(where + "kind", "expected 'rectangle', 'polygon', 'circle', 'mesh' or 'occupancy_grid'", kind)

    def points(self, raw, key: str) -> np.ndarray:
        if not isinstance(raw, list) or len(raw) < 3:
            self.fail(key, "expected a list of at least 3 [x, y] points", raw)
        return np.array([self.vector(p, f"{key}[{j}]") for j, p in enumerate(raw)])

    def file_of(self, ob: dict, where: str, key: str = "file") -> Path:
        file = self.get(ob, key, where)
        if not isinstance(file, str) or not file:
            self.fail(where + key, "expected a path string", file)
        return (self.path.parent / file) if not Path(file).is_absolute() else Path(file)

    def track(self, ob: dict, where: str, kind, unit: float):
        """The obstacle's ``track`` (``tracks.ObstacleTrack``, SI), or None without the key: a CSV file
        (t, x, y[, heading] in s, the file's length and angle units), or with ``track_topic`` a ROS 2
        bag's ``PoseStamped`` topic (``bags.py``, m and rad).  Refused with ``velocity``.  A polygon
        whose heading changes turns with it about the track's point at t = 0 (docs/scenes.md)."""
        if "track" not in ob:
            if "track_topic" in ob:
                self.fail(where + "track_topic", "needs track (the bag that holds the topic)", ob["track_topic"])
            return None
        if "velocity" in ob:
            self.fail(where + "track", "give either velocity or track, not both", ob["track"])
        path = self.file_of(ob, where, "track")
        topic = ob.get("track_topic")
        try:
            if topic is not None:
                if not isinstance(topic, str) or not topic.startswith("/"):
                    self.fail(where + "track_topic", "expected a topic name such as \"/people/0/pose\"", topic)
                from wmr_pymoo.world.bags import read_bag_track  # rosbags is imported there only
                track = read_bag_track(path, topic)
            elif path.suffix.lower() != ".csv":
                self.fail(where + "track", "expected a .csv file (t, x, y[, heading]), or a ROS 2 bag with track_topic",
                          ob["track"])
            else:
                track = read_csv_track(path, unit, self.unit_name, self.angle_unit or "rad")
        except (TrackError, ImportError) as exc:
            raise ScenarioError(f"{self.path}: {where}track: {exc}") from None
        return track

    def center(self, ob: dict, where: str, track, unit: float) -> np.ndarray:
        """A circle's or rectangle's ``center``, m: required without a track; with one, the track's
        position at t = 0 unless given, and refused if it is given elsewhere (by more than 1e-9 m)."""
        if track is None or "center" in ob:
            center = self.vector(self.get(ob, "center", where), where + "center") * unit
        else:
            return track.origin.copy()
        if track is not None and float(np.max(np.abs(center - track.origin))) > 1e-9:
            o = track.origin / unit
            self.fail(where + "center", f"contradicts the track, which is at [{o[0]:.17g}, {o[1]:.17g}] "
                                        f"{self.unit_name} at t = 0: omit center (the track places the obstacle) "
                                        "or make them agree", ob["center"])
        return center

    def polygon(self, name, v, holes, velocity, key, raw, track=None):
        """A ``PolygonObstacle`` if convex without holes, else a ``RegionObstacle`` (exact parts)."""
        try:
            return polygon_obstacle(name, v, tuple(holes), velocity, track)
        except PolygonError as exc:
            self.fail(key, f"obstacle '{name}': {exc}", raw)

    def check_docking(self, scene: Scene, unit: float) -> None:
        """The straight stretches (``start_departure``, ``goal_approach``): no longer than the distance
        between start and goal, inside the workspace, and clear of every static obstacle (the
        footprint along the stretch, at points ``DOCKING_CHECK_STEP`` radii apart)."""
        R = scene.robot.radius
        for key in DOCKING_KEYS:
            L = getattr(scene, key)
            if L is None:
                continue
            value = L / unit
            distance = float(np.linalg.norm(scene.goal - scene.start))
            if L > distance:
                self.fail(key, f"longer than the distance from start to goal ({distance / unit:.6g} {self.unit_name})",
                          value)
            which = "start" if key == "start_departure" else "goal"
            e, room = scene.heading_ray(which)
            if L > room:
                self.fail(key, f"the straight stretch along {which}_heading leaves the workspace after "
                               f"{room / unit:.6g} {self.unit_name}", value)
            end = scene.start if which == "start" else scene.goal
            pts = end + np.linspace(0.0, L, int(np.ceil(L / (DOCKING_CHECK_STEP * R))) + 1)[:, None] * e
            for ob in scene.obstacles:
                if not ob.moving and float(np.min(ob.signed_distance(pts))) < R:
                    self.fail(key, f"the straight stretch along {which}_heading meets obstacle '{ob.name}' "
                                   f"(robot footprint radius {R} m)", value)

    def check_endpoints(self, scene: Scene, unit: float) -> None:
        x0, x1, y0, y1 = scene.workspace
        R = scene.robot.radius
        for key, p in (("start", scene.start), ("goal", scene.goal)):
            if not (x0 <= p[0] <= x1 and y0 <= p[1] <= y1):
                self.fail(key, "lies outside the workspace", (p / unit).tolist())
            room = min(p[0] - x0, x1 - p[0], p[1] - y0, y1 - p[1])
            if scene.walls and room < R:
                self.fail(key, f"the robot footprint (radius {R} m) crosses the workspace's edge, a wall "
                               f"(workspace_edge = 'wall', the default): {room:.6g} m to the edge; move the {key}, "
                               f"widen [workspace] or set workspace_edge = 'open'", (p / unit).tolist())
        if not np.any(scene.goal_velocity) and np.hypot(*(scene.goal - scene.start)) < MIN_TRAVEL:
            self.fail("goal", f"is within {MIN_TRAVEL:g} m of the start: nothing to plan", (scene.goal / unit).tolist())
        for ob in scene.obstacles:
            if not ob.moving and _box_gap(ob, scene.workspace) > R:
                self.warn("obstacles", f"obstacle '{ob.name}' lies wholly outside the workspace (farther than "
                                       f"the footprint radius {R} m from it): it can never be met")
        static_goal = not np.any(scene.goal_velocity)
        centers, rho = _bounding_discs(scene.obstacles)
        near = np.linalg.norm(centers - scene.start, axis=1) - rho < R
        if static_goal:
            near |= np.linalg.norm(centers - scene.goal, axis=1) - rho < R
        for k in np.flatnonzero(near):  # the exact distance only where the bounding disc is near
            ob = scene.obstacles[k]
            d = float(ob.signed_distance(scene.start[None])[0])
            if d < R:
                self.fail("start", f"robot footprint (radius {R} m) overlaps obstacle '{ob.name}' at t = 0",
                          (scene.start / unit).tolist())
            if not ob.moving and static_goal:
                if float(ob.signed_distance(scene.goal[None])[0]) < R:
                    self.fail("goal", f"robot footprint (radius {R} m) overlaps obstacle '{ob.name}'",
                              (scene.goal / unit).tolist())


def _bounding_discs(obstacles) -> tuple[np.ndarray, np.ndarray]:
    """Centre (n, 2) and radius (n,) of a disc around each obstacle, m, in a few array operations."""
    n = len(obstacles)
    centers, rho = np.zeros((n, 2)), np.zeros(n)
    circles = [k for k, ob in enumerate(obstacles) if ob.kind == "circle"]
    polygons = [k for k, ob in enumerate(obstacles) if ob.kind != "circle"]
    if circles:
        centers[circles] = [obstacles[k].center for k in circles]
        rho[circles] = [obstacles[k].radius for k in circles]
    if polygons:
        verts = [obstacles[k].vertices for k in polygons]
        starts = np.cumsum([0] + [len(v) for v in verts[:-1]])
        V = np.concatenate(verts)
        lo, hi = np.minimum.reduceat(V, starts, axis=0), np.maximum.reduceat(V, starts, axis=0)
        centers[polygons] = 0.5 * (lo + hi)
        rho[polygons] = 0.5 * np.linalg.norm(hi - lo, axis=1)
    return centers, rho


def _box_gap(ob, workspace) -> float:
    """Distance (m) between a fixed obstacle's bounding box and the workspace box; 0 if they meet."""
    x0, x1, y0, y1 = workspace
    if isinstance(ob, CircleObstacle):
        lo, hi = ob.center - ob.radius, ob.center + ob.radius
    else:
        lo, hi = ob.vertices.min(axis=0), ob.vertices.max(axis=0)
    gx = max(lo[0] - x1, x0 - hi[0], 0.0)
    gy = max(lo[1] - y1, y0 - hi[1], 0.0)
    return float(np.hypot(gx, gy))


def scene_from_json(data: dict, source: str = "scene.json", margin: float = 0.0) -> Scene:
    """Rebuild a Scene from the ``scene.json`` schema written by ``wmr-plan run``.

    ``scene.json``'s ``workspace`` (written since the viewer draws it) is taken as given; without one
    (an older file) the workspace is the bounding box of start, goal and obstacles at t = 0, widened
    by ``margin`` (m) and the footprint radius.  Its ``workspace_edge`` is read back; a file without
    one (written before walls existed, when only the path's centre was kept inside the box) reads
    back as ``"open"``.  The duration bounds are read back when the file
    records them (``timing``), else a placeholder.
    Raises ``ScenarioError`` naming the key on malformed input.
    """
    def need(d, key, where=""):
        if not isinstance(d, dict) or key not in d:
            raise ScenarioError(f"{source}: {where}{key}: missing required key")
        return d[key]

    try:
        optional = lambda d, key: None if d.get(key) is None else float(d[key])  # absent: no such limit
        rob = need(data, "robot")
        footprint = rob.get("footprint")
        robot = RobotParams(**{k: float(need(rob, k, "robot."))
                               for k in ("mass", "wheel_radius", "half_track", "inertia", "tau_max", "radius")},
                            wheel_speed_max=optional(rob, "wheel_speed_max"),
                            motor_no_load_speed=optional(rob, "motor_no_load_speed"),
                            footprint=None if footprint is None else tuple((float(x), float(y)) for x, y in footprint))
        lim = need(data, "limits")
        limits = Limits(*(float(need(lim, k, "limits.")) for k in ("v_max", "a_max", "j_max")),
                        omega_max=optional(lim, "omega_max"))
        start = np.asarray(need(data, "start"), dtype=float).reshape(2)
        goal = np.asarray(need(data, "goal"), dtype=float).reshape(2)
        goal_velocity = np.asarray(data.get("goal_velocity", [0.0, 0.0]), dtype=float).reshape(2)
        extra = {k: None if data.get(k) is None else float(data[k])
                 for k in ("start_heading", "goal_heading", "start_departure", "goal_approach")}
        path = data.get("path") or {}
        if "segments" in path:  # scene.json of this version: the path's layout and its check
            extra.update(segments=int(path["segments"]), weights=tuple(float(w) for w in path["weights"]),
                         segments_auto=bool(path.get("segments_auto", False)),
                         sampling=str(path.get("sampling", "corridor")))
        extra["between_samples"] = str(path.get("between_samples", "margin"))
        extra["workspace_edge"] = data.get("workspace_edge", "open")  # the Scene refuses any other value
        if data.get("maps"):
            from wmr_pymoo.world.maps import OccupancyGrid
            extra["maps"] = tuple(OccupancyGrid.from_json(m) for m in data["maps"])
        preset = data["robot"].get("preset")
        extra["robot_preset"] = None if preset is None else str(preset)
        timing = data.get("timing") or {}
        if "segment_duration" in timing:  # scene.json of this version: the search's duration bounds
            extra["duration_bounds"] = tuple(float(h) for h in timing["segment_duration"])
            extra["duration_bounds_derived"] = bool(timing.get("derived", False))
        obstacles = []
        for i, ob in enumerate(need(data, "obstacles")):
            kind = need(ob, "kind", f"obstacles[{i}].")
            vel = np.asarray(ob.get("velocity", [0.0, 0.0]), dtype=float).reshape(2)
            track = None
            if ob.get("track") is not None:  # the samples, as the run recorded them
                try:
                    track = ObstacleTrack.from_json(ob["track"], f"{source}: obstacles[{i}].track")
                except (KeyError, TypeError, ValueError) as exc:
                    raise ScenarioError(f"{source}: obstacles[{i}].track: malformed track: {exc}") from None
            if kind == "circle":
                obstacles.append(CircleObstacle(str(ob.get("name", f"obstacle {i + 1}")),
                                                np.asarray(need(ob, "center", f"obstacles[{i}]."), float).reshape(2),
                                                float(need(ob, "radius", f"obstacles[{i}].")), vel, track))
            elif "holes" in ob or "parts" in ob:  # a non-convex or holed polygon (RegionObstacle)
                shell = np.asarray(need(ob, "vertices", f"obstacles[{i}]."), float).reshape(-1, 2)
                holes = tuple(np.asarray(h, float).reshape(-1, 2) for h in ob.get("holes", []))
                name = str(ob.get("name", f"obstacle {i + 1}"))
                if "parts" in ob:  # as recorded: the same pieces as the run that wrote the file
                    parts = tuple(np.asarray(p, float).reshape(-1, 2) for p in ob["parts"])
                    obstacles.append(RegionObstacle(name, shell, holes, parts, vel, track))
                else:
                    obstacles.append(polygon_obstacle(name, shell, holes, vel, track))
            else:
                obstacles.append(PolygonObstacle(str(ob.get("name", f"obstacle {i + 1}")),
                                                 np.asarray(need(ob, "vertices", f"obstacles[{i}]."), float).reshape(-1, 2),
                                                 vel, track))
    except (TypeError, ValueError) as exc:
        if isinstance(exc, ScenarioError):
            raise
        raise ScenarioError(f"{source}: malformed scene: {exc}") from None
    pts = [start, goal] + [o.vertices if o.kind == "polygon" else np.array([o.center - o.radius, o.center + o.radius])
                           for o in obstacles]
    pts = np.vstack([np.atleast_2d(p) for p in pts])
    pad = margin + robot.radius
    lo, hi = pts.min(axis=0) - pad, pts.max(axis=0) + pad
    workspace = data.get("workspace", (lo[0], hi[0], lo[1], hi[1]))
    try:
        return Scene(name=str(data.get("name", "scene")), robot=robot, limits=limits,
                     workspace=workspace, start=start, goal=goal, goal_velocity=goal_velocity,
                     obstacles=tuple(obstacles), source=source, **extra)
    except ValueError as exc:  # the Scene's range checks
        raise ScenarioError(f"{source}: {exc}") from None
