"""``wmr-plan``: plan a scenario, list or draw the shipped ones.

Exit codes: 0 success, 2 bad input or a missing optional extra (one-line message, no traceback), 3 no
feasible solution found, 4 the output folder is busy (``run``: another run writes it, or ``export``
or ``animate`` reads it; ``export``, ``animate``: a run writes it), 130 interrupted (Ctrl-C; ``run``
saves the best front found so far, marked ``"interrupted": true``).

A SCENARIO argument that is a shipped name (``app1``, as ``wmr-plan list`` prints it) is always the
shipped scenario; anything else is a file path (``./app1`` for a local file of that name).
"""
from __future__ import annotations

import argparse
import os
from pathlib import Path
import shutil
import signal
import statistics
import sys

from wmr_pymoo.extras import MissingExtra
from wmr_pymoo.output.rundir import FolderBusy, reading_folder, run_folder, safe_name
from wmr_pymoo.validation import plain

EXIT_BAD_INPUT = 2
EXIT_INFEASIBLE = 3
EXIT_BUSY = 4  # output folder busy
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as a shell reports a process ended by Ctrl-C

SCENARIO_HELP = ("shipped scenario name (app1 ... app5: always the shipped one) or a TOML file path "
                 "(use ./NAME for a local file named like a shipped scenario)")


class _ArgumentParser(argparse.ArgumentParser):
    """argparse with usage errors exiting 2 (``EXIT_BAD_INPUT``), like every bad input."""

    def error(self, message):  # argparse's usage errors exit 2 as well
        self.exit(EXIT_BAD_INPUT, f"wmr-plan: error: {message}\n")


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {plain(text)}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {plain(text)}")
    return value


def _samples(text: str) -> int:
    value = _positive_int(text)
    if value < 2:
        raise argparse.ArgumentTypeError(f"expected an integer >= 2 (the first and the last sample), got {plain(text)}")
    return value


def _version() -> str:
    """The installed package's version (its metadata: pyproject.toml's ``version``)."""
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version("wmr_pymoo")
    except PackageNotFoundError:  # run from a source tree that was never installed
        return "(not installed)"


def _plan_arguments(run) -> None:
    """The options of a plan, shared by ``run`` and ``queries``: the search's and the refinement's."""
    from wmr_pymoo.refine import RefineOptions
    from wmr_pymoo.algorithms.presets import PAPER_N_GEN, PAPER_POP_SIZE
    from wmr_pymoo.algorithms.registry import RUN_ALGORITHMS
    run.add_argument("--algorithm", default="nsga2", choices=list(RUN_ALGORITHMS),
                     help="the paper's preset (default nsga2), or the adaptive HMODE")
    run.add_argument("--pop", type=_positive_int, default=PAPER_POP_SIZE,
                     help=f"population size (default {PAPER_POP_SIZE})")
    run.add_argument("--gen", type=_positive_int, default=PAPER_N_GEN, help=f"generations (default {PAPER_N_GEN})")
    run.add_argument("--seed", type=int, default=1,
                     help="seed of the search's random numbers, 0 ... 2^63 - 1: the same seed and options give "
                          "the same run (default 1)")
    run.add_argument("--samples", type=_positive_int, default=100,
                     help="samples per trajectory during optimization (default 100)")
    run.add_argument("--sampling", default=None, choices=["routes", "corridor", "uniform"],
                     help="initial population (default: the scenario's path.sampling, routes for a new "
                          "scenario, corridor for app1-app5; uniform is the paper's)")
    run.add_argument("--clearance", default="auto", choices=["auto", "per_obstacle", "worst"],
                     help="clearance constraints: one per obstacle or one for the worst obstacle "
                          "(default auto: per obstacle up to 32 obstacles)")
    run.add_argument("--refine", default="full", choices=["full", "retime", "none"],
                     help="after the search: re-time and polish the front to a near-optimal one (full, default), "
                          "re-time its paths only (retime), or keep the paper's pure evolutionary result (none)")
    run.add_argument("--refine-starts", type=_positive_int, default=RefineOptions.starts,
                     help=f"members of the search's front the refinement starts from (default {RefineOptions.starts})")
    run.add_argument("--refine-points", type=_positive_int, default=RefineOptions.points,
                     help=f"travel times of the refinement's sweep (default {RefineOptions.points})")
    run.add_argument("--refine-samples", type=_positive_int, default=RefineOptions.m,
                     help=f"NLP samples per span of the refinement, odd (default {RefineOptions.m}; 9 took 0.47-0.78x "
                          "the CPU time on app1-app5, with up to 1.12x the effort: docs/measurements.md)")
    run.add_argument("--refine-fill", type=float, default=RefineOptions.fill,
                     help=f"spacing of the time-scaled copies that fill the refined front's gaps, as a fraction of "
                          f"its least travel time (default {RefineOptions.fill}; 0: no copies, and no solves in "
                          "the gaps they would leave)")


