"""One site, many plans: a scenario file's map, robot, limits and obstacles loaded once, planned for
many (start, goal) pairs (issue 32 item 3).

* :class:`MapPlanner` -- ``MapPlanner("site.toml").plan(start, goal)`` plans one pair with
  ``planner.plan``'s options; ``plan_many(queries, out=..., workers=...)`` plans a list of them in
  this process, on a new local Dask cluster or on a running scheduler (the experiments' executor,
  ``wmr_pymoo.experiments.executor.run_tasks``), each written to its own run folder.
* :class:`Query` and :func:`read_queries` -- the pairs, from a CSV file (``wmr-plan queries``):
  columns ``start_x, start_y, goal_x, goal_y`` (the scenario file's length unit), optionally
  ``name``, ``start_heading`` and ``goal_heading`` (its angle unit; an empty cell: no heading).

Every query's scene is checked as the file's own scene is (``ScenarioFile.with_endpoints``), all of
them before the first plan starts: a bad row is one line naming the file, the row and the key.  What
a query reuses: the file read and parsed once, and its obstacles (occupancy grids, meshes, polygons
with their convex parts) loaded once; what it makes again: its segments and duration bounds (where
the file leaves them to the scene, as they follow from the endpoints), its problem and its search.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass
import math
from pathlib import Path
import time

from wmr_pymoo.output.rundir import safe_name
from wmr_pymoo.world.scenario import ScenarioError, ScenarioFile

__all__ = ["MapPlanner", "Query", "QueryError", "read_queries", "QUERY_COLUMNS"]

#: Columns of a queries CSV: required, then optional.
QUERY_COLUMNS = (("start_x", "start_y", "goal_x", "goal_y"), ("name", "start_heading", "goal_heading"))

#: Most rows a queries file may hold (each is a whole plan).
MAX_QUERIES = 100_000


class QueryError(ValueError):
    """A queries file or a query that cannot be planned; the message is one line naming where."""


@dataclass(frozen=True)
class Query:
    """One (start, goal) pair, in the scenario file's units (its length unit; its angle unit for the
    headings, None: no heading), and a name (its run folder's, unique in a batch)."""

    name: str
    start: tuple
    goal: tuple
    start_heading: float | None = None
    goal_heading: float | None = None


def read_queries(path) -> list[Query]:
    """The queries of a CSV file (``QUERY_COLUMNS``); ``QueryError`` names the file, row and column
    of the first bad cell.  Rows are numbered as a spreadsheet shows them (the header is row 1)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise QueryError(f"{path}: cannot read the queries file: {exc}") from None
    rows = list(csv.reader(text.splitlines()))
    if not rows or not any(cell.strip() for cell in rows[0]):
        raise QueryError(f"{path}: no header row (expected columns {', '.join(QUERY_COLUMNS[0])})")
    header = [c.strip() for c in rows[0]]
    required, optional = QUERY_COLUMNS
    for c in header:
        if c not in required + optional:
            raise QueryError(f"{path}: row 1: unknown column {c!r} (expected {', '.join(required + optional)})")
    if len(set(header)) != len(header):
        raise QueryError(f"{path}: row 1: a column is named twice ({', '.join(header)})")
    missing = [c for c in required if c not in header]
    if missing:
        raise QueryError(f"{path}: row 1: missing column {missing[0]!r} (required: {', '.join(required)})")
    body = [(i + 1, r) for i, r in enumerate(rows) if i > 0 and any(cell.strip() for cell in r)]
    if not body:
        raise QueryError(f"{path}: no queries (a header and no rows)")
    if len(body) > MAX_QUERIES:
        raise QueryError(f"{path}: {len(body)} queries; at most {MAX_QUERIES} in one file")
    queries, names = [], {}
    for row, cells in body:
        if len(cells) != len(header):
            raise QueryError(f"{path}: row {row}: {len(cells)} cells, the header has {len(header)}")
        cell = {c: v.strip() for c, v in zip(header, cells)}

        def number(col, optional=False):
            text = cell.get(col, "")
            if text == "" and optional:
                return None
            try:
                x = float(text)
            except ValueError:
                raise QueryError(f"{path}: row {row}, column {col}: expected a number (got {text!r})") from None
            if not math.isfinite(x):
                raise QueryError(f"{path}: row {row}, column {col}: expected a finite number (got {text!r})")
            return x

        name = cell.get("name", "") or f"q{len(queries) + 1:03d}"
        folder = safe_name(name, fallback=f"q{len(queries) + 1:03d}")
        if folder in names:
            raise QueryError(f"{path}: row {row}, column name: {name!r} names the same run folder as row "
                             f"{names[folder]} ({folder!r}); names must be unique")
        names[folder] = row
        queries.append(Query(folder, (number("start_x"), number("start_y")), (number("goal_x"), number("goal_y")),
                             number("start_heading", True), number("goal_heading", True)))
    return queries


def query_row(query: Query) -> dict:
    """The query's own entries of its row in the batch's table: name, endpoints and headings."""
    return {"name": query.name, "start": list(query.start), "goal": list(query.goal),
            "start_heading": query.start_heading, "goal_heading": query.goal_heading}


def _plan_query(query: Query, planner: "MapPlanner", out, options: dict, figures: bool = True) -> dict:
    """One query planned (and written to ``out / query.name`` when ``out`` is given): its row of the
    batch's table (plain data, so that it travels back from a Dask worker)."""
    from wmr_pymoo.planner import write_outputs

    t0 = time.perf_counter()
    result = planner.plan_query(query, **options)
    wall = time.perf_counter() - t0
    if out is not None:
        write_outputs(result, Path(out) / query.name, figures=figures)
    s = result.summary
    F = result.F
    return {**query_row(query), "feasible": bool(result.feasible), "n_front": int(len(F)) if result.feasible else 0,
            "min_T": float(F[:, 0].min()) if result.feasible else None,
            "best_T": float(s["best"]["T"]), "best_effort": float(s["best"]["effort"]),
            "verified": bool(s["verification"]["feasible"]), "plan_s": wall,
            "search_s": float(s["exec_time"]),
            "refine_s": float(s["stages"]["refine"]["time"]) if "refine" in s["stages"] else 0.0}


class MapPlanner:
    """A scenario file loaded once -- its map, robot, limits and obstacles -- planned for many
    (start, goal) pairs.

    Parameters
    ----------
    scenario : str or path
        A scenario file (or a shipped name); its own start and goal are one query among others.

    ``scene`` is the file's own scene; ``scene_for(query)`` the scene of a query (``ScenarioError``
    if it cannot be planned); ``plan(start, goal, ...)`` plans one pair, ``plan_many`` a list.
    """

    def __init__(self, scenario):
        self.file = ScenarioFile(scenario)
        self.scene = self.file.scene

    def __repr__(self) -> str:
        return f"MapPlanner({str(self.file.path)!r})"

    def scene_for(self, query: Query, where: str | None = None):
        """The scene of ``query``: the file's, with the query's endpoints and headings."""
        return self.file.with_endpoints(query.start, query.goal, query.start_heading, query.goal_heading,
                                        where=where or f"query {query.name!r}")

    def plan_query(self, query: Query, **options):
        """``planner.plan`` of the query's scene with ``options`` (its keywords); a ``PlanResult``."""
        from wmr_pymoo.planner import plan

        return plan(self.scene_for(query), **options)

    def plan(self, start, goal, start_heading=None, goal_heading=None, name: str = "query", **options):
        """Plan from ``start`` to ``goal`` (the file's length unit; headings in its angle unit, None:
        free) with ``planner.plan``'s keyword options; returns its ``PlanResult``."""
        return self.plan_query(Query(name, tuple(start), tuple(goal), start_heading, goal_heading), **options)

    def check(self, queries) -> None:
        """Every query's scene made and checked before any plan: ``QueryError`` with the first bad
        one's line (the file, the query and the key)."""
        for q in queries:
            try:
                self.scene_for(q)
            except ScenarioError as exc:
                raise QueryError(str(exc)) from None

    def plan_many(self, queries, out=None, workers: int | None = 0, scheduler: str | None = None,
                  figures: bool = True, **options):
        """Plan every query; yield ``(query, row, error)`` as each finishes (``row``: the dict of
        ``_plan_query``; ``error``: the exception of a query that failed, the others go on).

        ``out``: a folder; each query's run is written to ``out / query.name`` (``write_outputs``; with
        its figures unless ``figures=False``).
        ``workers``: 0 (default) one after the other in this process; N: a new local Dask cluster of
        N worker processes; None: one per core.  ``scheduler``: a running Dask scheduler's address.
        ``options``: ``planner.plan``'s keywords (``pop_size``, ``n_gen``, ``seed``, ``refine``, ...),
        the same for every query.
        """
        from wmr_pymoo.experiments.executor import limit_threads, run_tasks

        queries = list(queries)
        self.check(queries)
        if workers != 0 or scheduler:
            limit_threads()
        yield from run_tasks(_plan_query, queries, workers=workers, scheduler=scheduler,
                             keys=[f"query-{q.name}" for q in queries], planner=self, out=out, options=options,
                             figures=figures)