def build_parser() -> argparse.ArgumentParser:
    p = _ArgumentParser(prog="wmr-plan", description="Multi-objective trajectory planning of a differential-drive robot.")
    p.add_argument("--version", action="version", version=f"wmr-plan (wmr_pymoo) {_version()}")
    sub = p.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="plan a scenario and write its results")
    run.add_argument("scenario", help=SCENARIO_HELP)
    _plan_arguments(run)
    run.add_argument("--out", default=None,
                     help="output folder (default out/NAME-ALGORITHM, NAME the scenario's name as a safe file name); "
                          "the run's files replace those of an earlier run there as one set, other files are kept")
    run.add_argument("--export-samples", type=_samples, default=2000,
                     help="samples of the compromise trajectory in best.csv (default 2000)")
    run.add_argument("--export-front", action="store_true",
                     help="also write every member of the final front, sampled like best.csv, to front_samples/K.csv")
    run.add_argument("--quiet", action="store_true", help="no per-generation progress")
    run.add_argument("--animate", action="store_true", help="also write animation.gif of the compromise")
    qp = sub.add_parser("queries", help="plan many (start, goal) pairs on one scenario's map and robot, loaded once")
    qp.add_argument("scenario", help=SCENARIO_HELP + "; its map, robot, limits and obstacles serve every query")
    qp.add_argument("queries", help="CSV file of the pairs: columns start_x, start_y, goal_x, goal_y (the scenario's "
                                    "length unit), optionally name, start_heading, goal_heading (its angle unit)")
    qp.add_argument("--out", default=None,
                    help="output folder (default out/NAME-queries): OUT/QUERY is each query's run folder, as "
                         "'wmr-plan run' writes it, and OUT/queries.csv and queries.json the table of the queries")
    qp.add_argument("--workers", type=int, default=0,
                    help="0 (default): the queries one after the other in this process; N: on a local Dask "
                         "cluster of N worker processes (needs the distributed extra)")
    qp.add_argument("--scheduler", default=None, metavar="ADDRESS",
                    help="the address of a running Dask scheduler whose workers plan the queries")
    qp.add_argument("--quiet", action="store_true", help="no line per query")
    qp.add_argument("--no-figures", action="store_true",
                    help="no path.png, front.png, profiles.png in the queries' folders (the data files only)")
    _plan_arguments(qp)
    anim = sub.add_parser("animate", help="animate the compromise trajectory of a finished run")
    anim.add_argument("out_dir", help="folder written by 'wmr-plan run' (reads scene.json and best.csv)")
    anim.add_argument("--output", default=None, help="animation file, .gif or .mp4 (default OUT_DIR/animation.gif)")
    anim.add_argument("--fps", type=float, default=10.0, help="frames per second of trajectory time (default 10)")
    anim.add_argument("--max-frames", type=_positive_int, default=300,
                      help="most frames; a longer trajectory is shown at fewer frames per second of its time "
                           "(default 300, at most 10,000)")
    exp = sub.add_parser("export", help="write a finished run's trajectory in a format robot software reads")
    exp.add_argument("out_dir", help="folder written by 'wmr-plan run' (reads scene.json, front.csv, summary.json)")
    exp.add_argument("--format", required=True, choices=["ros-yaml", "ros-json", "wheels", "rosbag2"],
                     help="ros-yaml / ros-json: ROS 2 messages, a nav_msgs/Path and one geometry_msgs/TwistStamped "
                          "per pose; wheels: CSV of t, omega_right, omega_left (rad/s); rosbag2: a ROS 2 bag folder "
                          "(plan, commands, odometry, wheel joints, markers; needs the ros extra)")
    exp.add_argument("--rate", type=float, default=20.0, help="samples per second (default 20)")
    exp.add_argument("--index", type=int, default=None,
                     help="front member (row of front.csv, from 0; default the compromise)")
    exp.add_argument("--output", default=None,
                     help="file, or the bag folder of rosbag2 (default OUT_DIR/ros_path_K.yaml, ... _K.json, "
                          "wheel_speeds_K.csv, rosbag2_K)")
    exp.add_argument("--frame", default=None, help="ROS formats: the fixed frame of the poses (default map)")
    exp.add_argument("--start-time", default=None, metavar="SECONDS",
                     help="ROS formats: the stamp of t = 0, s (e.g. Unix time 1767225600.5; default 0)")
    exp.add_argument("--storage", default=None, choices=["mcap", "sqlite3"],
                     help="rosbag2: the storage plugin (default mcap)")
    cache = sub.add_parser("cache", help="list or empty the cache of compiled C libraries (the refinement's "
                                         "derivatives and KKT solver; docs/outputs.md)")
    cache_actions = cache.add_subparsers(dest="action", required=True, metavar="{list,clear}")
    cache_actions.add_parser("list", help="each cached library, its size and last use; the total and the limit")
    cache_actions.add_parser("clear", help="remove every cached library")
    view = sub.add_parser("view", help="write an interactive page of a finished run: its fronts, and each member's "
                                       "path, profiles and motion on a time slider (needs the 'view' extra)")
    view.add_argument("out_dir", help="folder written by 'wmr-plan run' (reads scene.json, summary.json, front.csv, "
                                      "search_front.csv, best.csv)")
    view.add_argument("--output", default=None,
                      help="HTML file, self-contained: opens with no server and no network (default OUT_DIR/view.html)")
    sub.add_parser("list", help="list the shipped scenarios")
    sub.add_parser("robots", help="list the robot presets ([robot] preset = NAME): their values and sources")
    show = sub.add_parser("show", help="draw a scenario to a PNG")
    show.add_argument("scenario", help=SCENARIO_HELP)
    show.add_argument("--out", default=None,
                      help="image file, its format from the suffix (.png, .pdf, .svg, ...), or an existing folder "
                           "(then FOLDER/NAME.png); default NAME.png, NAME the scenario's name as a safe file name")
    rep = sub.add_parser("reproduce", help="rerun the paper's comparison and write a report with tables and figures")
    rep.add_argument("--apps", default="app1,app2,app3,app4,app5", help="comma-separated applications (default all)")
    rep.add_argument("--seeds", type=_positive_int, default=5, help="seeds 1..N per algorithm and app (default 5)")
    rep.add_argument("--out", default="out/reproduction", help="folder of the figures and results.json")
    rep.add_argument("--report", default=None, help="markdown report (default OUT/REPORT.md; must be in OUT or above)")
    rep.add_argument("--param-study", action="store_true", help="also Tables I and II on app1 (3 seeds per cell)")
    rep.add_argument("--workers", type=_positive_int, default=2, help="worker processes (default 2)")
    from wmr_pymoo.experiments.benchmark.command import add_arguments as _benchmark_arguments
    bench = sub.add_parser("benchmark", help="HMODE against pymoo's algorithms on equal budgets, on Dask; "
                                             "writes OUT/REPORT.md, one result file per run and figures")
    _benchmark_arguments(bench)
    return p


def _progress(n_gen: int):
    """About ten rows of the columns ``verbose=True`` shows (pymoo's, and min T)."""
    from wmr_pymoo.algorithms.output import ProgressLines
    return ProgressLines(n_gen, write=lambda line: print(line, flush=True))


class _Interrupt:
    """Ctrl-C as a request: the first one asks the run to stop after its current step (a generation
    of the search, a solve of the refinement) and save what it has; a second one aborts at once
    (``KeyboardInterrupt``: nothing of this run is saved).  Calling it says whether a stop was asked."""

    def __init__(self):
        self.requested = False
        self._previous = None

    def __call__(self) -> bool:
        return self.requested

    def _handle(self, signum, frame):
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True
        print("wmr-plan: interrupted: stopping after the current step to save what was found "
              "(Ctrl-C again to abort without saving)", file=sys.stderr, flush=True)

    def __enter__(self):
        self._previous = None
        if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:  # a background job: SIGINT stays ignored
            return self
        try:
            self._previous = signal.signal(signal.SIGINT, self._handle)
        except ValueError:  # not the main thread: Ctrl-C stays Python's KeyboardInterrupt
            self._previous = None
        return self

    def __exit__(self, *exc):
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)


def _stopping_callback(stop, inner=None):
    """A pymoo callback that calls ``inner`` and ends the search after the generation in which ``stop()``
    became true (``stopped_at``: that generation)."""
    from pymoo.core.callback import Callback

    class StopWhenAsked(Callback):
        stopped_at = None

        def notify(self, algorithm):
            if inner is not None:
                inner(algorithm)
            if stop() and self.stopped_at is None:
                self.stopped_at = int(algorithm.n_gen)
                algorithm.termination.terminate()
                algorithm.termination.update(algorithm)

    return StopWhenAsked()


def run_out_dir(args, scene) -> Path:
    """``--out``, or ``out/NAME-ALGORITHM`` with the scenario's name made a safe file name."""
    if args.out is not None:
        return Path(args.out)
    return Path("out") / f"{safe_name(scene.name)}-{args.algorithm}"


def plan_options(args, stop=None) -> dict:
    """``planner.plan``'s keywords from the options of ``run`` and ``queries`` (``_plan_arguments``)."""
    from wmr_pymoo.refine import RefineOptions

    return {"algorithm": args.algorithm, "pop_size": args.pop, "n_gen": args.gen, "seed": args.seed,
            "n_samples": args.samples, "sampling": args.sampling, "clearance": args.clearance, "refine": args.refine,
            "refine_options": RefineOptions(starts=args.refine_starts, points=args.refine_points,
                                            m=args.refine_samples, fill=args.refine_fill, stop=stop)}


def cmd_run(args) -> int:
    from wmr_pymoo.model.robot_presets import describe_robot
    from wmr_pymoo.planner import plan, write_outputs
    from wmr_pymoo.world.scenario import load_scenario

    if args.out == "":
        raise ValueError("--out: expected a folder name, got ''")
    scene = load_scenario(args.scenario)
    out = run_out_dir(args, scene)
    with run_folder(out), _Interrupt() as interrupt:  # checked and locked before any work
        print(f"wmr-plan: {scene.name} with {args.algorithm} (pop {args.pop}, {args.gen} generations, seed {args.seed})")
        print(describe_robot(scene.robot, scene.limits, scene.robot_preset))
        callback = _stopping_callback(interrupt, None if args.quiet else _progress(args.gen))
        result = plan(scene, **plan_options(args, stop=interrupt), callback=callback,
                      progress=None if args.quiet else (lambda line: print(line, flush=True)))
        stopped = interrupt.requested  # a Ctrl-C while writing changes nothing: the set is complete
        if stopped:
            _mark_interrupted(result, callback.stopped_at)
        files = write_outputs(result, out, export_samples=args.export_samples, export_front=args.export_front,
                              animate=args.animate)
    s = result.summary
    stages = s["stages"]
    refine_time = f", refinement ({args.refine}) {stages['refine']['time']:.1f} s" if "refine" in stages else ""
    print(f"done: search {s['exec_time']:.1f} s, {s['n_eval']} evaluations{refine_time}")
    if result.feasible:
        F = result.F
        print(f"{len(F)} feasible non-dominated solutions: T in [{F[:, 0].min():.3f}, {F[:, 0].max():.3f}] s, "
              f"effort in [{F[:, 1].min():.4g}, {F[:, 1].max():.4g}]")
        print(f"compromise (highest average fuzzy membership): T = {s['best']['T']:.3f} s, "
              f"effort = {s['best']['effort']:.4g}; dense re-check "
              f"{'passed' if s['verification']['feasible'] else 'FAILED'}")
    print("wrote " + ", ".join(str(p) for p in files.values()))
    bound = s.get("route_bound")
    if bound is not None:
        print(f"fastest trajectory: T = {bound['fastest_T']:.3f} s against the route bound {bound['time']:.3f} s "
              f"(the shortest route, {bound['route_length']:.3f} m, rest to rest at {bound['v_top']:.3g} m/s and "
              f"{bound['a_top']:.3g} m/s^2; no turns, headings or jerk limit): gap {100 * bound['gap']:+.1f} %")
    if stopped:
        print(f"wmr-plan: interrupted in the {s['interrupted_stage']}: wrote the best front found so far "
              f"(marked \"interrupted\": true in {out / 'summary.json'})", file=sys.stderr)
        return EXIT_INTERRUPTED
    if not result.feasible:
        print(f"wmr-plan: no feasible solution found for {scene.name}; the least-violating solution was "
              f"exported and marked infeasible in {out / 'summary.json'}", file=sys.stderr)
        return EXIT_INFEASIBLE
    return 0


#: What ``wmr-plan queries`` writes into its folder beside the queries' run folders.
QUERIES_OWNS = ("queries.csv", "queries.json")

#: The columns of queries.csv (queries.json has the same keys per query, and ``error``).
QUERIES_COLUMNS = ("name", "start_x", "start_y", "goal_x", "goal_y", "start_heading", "goal_heading", "feasible",
                   "n_front", "min_T", "best_T", "best_effort", "verified", "plan_s", "search_s", "refine_s", "error")


def cmd_queries(args) -> int:
    """``wmr-plan queries SCENARIO QUERIES.csv``: every query checked (its scene, its run folder)
    before the first plan; then planned, each into OUT/NAME; the table written last."""
    import json

    from wmr_pymoo.model.robot_presets import describe_robot
    from wmr_pymoo.output.atomic import atomic_write_text, format_float, write_json
    from wmr_pymoo.output.rundir import RunFolder
    from wmr_pymoo.queries import MapPlanner, query_row, read_queries

    if args.out == "":
        raise ValueError("--out: expected a folder name, got ''")
    planner = MapPlanner(args.scenario)
    queries = read_queries(args.queries)
    planner.check(queries)
    scene = planner.scene
    out = Path(args.out) if args.out is not None else Path("out") / f"{safe_name(scene.name)}-queries"
    with run_folder(out, owns=QUERIES_OWNS, marker="queries.json"):
        for q in queries:
            RunFolder(out / q.name, option=f"--out (query {q.name!r})").check()
        before = []
        try:
            before = [r["name"] for r in json.loads((out / "queries.json").read_text())["queries"]]
        except (OSError, ValueError, KeyError, TypeError):
            pass
        where = "this process" if not args.workers and not args.scheduler else (
            f"the scheduler {args.scheduler}" if args.scheduler else f"a local Dask cluster of {args.workers} workers")
        print(f"wmr-plan: {len(queries)} queries on {scene.name} with {args.algorithm} (pop {args.pop}, "
              f"{args.gen} generations, seed {args.seed}), in {where}")
        print(describe_robot(scene.robot, scene.limits, scene.robot_preset))
        rows = {}
        for q, row, err in planner.plan_many(queries, out=out, workers=args.workers, scheduler=args.scheduler,
                                             figures=not args.no_figures, **plan_options(args)):
            if err is not None:
                row = {**query_row(q), "error": f"{type(err).__name__}: {err}".splitlines()[0]}
            rows[q.name] = row
            if not args.quiet:
                if err is not None:
                    print(f"{q.name}: FAILED: {row['error']}", flush=True)
                elif row["feasible"]:
                    print(f"{q.name}: {row['n_front']} feasible, min T {row['min_T']:.3f} s, compromise T "
                          f"{row['best_T']:.3f} s, effort {row['best_effort']:.4g}; {row['plan_s']:.1f} s", flush=True)
                else:
                    print(f"{q.name}: no feasible solution; {row['plan_s']:.1f} s", flush=True)
        table = [rows[q.name] for q in queries]
        for name in set(before) - {q.name for q in queries}:  # an earlier batch's queries that this one has not
            old = out / name
            if (old / "summary.json").is_file() and safe_name(name) == name:
                shutil.rmtree(old, ignore_errors=True)
        write_json(out / "queries.json", {"scenario": str(planner.file.path), "queries_file": str(args.queries),
                                          "options": {k: v for k, v in vars(args).items() if k != "func"},
                                          "queries": table})

        def cell(v):
            return "" if v is None else (format_float(v) if isinstance(v, float) else str(v))

        lines = [",".join(QUERIES_COLUMNS)]
        for r in table:
            flat = {**r, "start_x": r["start"][0], "start_y": r["start"][1], "goal_x": r["goal"][0], "goal_y": r["goal"][1]}
            lines.append(",".join(cell(flat.get(c)).replace(",", ";") for c in QUERIES_COLUMNS))
        atomic_write_text(out / "queries.csv", "\n".join(lines) + "\n")
    n_ok = sum(1 for r in table if r.get("feasible"))
    failed = [r["name"] for r in table if "error" in r]
    times = [r["plan_s"] for r in table if "plan_s" in r]
    median = f", median {statistics.median(times):.1f} s per query" if times else ""
    print(f"done: {n_ok} of {len(queries)} queries feasible{median}; wrote {out / 'queries.csv'}")
    if failed:
        print(f"wmr-plan: {len(failed)} queries failed ({', '.join(failed[:5])}{', ...' if len(failed) > 5 else ''}); "
              f"their errors are in {out / 'queries.json'}", file=sys.stderr)
        return EXIT_INFEASIBLE
    if n_ok < len(queries):
        print(f"wmr-plan: {len(queries) - n_ok} queries found no feasible solution (their least-violating solutions "
              f"are in their folders, marked infeasible)", file=sys.stderr)
        return EXIT_INFEASIBLE
    return 0


def _mark_interrupted(result, stopped_at) -> None:
    """Record in the summary that the run was stopped early, where, and after how many generations."""
    s = result.summary
    stage = "search" if stopped_at is not None else "refinement"
    s["interrupted"] = True
    s["interrupted_stage"] = stage
    s["generations_done"] = stopped_at if stopped_at is not None else s["settings"]["n_gen"]
    if stage == "search" and "refine" in s.get("stages", {}):
        s["refine"]["fallback"] = "interrupted during the search: the search's front is kept, not refined"


def _animate_dir(out_dir: Path, output: Path, fps: float = 10.0, max_frames: int = 300) -> Path:
    import json

    import numpy as np

    from wmr_pymoo.trajectory import TrajectorySamples
    from wmr_pymoo.viz.animation import animate
    from wmr_pymoo.world.scenario import scene_from_json

    scene_path, best_path = out_dir / "scene.json", out_dir / "best.csv"
    for p in (scene_path, best_path):
        if not p.exists():
            raise ValueError(f"{p}: missing (run 'wmr-plan run ... --out {out_dir}' first)")
    try:
        scene = scene_from_json(json.loads(scene_path.read_text()), source=str(scene_path))
    except json.JSONDecodeError as exc:
        raise ValueError(f"{scene_path}: not valid JSON: {exc}") from None
    try:
        table = np.loadtxt(best_path, delimiter=",", skiprows=1, ndmin=2)
    except ValueError as exc:
        raise ValueError(f"{best_path}: not a best.csv table: {exc}") from None
    n_columns = (TrajectorySamples.N_COLUMNS_OLD, len(TrajectorySamples.COLUMNS))  # before the wheel speeds, now
    if table.shape[1] not in n_columns or len(table) < 2 or not np.all(np.isfinite(table[:, :10])):
        raise ValueError(f"{best_path}: expected {len(TrajectorySamples.COLUMNS)} (or {n_columns[0]}) finite columns "
                         f"and >= 2 rows")
    return animate(scene, TrajectorySamples.from_table(table), output, fps=fps, max_frames=max_frames)


def cmd_animate(args) -> int:
    from wmr_pymoo.output.atomic import check_output_file
    out_dir = Path(args.out_dir)
    output = check_output_file(args.output, "--output") if args.output is not None else out_dir / "animation.gif"
    if args.fps <= 0:
        raise ValueError(f"--fps: expected a positive number, got {plain(args.fps)}")
    with reading_folder(out_dir, "OUT_DIR"):  # shared: no run swaps the folder while it is read
        written = _animate_dir(out_dir, output, args.fps, args.max_frames)
    print(f"wrote {written}")
    return 0


def cmd_export(args) -> int:
    from wmr_pymoo.output.robot_formats import export
    with reading_folder(args.out_dir, "OUT_DIR"):  # shared: no run swaps the folder while it is read
        written = export(args.out_dir, args.format, rate=args.rate, index=args.index, output=args.output,
                         frame=args.frame, start_time=args.start_time, storage=args.storage)
    print(f"wrote {written}")
    return 0


def _cache_origin() -> str:
    """Which setting chose the cache folder (``native.cache_dir``)."""
    if os.environ.get("WMR_PYMOO_CACHE"):
        return "WMR_PYMOO_CACHE"
    return "XDG_CACHE_HOME" if os.environ.get("XDG_CACHE_HOME") else "the default, ~/.cache/wmr_pymoo"


def cmd_cache(args) -> int:
    import time

    from wmr_pymoo.refine import native
    directory, limit = native.cache_dir(), native.cache_limit()
    if args.action == "clear":
        count, size = native.clear(directory)
        print(f"removed {count} cached {'library' if count == 1 else 'libraries'} ({native.format_size(size)}) "
              f"from {directory}")
        return 0
    print(f"compile cache: {directory} (from {_cache_origin()})")
    if not directory.exists():
        print("  (no such folder yet: nothing has been compiled)")
    else:
        why = native.untrusted_folder(directory)
        if why:
            print(f"  not used: the folder {why}; libraries are compiled into a private temporary folder instead")
    found = native.entries(directory)
    for e in reversed(found):  # most recently used first
        used = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(e.used))
        print(f"  {e.path.name}  {native.format_size(e.size):>9}  last used {used}")
    total = sum(e.size for e in found)
    source = native.LIMIT_ENV if os.environ.get(native.LIMIT_ENV, "").strip() else f"default; set {native.LIMIT_ENV}"
    print(f"{len(found)} {'library' if len(found) == 1 else 'libraries'}, {native.format_size(total)} of the "
          f"{native.format_size(limit)} limit ({source}); the least recently used are removed beyond it")
    return 0


def cmd_view(args) -> int:
    from wmr_pymoo.extras import require_extra
    require_extra("bokeh", "wmr-plan view")
    from wmr_pymoo.viz.viewer import write_view
    print(f"wrote {write_view(args.out_dir, args.output)}")
    return 0


def cmd_list(args) -> int:
    from wmr_pymoo.world.scenario import list_scenarios, load_scenario
    for name in list_scenarios():
        s = load_scenario(name)
        moving = sum(o.moving for o in s.obstacles)
        n = len(s.obstacles)
        print(f"{name:8s} {s.description}  [{n} obstacle{'' if n == 1 else 's'}, {moving} moving"
              f"{', moving goal' if s.goal_velocity.any() else ''}]")
    return 0


#: The unit of each preset value, for ``wmr-plan robots``.
_PRESET_UNITS = {"mass": "kg", "wheel_radius": "m", "half_track": "m", "inertia": "kg*m^2", "tau_max": "N*m",
                 "radius": "m", "v_max": "m/s", "a_max": "m/s^2", "j_max": "m/s^3", "wheel_speed_max": "rad/s",
                 "motor_no_load_speed": "rad/s", "omega_max": "rad/s", "footprint": "m"}


def cmd_robots(args) -> int:
    """Each preset: its name and title, then one line per value with its unit and its source."""
    from wmr_pymoo.model.robot_presets import PRESETS
    for preset in PRESETS.values():
        print(f"{preset.name}: {preset.title}")
        values = preset.values()
        if preset.footprint is not None:
            values["footprint"] = [list(p) for p in preset.footprint]
        for key, value in values.items():
            short = key.split(".")[-1]
            source = preset.sources.get(short, preset.sources.get(key.split(".")[0], ""))
            shown = f"{value:.4g}" if isinstance(value, float) else str(value)
            later = ' (used with [robot] footprint = "preset")' if short == "footprint" else ""
            print(f"  {key} = {shown} {_PRESET_UNITS[short]}{later}  [{source}]")
        if not preset.limits:
            print(f"  limits: none  [{preset.sources.get('limits', '')}]")
    return 0


def show_path(out, scene) -> Path:
    """Where ``show`` draws: ``--out`` (an image file; an existing folder gets NAME.png in it), or
    NAME.png, NAME the scenario's name as a safe file name.  Refused before drawing: no suffix."""
    name = f"{safe_name(scene.name)}.png"
    if out is None:
        return Path(name)
    if out == "":
        raise ValueError("--out: expected an image file name, got ''")
    path = Path(out)
    if path.is_dir():
        return path / name
    if not path.suffix:
        raise ValueError(f"--out: {out} has no suffix to choose the image format by; use e.g. {out}.png")
    if not path.parent.is_dir():
        raise ValueError(f"--out: folder {path.parent} does not exist")
    return path


def cmd_show(args) -> int:
    from wmr_pymoo.viz.files import scene_figure
    from wmr_pymoo.world.scenario import load_scenario
    scene = load_scenario(args.scenario)
    print(f"wrote {scene_figure(scene, show_path(args.out, scene))}")
    return 0


def cmd_reproduce(args) -> int:
    import time
    from wmr_pymoo.experiments.reproduction.reproduce import reproduce
    from wmr_pymoo.experiments.reproduction.runs import Settings

    apps = tuple(a.strip() for a in args.apps.split(",") if a.strip())
    settings = Settings(apps=apps, seeds=args.seeds, workers=args.workers, param_study=args.param_study)
    t0 = time.perf_counter()
    out = reproduce(settings, args.out, report_path=args.report, progress=lambda line: print(line, flush=True))
    print(f"done in {time.perf_counter() - t0:.0f} s; wrote {out['report']} and {out['results_json']}")
    return 0


def cmd_benchmark(args) -> int:
    from wmr_pymoo.experiments.benchmark.command import benchmark_command
    return benchmark_command(args)


def check_options(args) -> None:
    """The ranges of the numeric options, checked before any work (one line naming the option).

    ``run``: ``--seed`` in [0, 2^63 - 1]; ``--pop``, ``--samples`` and ``--export-samples`` such
    that the search and the export fit in memory (``memory.require_run_fits``, estimated with the
    most clearance constraints a scene has, 32); ``--refine-starts`` and ``--refine-points`` at most
    ``MAX_REFINE_STARTS`` and ``MAX_REFINE_POINTS``, ``--refine-samples`` odd, in [5,
    ``MAX_REFINE_SAMPLES``], ``--refine-fill`` 0 or in [``MIN_REFINE_FILL``, 1]; ``animate --fps`` and ``export --rate`` finite, in (0, ``MAX_RATE``];
    ``animate --max-frames`` at most ``MAX_FRAMES``; ``export --index`` >= 0;
    ``reproduce --workers`` and ``benchmark --workers`` at most ``MAX_WORKERS``.
    """
    from wmr_pymoo.planner import MAX_SEED
    from wmr_pymoo.validation import fail, require_int, require_number
    from wmr_pymoo.memory import require_run_fits
    from wmr_pymoo.refine import native
    if args.command in ("run", "queries", "cache"):
        native.cache_limit()  # WMR_PYMOO_CACHE_MAX: read now, not after the search
    if args.command in ("run", "queries"):
        require_int("--seed", args.seed, 0, MAX_SEED)
        export = args.export_samples if args.command == "run" else 2000  # queries write best.csv at the default
        require_run_fits(args.pop, args.samples, 32, export,
                         keys={"pop_size": "--pop", "n_samples": "--samples", "export_samples": "--export-samples"})
        if args.command == "queries" and (args.workers is not None):
            require_int("--workers", args.workers, 0, MAX_WORKERS)
        require_int("--refine-starts", args.refine_starts, 1, MAX_REFINE_STARTS)
        require_int("--refine-points", args.refine_points, 1, MAX_REFINE_POINTS)
        require_int("--refine-samples", args.refine_samples, 5, MAX_REFINE_SAMPLES)
        if args.refine_samples % 2 == 0:  # both ends of every span are samples, and Simpson's rule needs an odd count
            fail("--refine-samples", "expected an odd integer", args.refine_samples)
        fill = require_number("--refine-fill", args.refine_fill, 0.0, 1.0)
        if 0.0 < fill < MIN_REFINE_FILL:  # a copy every 1e-9 T_min: 10^9 dense checks
            fail("--refine-fill", f"expected 0 (no copies) or a number in [{MIN_REFINE_FILL:g}, 1]", args.refine_fill)
    elif args.command in ("reproduce", "benchmark") and args.workers is not None:
        require_int("--workers", args.workers, 0, MAX_WORKERS)
    elif args.command == "animate":
        require_number("--fps", args.fps, 0.0, MAX_RATE, "frames/s", low_open=True)
        require_int("--max-frames", args.max_frames, 1, MAX_FRAMES)
    elif args.command == "export":
        require_number("--rate", args.rate, 0.0, MAX_RATE, "samples/s", low_open=True)
        if args.index is not None:
            require_int("--index", args.index, 0)


#: Most frames per second of ``animate`` and samples per second of ``export`` (a 1 kHz control loop).
MAX_RATE = 1000.0
#: Most frames of an animation: 10,000 are 17 minutes at 10 frames/s, each drawn by matplotlib.
MAX_FRAMES = 10_000
#: Most starts and sweep times of the refinement (each start is a chain of NLP solves; the defaults
#: are a few): beyond, a run would take days, and 10^9 sweep times alone fill 8 GB.
MAX_REFINE_STARTS, MAX_REFINE_POINTS = 1000, 10_000
#: Most NLP samples per span of the refinement (the default is 13): a bound on the work, as the two
#: above, since the NLP's rows grow in proportion.
MAX_REFINE_SAMPLES = 101
#: Least spacing of the refinement's time-scaled copies, over T_min (the default is 0.02): the sweep
#: spans 1.5 T_min, so at most 1,500 copies, each a dense check of a few milliseconds.
MIN_REFINE_FILL = 1e-3
#: Most worker processes of ``reproduce`` and ``benchmark`` on this machine.
MAX_WORKERS = 1024


def use_file_backend() -> None:
    """Draw with matplotlib's non-interactive Agg backend: ``wmr-plan`` only writes figure files.

    Chosen here, in the command line, never when ``wmr_pymoo.viz`` is imported (a notebook keeps its
    inline backend).  Set through ``MPLBACKEND`` before matplotlib is imported, so the worker
    processes of ``reproduce`` and ``benchmark`` inherit it.
    """
    os.environ["MPLBACKEND"] = "Agg"


def main(argv=None) -> int:
    use_file_backend()
    args = build_parser().parse_args(argv)
    try:
        check_options(args)
        return {"run": cmd_run, "queries": cmd_queries, "list": cmd_list, "robots": cmd_robots, "show": cmd_show, "reproduce": cmd_reproduce,
                "animate": cmd_animate, "export": cmd_export, "view": cmd_view, "benchmark": cmd_benchmark,
                "cache": cmd_cache}[args.command](args)
    except ValueError as exc:  # ScenarioError and bad parameters: one line, no traceback
        print(f"wmr-plan: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except FolderBusy as exc:  # a run writes the folder, or (for a run) a reader reads it: said before any work
        print(f"wmr-plan: error: {exc}", file=sys.stderr)
        return EXIT_BUSY
    except OSError as exc:
        print(f"wmr-plan: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except MissingExtra as exc:  # a feature of an extra that is not installed: the line names the extra
        print(f"wmr-plan: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:  # Ctrl-C (twice in 'run'): nothing more is written, no traceback
        print("wmr-plan: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
