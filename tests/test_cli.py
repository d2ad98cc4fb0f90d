"""wmr-plan end to end: every file written with the documented schema; infeasible runs exit 3."""
import csv
import os
from pathlib import Path
import json
import subprocess
import sys
import warnings

import numpy as np
import pytest

from wmr_pymoo.cli import main


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    code = main(["run", "app1", "--pop", "40", "--gen", "30", "--seed", "1", "--out", str(out),
                 "--export-samples", "300", "--quiet", "--refine", "none"])
    return code, out


@pytest.mark.slow  # a planning run
def test_run_writes_every_file(run_dir):
    code, out = run_dir
    assert code == 0
    for name in ("scene.json", "front.csv", "best.csv", "summary.json", "path.png", "front.png", "profiles.png"):
        assert (out / name).stat().st_size > 0, name
    assert not list(out.glob(".*"))  # no temporary files left behind


@pytest.mark.slow  # a planning run
def test_best_csv_carries_the_wheel_speeds(run_dir):
    out = run_dir[1]
    header = (out / "best.csv").read_text().splitlines()[0].split(",")
    assert header[-2:] == ["omega_right", "omega_left"] and len(header) == 13
    table = np.loadtxt(out / "best.csv", delimiter=",", skiprows=1)
    col = {name: table[:, i] for i, name in enumerate(header)}
    # app1's robot, the paper's: r = 0.15 m, b = 0.05 m; the wheels turn at (v +- b omega) / r
    np.testing.assert_allclose(col["omega_right"], (col["v"] + 0.05 * col["omega"]) / 0.15, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(col["omega_left"], (col["v"] - 0.05 * col["omega"]) / 0.15, rtol=1e-12, atol=1e-12)


@pytest.mark.slow  # a planning run
def test_scene_json_schema(run_dir):
    scene = json.loads((run_dir[1] / "scene.json").read_text())
    assert set(scene) == {"name", "robot", "limits", "workspace", "start", "goal", "goal_velocity", "obstacles",
                          "start_heading", "goal_heading", "start_departure", "goal_approach", "path", "timing",
                          "workspace_edge"}
    assert scene["workspace"] == [0.0, 1.3, 0.0, 1.3]  # app1's [workspace], 0-130 cm in SI
    assert scene["workspace_edge"] == "open"  # app1 says so: the paper bounds only the control points
    assert scene["start_heading"] is None and scene["goal_heading"] is None  # app1: free
    assert scene["start_departure"] is None and scene["goal_approach"] is None  # app1: no straight stretch
    assert scene["path"] == {"segments": 4, "segments_auto": False, "weights": [1.0, 2.0, 2.0, 1.0, 2.0, 2.0, 1.0],
                             "between_samples": "margin", "sampling": "corridor"}  # app1's pinned [path]
    assert set(scene["robot"]) == {"preset", "mass", "wheel_radius", "half_track", "inertia", "tau_max", "radius"}
    assert scene["robot"]["preset"] == "paper"  # app1 names the paper's robot
    assert scene["timing"] == {"segment_duration": [4.0, 12.0], "derived": False}  # app1's calibrated box
    assert set(scene["limits"]) == {"v_max", "a_max", "j_max"}
    assert scene["start"] == [0.3, 0.4]  # 30 cm, 40 cm in SI
    for ob in scene["obstacles"]:
        assert ob["kind"] == "polygon" and set(ob) == {"name", "kind", "vertices", "velocity"}
        v = np.array(ob["vertices"])
        assert 0.5 * np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]) > 0  # CCW


@pytest.mark.slow  # a planning run
def test_best_csv_is_the_compromise_at_full_precision(run_dir):
    out = run_dir[1]
    summary = json.loads((out / "summary.json").read_text())
    rows = list(csv.reader((out / "best.csv").open()))
    assert rows[0] == ["t", "x", "y", "theta", "v", "omega", "acc", "jerk", "tau_r", "tau_l", "clearance",
                       "omega_right", "omega_left"]
    data = np.array(rows[1:], dtype=float)
    assert len(data) == 300
    assert data[-1, 0] == summary["best"]["T"]  # the float round-trips exactly
    assert np.all(np.diff(data[:, 0]) > 0) and np.all(data[:, 10] >= 0)  # the clearance
    front = np.loadtxt(out / "front.csv", delimiter=",", skiprows=1, ndmin=2)
    assert summary["n_feasible"] == len(front)
    # the compromise is the front member with the highest average fuzzy membership
    F = front[:, :2]
    mu = ((F.max(0) - F) / (F.max(0) - F.min(0))).mean(1)
    assert F[np.argmax(mu)].tolist() == [summary["best"]["T"], summary["best"]["effort"]]
    for key in ("scenario", "algorithm", "settings", "seed", "n_eval", "exec_time", "n_feasible"):
        assert key in summary
    assert summary["n_eval"] == 40 * 30 and summary["feasible"] is True
    assert summary["verification"]["feasible"] is True
    # the physical margins beside the graded values: the peak speed of best.csv's 300 samples is within
    # a_max dt of the dense grid's (|dv/dt| <= |p''| <= a_max between samples)
    m = summary["best"]["margins"]
    assert list(m) == list(summary["best"]["constraints"])
    v_max, a_max = 0.2, 0.2  # app1's limits (m/s, m/s^2)
    dt = data[1, 0] - data[0, 0]
    assert m["speed"]["limit"] == v_max and abs(m["speed"]["peak"] - data[:, 4].max()) <= a_max * dt
    assert m["speed"]["margin"] == v_max - m["speed"]["peak"] >= 0
    assert m["clearance:obstacle 1"]["clearance"] >= 0 and m["clearance:obstacle 1"]["unit"] == "m"


@pytest.mark.slow  # a planning run
def test_infeasible_run_exits_3_and_exports_least_violating(tmp_path, capsys):
    from wmr_pymoo.world.scenario import SCENARIO_DIR
    text = (SCENARIO_DIR / "app1.toml").read_text()
    import re
    text = re.sub(r"v_max = [0-9.]+", "v_max = 1e-4", text)  # 0.6 m in at most 4 x 12 s needs 12 mm/s, not 0.1
    p = tmp_path / "slow.toml"
    p.write_text(text)
    out = tmp_path / "o"
    r = subprocess.run([sys.executable, "-m", "wmr_pymoo.cli", "run", str(p), "--pop", "10", "--gen", "2",
                        "--out", str(out), "--quiet", "--refine", "none"], capture_output=True, text=True)
    assert r.returncode == 3, r.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["feasible"] is False and summary["best"]["feasible"] is False
    assert (out / "best.csv").exists() and "no feasible" in r.stderr
    assert set(summary["best"]["margins"]) == set(summary["best"]["constraints"])
    # its export: one line saying there is nothing to export, and no NumPy warning before it
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert main(["export", str(out), "--format", "wheels"]) == 2
    assert capsys.readouterr().err == (f"wmr-plan: error: {out / 'front.csv'}: the run found no feasible "
                                       "trajectory; nothing to export\n")


def test_list_and_show(tmp_path, capsys):
    assert main(["list"]) == 0
    assert "app5" in capsys.readouterr().out
    png = tmp_path / "a4.png"
    assert main(["show", "app4", "--out", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bad_option_exit_code():
    r = subprocess.run([sys.executable, "-m", "wmr_pymoo.cli", "run", "app1", "--pop", "0"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "Traceback" not in r.stderr


@pytest.mark.slow  # a planning run
def test_animate_a_finished_run(run_dir, tmp_path):
    from PIL import Image

    from wmr_pymoo.viz.animation import animation_frames
    from wmr_pymoo.trajectory import TrajectorySamples
    out = run_dir[1]
    gif = tmp_path / "a.gif"
    assert main(["animate", str(out), "--output", str(gif), "--fps", "0.5", "--max-frames", "15"]) == 0
    s = TrajectorySamples.from_table(np.loadtxt(out / "best.csv", delimiter=",", skiprows=1))
    assert Image.open(gif).n_frames == len(animation_frames(s, 0.5, 15))


def test_animate_missing_run_is_a_clear_error(tmp_path, capsys):
    assert main(["animate", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "scene.json" in err and len(err.strip().splitlines()) == 1


@pytest.mark.slow  # a planning run
def test_clearance_layout_option(tmp_path):
    # --clearance worst: one clearance constraint, recorded in the summary, equal to the worst of
    # the per-obstacle ones for the chosen solution
    from wmr_pymoo.planner import plan
    from wmr_pymoo.problems.wmr import WMRProblem
    out = tmp_path / "worst"
    assert main(["run", "app2", "--pop", "20", "--gen", "3", "--out", str(out), "--export-samples", "50",
                 "--quiet", "--clearance", "worst", "--refine", "none"]) in (0, 3)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["settings"]["clearance"] == "worst" and summary["settings"]["clearance_floor"] == 1.0
    assert list(summary["best"]["constraints"]) == ["speed", "acceleration", "jerk", "torque", "clearance"]
    r = plan("app2", pop_size=20, n_gen=3, clearance="worst", refine="none")
    per = WMRProblem("app2", clearance="per_obstacle").model.evaluate(r.best_x[None]).G[0, 4:]
    assert len(per) == 6 and r.best_G[4] == pytest.approx(per.max(), abs=1e-9)


@pytest.mark.slow  # a planning run
def test_run_progress_is_the_verbose_table(tmp_path, capsys):
    # the rows of pymoo's progress table (and min T) at generation 1, every n_gen // 10-th and the last
    assert main(["run", "app4", "--pop", "20", "--gen", "20", "--out", str(tmp_path), "--export-samples", "50",
                 "--refine", "none"]) in (0, 3)
    table = [ln for ln in capsys.readouterr().out.splitlines() if "|" in ln]
    assert [c.strip() for c in table[0].split("|")][-1] == "min T"
    assert [int(ln.split("|")[0]) for ln in table[1:]] == [1] + list(range(2, 21, 2))


def test_run_options_come_from_the_registry():
    from wmr_pymoo.algorithms.presets import PAPER_N_GEN, PAPER_POP_SIZE
    from wmr_pymoo.algorithms.registry import PRESETS, RUN_ALGORITHMS
    from wmr_pymoo.cli import build_parser
    run = build_parser()._subparsers._group_actions[0].choices["run"]
    opts = {a.dest: a for a in run._actions}
    assert opts["algorithm"].choices == list(RUN_ALGORITHMS) == list(PRESETS) + ["hmode-adaptive"]
    assert (opts["pop"].default, opts["gen"].default) == (PAPER_POP_SIZE, PAPER_N_GEN)


# --- where results go (issue 13, items 1-8) -------------------------------------------------------

TINY = ["--pop", "40", "--gen", "15", "--quiet", "--refine", "none", "--export-samples", "50"]


def _scenario_named(tmp_path, name):
    import re
    from wmr_pymoo.world.scenario import SCENARIO_DIR
    text = re.sub(r'^name = "app1"', f"name = {json.dumps(name)}", (SCENARIO_DIR / "app1.toml").read_text(),
                  count=1, flags=re.M)
    p = tmp_path / "scene.toml"
    p.write_text(text)
    return p


def _tree(root):
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


@pytest.mark.parametrize("name", ["/tmp/wmr-evil-x", "../../wmr-evil"])
def test_default_outputs_of_a_hostile_name_stay_in_the_working_folder(tmp_path, monkeypatch, name):
    from types import SimpleNamespace
    from wmr_pymoo.cli import run_out_dir, show_path
    work = tmp_path / "a" / "b"
    work.mkdir(parents=True)
    scenario = _scenario_named(tmp_path, name)
    monkeypatch.chdir(work)
    code = main(["show", str(scenario)])
    assert code in (0, 2)  # a loader may refuse such a name; it must never write outside
    assert _tree(tmp_path) == sorted(["a", "a/b", "scene.toml"] + ([f"a/b/{p.name}" for p in work.glob("*.png")]))
    assert code == 2 or len(list(work.glob("*.png"))) == 1
    scene = SimpleNamespace(name=name)
    out = run_out_dir(SimpleNamespace(out=None, algorithm="nsga2"), scene)
    assert out.parent == Path("out") and out.name.endswith("-nsga2")  # one name inside out/
    assert show_path(None, scene).parent == Path(".")
    assert not Path("/tmp/wmr-evil-x-nsga2").exists() and not (tmp_path / "wmr-evil-nsga2").exists()


def test_show_without_an_image_suffix_is_refused_and_leaves_nothing(tmp_path, capsys):
    assert main(["show", "app1", "--out", str(tmp_path / "picture")]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and "suffix" in err and len(err.strip().splitlines()) == 1
    assert _tree(tmp_path) == []


def test_show_into_an_existing_folder_draws_name_png_there(tmp_path):
    assert main(["show", "app4", "--out", str(tmp_path)]) == 0
    assert _tree(tmp_path) == ["app4.png"]  # nothing else: no temporary file left
    assert (tmp_path / "app4.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow  # a planning run
def test_run_files_have_the_umask_mode(run_dir):
    out = run_dir[1]
    mask = os.umask(0o022)
    os.umask(mask)
    for p in out.rglob("*"):
        assert p.stat().st_mode & 0o777 == (0o777 if p.is_dir() else 0o666) & ~mask, p


def _no_plan(monkeypatch):
    """Make any optimization fail the test: checks must come before the work."""
    import wmr_pymoo.planner

    def fail(*a, **k):
        raise AssertionError("the optimization started before the options were checked")
    monkeypatch.setattr(wmr_pymoo.planner, "plan", fail)


@pytest.mark.parametrize("setup,args,message", [
    (lambda p: p.write_text("x"), [], "--out: .* is a file"),
    (lambda p: (p.mkdir(), (p / "thesis.tex").write_text("x")), [], "--out: .* not empty"),
    (lambda p: None, ["--export-samples", "1"], "--export-samples"),
])
def test_run_options_are_checked_before_the_optimization(tmp_path, monkeypatch, capsys, setup, args, message):
    import re
    out = tmp_path / "o"
    setup(out)
    before = _tree(tmp_path)
    _no_plan(monkeypatch)
    argv = ["run", "app1", "--out", str(out), "--quiet"] + args
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own checks exit too
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert re.search(message, err) and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert _tree(tmp_path) == before


def test_empty_out_is_refused(monkeypatch, capsys):
    _no_plan(monkeypatch)
    assert main(["run", "app1", "--out", ""]) == 2
    assert "--out" in capsys.readouterr().err


def test_a_second_run_into_a_busy_folder_exits_4_before_any_work(tmp_path, monkeypatch, capsys):
    from wmr_pymoo.output.rundir import RunFolder
    out = tmp_path / "o"
    _no_plan(monkeypatch)
    holder = RunFolder(out).lock()  # another run writing there
    try:
        assert main(["run", "app1", "--out", str(out), "--quiet"]) == 4
    finally:
        holder.unlock()
    err = capsys.readouterr().err
    assert "being written by another run" in err and len(err.strip().splitlines()) == 1


def _hold_lock(out, shared: bool):
    """A subprocess holding ``out``'s lock (shared: as export or animate do; else as a run does) until
    its stdin is closed."""
    take = f"RunFolder({str(out)!r}).lock_shared()" if shared else f"RunFolder({str(out)!r}).lock()"
    code = f"import sys; from wmr_pymoo.output.rundir import RunFolder; f = {take}; print('held', flush=True); sys.stdin.read(); f.unlock()"
    p = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "held"
    return p


def _release(p):
    p.stdin.close()
    assert p.wait(timeout=60) == 0


def _fake_run_folder(out):
    out.mkdir()
    (out / "summary.json").write_text("{}")  # a run's folder (the readers stop at the lock before reading it)


@pytest.mark.parametrize("command", [["export", "--format", "wheels"], ["animate"]])
def test_a_reader_refuses_a_folder_a_run_is_writing_in_one_line_exit_4(tmp_path, capsys, command):
    out = tmp_path / "o"
    _fake_run_folder(out)
    holder = _hold_lock(out, shared=False)  # a run writing there
    try:
        code = main([command[0], str(out), *command[1:]])
    finally:
        _release(holder)
    err = capsys.readouterr().err
    assert code == 4 and len(err.strip().splitlines()) == 1
    assert f"OUT_DIR: {out} is being written by a run" in err and "wait for the run to finish" in err


def test_a_run_refuses_a_folder_being_read_in_one_line_exit_4(tmp_path, monkeypatch, capsys):
    out = tmp_path / "o"
    _fake_run_folder(out)
    _no_plan(monkeypatch)
    readers = [_hold_lock(out, shared=True), _hold_lock(out, shared=True)]  # readers share the lock
    try:
        code = main(["run", "app1", "--out", str(out), "--quiet"])
    finally:
        for r in readers:
            _release(r)
    err = capsys.readouterr().err
    assert code == 4 and len(err.strip().splitlines()) == 1
    assert "is being read by another command (wmr-plan export or animate" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o"]  # the last reader removed the lock file


def test_export_and_animate_hold_the_lock_shared_while_they_read(tmp_path, monkeypatch):
    from wmr_pymoo.output import robot_formats
    from wmr_pymoo.output.rundir import FolderBusy, RunFolder
    out = tmp_path / "o"
    _fake_run_folder(out)
    seen = []

    def export(out_dir, *args, **kwargs):  # while exporting: another reader may come in, a run may not
        with pytest.raises(FolderBusy, match="being read by another command"):
            RunFolder(out).lock()
        seen.append(RunFolder(out, option="OUT_DIR").lock_shared())
        seen[-1].unlock()
        return out / "wheel_speeds_0.csv"

    monkeypatch.setattr(robot_formats, "export", export)
    assert main(["export", str(out), "--format", "wheels"]) == 0 and len(seen) == 1
    RunFolder(out).lock().unlock()  # free again once the export is done


WMR_PLAN = [sys.executable, "-m", "wmr_pymoo.cli"]


@pytest.mark.slow  # wmr-plan processes, one of them a run
def test_as_processes_a_reader_and_a_run_refuse_each_other_in_one_line_exit_4(tmp_path):
    """Both directions through the wmr-plan process itself: its exit status and its stderr."""
    out = tmp_path / "o"
    _fake_run_folder(out)
    holder = _hold_lock(out, shared=False)  # a run writing there
    try:
        r = subprocess.run(WMR_PLAN + ["export", str(out), "--format", "wheels"], capture_output=True, text=True,
                           timeout=120)
    finally:
        _release(holder)
    assert r.returncode == 4 and r.stdout == "" and len(r.stderr.strip().splitlines()) == 1
    assert r.stderr.startswith(f"wmr-plan: error: OUT_DIR: {out} is being written by a run")
    holder = _hold_lock(out, shared=True)  # export or animate reading there
    try:
        r = subprocess.run(WMR_PLAN + ["run", "app1", "--out", str(out), "--seed", "1"] + TINY, capture_output=True,
                           text=True, timeout=300)
    finally:
        _release(holder)
    assert r.returncode == 4 and len(r.stderr.strip().splitlines()) == 1
    assert f"--out: {out} is being read by another command (wmr-plan export or animate" in r.stderr
    assert sorted(p.name for p in out.iterdir()) == ["summary.json"]  # the run wrote nothing


def _fake_library(cache, name, size, used):
    p = cache / f"{name}-{'a' * 24}.so"
    p.write_bytes(b"\0" * size)
    os.utime(p, (used, used))
    return p


def test_cache_list_and_clear(tmp_path, monkeypatch, capsys):
    import time
    cache = tmp_path / "cache"
    cache.mkdir(mode=0o700)
    monkeypatch.setenv("WMR_PYMOO_CACHE", str(cache))
    monkeypatch.setenv("WMR_PYMOO_CACHE_MAX", "2M")
    old = _fake_library(cache, "derivatives", 1_500_000, 1e9)  # 2001-09-09
    new = _fake_library(cache, "kkt", 2_000, time.time())
    (cache / "notes.txt").write_text("mine")
    assert main(["cache", "list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == f"compile cache: {cache} (from WMR_PYMOO_CACHE)"
    assert new.name in lines[1] and "2.0 kB" in lines[1]  # the most recently used first
    assert old.name in lines[2] and "1.5 MB" in lines[2] and f"last used {time.strftime('%Y-%m-%d', time.localtime(1e9))}" in lines[2]
    assert lines[3].startswith("2 libraries, 1.5 MB of the 2.0 MB limit (WMR_PYMOO_CACHE_MAX)") and len(lines) == 4
    assert main(["cache", "clear"]) == 0
    assert capsys.readouterr().out.strip() == f"removed 2 cached libraries (1.5 MB) from {cache}"
    assert [p.name for p in cache.iterdir()] == ["notes.txt"]  # only the libraries go
    monkeypatch.delenv("WMR_PYMOO_CACHE_MAX")
    os.chmod(cache, 0o777)
    assert main(["cache", "list"]) == 0
    out = capsys.readouterr().out
    assert "not used: the folder is writable by group or others (mode 0777)" in out
    assert "0 libraries, 0 B of the 500.0 MB limit (default; set WMR_PYMOO_CACHE_MAX)" in out


@pytest.mark.slow  # a wmr-plan process per step
def test_wmr_plan_cache_as_a_process_lists_clears_and_refuses_a_missing_action(tmp_path):
    cache = tmp_path / "cache"
    cache.mkdir(mode=0o700)
    lib = _fake_library(cache, "derivatives", 1_234_567, 1e9)
    env = dict(os.environ, WMR_PYMOO_CACHE=str(cache), WMR_PYMOO_CACHE_MAX="100M")

    def wmr_plan(*args):
        return subprocess.run(WMR_PLAN + list(args), capture_output=True, text=True, env=env, timeout=120)

    r = wmr_plan("cache", "list")
    assert r.returncode == 0 and r.stderr == ""
    lines = r.stdout.splitlines()
    assert lines[0] == f"compile cache: {cache} (from WMR_PYMOO_CACHE)" and lib.name in lines[1] and "1.2 MB" in lines[1]
    assert lines[2].startswith("1 library, 1.2 MB of the 100.0 MB limit (WMR_PYMOO_CACHE_MAX)")
    r = wmr_plan("cache", "clear")
    assert r.returncode == 0 and r.stdout.strip() == f"removed 1 cached library (1.2 MB) from {cache}"
    assert not lib.exists()
    r = wmr_plan("cache", "list")
    assert r.returncode == 0 and r.stdout.splitlines()[-1].startswith("0 libraries, 0 B of the 100.0 MB limit")
    r = wmr_plan("cache")  # an action is required: argparse's usage error
    assert r.returncode == 2 and r.stderr.strip() == "wmr-plan: error: the following arguments are required: {list,clear}"
    env["WMR_PYMOO_CACHE_MAX"] = "a lot"
    r = wmr_plan("cache", "list")
    assert r.returncode == 2 and r.stdout == "" and len(r.stderr.strip().splitlines()) == 1
    assert r.stderr.startswith("wmr-plan: error: WMR_PYMOO_CACHE_MAX: ") and "'a lot'" in r.stderr


def test_cache_list_of_a_cache_not_made_yet_follows_xdg(tmp_path, monkeypatch, capsys):
    monkeypatch.delenv("WMR_PYMOO_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert main(["cache", "list"]) == 0
    out = capsys.readouterr().out
    assert f"compile cache: {tmp_path / 'wmr_pymoo'} (from XDG_CACHE_HOME)" in out and "nothing has been compiled" in out
    assert not (tmp_path / "wmr_pymoo").exists()  # listing creates nothing


@pytest.mark.parametrize("command", [["cache", "list"], ["cache", "clear"], ["run", "app1", "--quiet"]])
def test_a_bad_cache_limit_is_one_line_before_any_work(tmp_path, monkeypatch, capsys, command):
    _no_plan(monkeypatch)
    monkeypatch.setenv("WMR_PYMOO_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("WMR_PYMOO_CACHE_MAX", "lots")
    assert main(command + (["--out", str(tmp_path / "o")] if command[0] == "run" else [])) == 2
    err = capsys.readouterr().err
    assert err.startswith("wmr-plan: error: WMR_PYMOO_CACHE_MAX: ") and "'lots'" in err
    assert len(err.strip().splitlines()) == 1 and not (tmp_path / "cache").exists()


@pytest.mark.slow  # a planning run
def test_a_rerun_replaces_the_earlier_runs_files_as_one_set(tmp_path):
    out = tmp_path / "o"
    assert main(["run", "app1", "--out", str(out), "--seed", "1"] + TINY) == 0
    assert main(["animate", str(out), "--max-frames", "3"]) == 0  # made from the first run
    (out / "notes.txt").write_text("mine")
    (out / ".best-stale123.csv").write_text("temporary of a run killed by an older version")
    assert main(["run", "app1", "--out", str(out), "--seed", "2"] + TINY) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == ["best.csv", "front.csv", "front.png", "notes.txt", "path.png", "profiles.png", "scene.json",
                     "summary.json"]  # the old animation.gif and the temporary went with the old set
    assert json.loads((out / "summary.json").read_text())["seed"] == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o"]  # no staging, old or lock file beside it


INTERRUPTED_RUN = [sys.executable, "-m", "wmr_pymoo.cli", "run", "app1", "--pop", "40", "--gen", "100000",
                   "--refine", "none", "--export-samples", "100"]


def _interrupt_after(cmd, marker: str, cwd, delay: float = 0.0, timeout=120):
    """Start ``cmd``, send SIGINT ``delay`` s after a stdout line contains ``marker``; (returncode,
    stdout, stderr)."""
    import signal
    import time
    # Ctrl-C as in a terminal, also when the tests run as a background job (which ignores SIGINT)
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=cwd,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        lines = []
        for line in p.stdout:
            lines.append(line)
            if marker in line:
                time.sleep(delay)
                p.send_signal(signal.SIGINT)
                break
        out, err = p.communicate(timeout=timeout)
    finally:
        p.kill()
    return p.returncode, "".join(lines) + out, err


@pytest.mark.slow  # a planning run
def test_ctrl_c_in_the_search_saves_the_best_front_so_far_and_exits_130(tmp_path):
    out = tmp_path / "o"
    # Ctrl-C 2 s after the first progress row (generation 1); app1 has feasible paths by generation 15
    code, stdout, err = _interrupt_after(INTERRUPTED_RUN + ["--out", str(out)], "|", tmp_path, delay=2.0)
    assert code == 130 and "Traceback" not in err and "interrupted" in err
    s = json.loads((out / "summary.json").read_text())
    assert s["interrupted"] is True and s["interrupted_stage"] == "search"
    assert 1 <= s["generations_done"] < 100000
    assert s["n_eval"] == 40 * s["generations_done"]  # the generations it made, each of the whole population
    front = np.loadtxt(out / "front.csv", delimiter=",", skiprows=1, ndmin=2)
    best = np.loadtxt(out / "best.csv", delimiter=",", skiprows=1)
    assert s["feasible"] and len(front) == s["n_feasible"]
    assert best[-1, 0] == s["best"]["T"] == front[s["best_index"], 0]  # one consistent set
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o"]


def test_a_second_ctrl_c_aborts_without_saving(tmp_path, monkeypatch, capsys):
    import signal
    import wmr_pymoo.planner
    out = tmp_path / "o"

    def plan(*a, **k):  # the user presses Ctrl-C twice during the work
        os.kill(os.getpid(), signal.SIGINT)
        os.kill(os.getpid(), signal.SIGINT)
        raise AssertionError("the second Ctrl-C did not stop the run")
    monkeypatch.setattr(wmr_pymoo.planner, "plan", plan)
    before = signal.signal(signal.SIGINT, signal.default_int_handler)  # as in a terminal (not a background job)
    try:
        assert main(["run", "app1", "--out", str(out), "--quiet"]) == 130
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # Python's handler is back
    finally:
        signal.signal(signal.SIGINT, before)
    assert "Traceback" not in capsys.readouterr().err
    assert _tree(tmp_path) == []  # nothing saved, no staging or lock file


def test_ctrl_c_in_any_command_is_one_line_and_exit_130(monkeypatch, capsys):
    import wmr_pymoo.viz.files

    def draw(*a, **k):
        raise KeyboardInterrupt
    monkeypatch.setattr(wmr_pymoo.viz.files, "scene_figure", draw)
    assert main(["show", "app1"]) == 130
    assert capsys.readouterr().err.strip() == "wmr-plan: interrupted"


@pytest.mark.slow  # a planning run
def test_a_shipped_name_is_the_shipped_scenario_whatever_the_folder_holds(tmp_path, monkeypatch, capsys):
    from wmr_pymoo.world.scenario import SCENARIO_DIR, ScenarioError, list_scenarios, resolve_scenario
    monkeypatch.chdir(tmp_path)
    (tmp_path / "app1").mkdir()  # a folder named like a shipped scenario
    (tmp_path / "app2").write_text("not toml [")  # and a file
    assert main(["list"]) == 0
    assert [ln.split()[0] for ln in capsys.readouterr().out.splitlines()] == list_scenarios()
    assert resolve_scenario("app1") == SCENARIO_DIR / "app1.toml"
    assert resolve_scenario("app2") == SCENARIO_DIR / "app2.toml"
    assert resolve_scenario("./app2") == Path("./app2")  # a path says it is one
    with pytest.raises(ScenarioError, match="is a folder"):
        resolve_scenario("./app1")
    assert main(["run", "app1", "--out", "o"] + TINY) == 0
    assert json.loads((tmp_path / "o" / "summary.json").read_text())["scenario"] == "app1"


@pytest.mark.slow
def test_ctrl_c_in_the_refinement_keeps_what_was_refined(tmp_path):
    out = tmp_path / "o"
    # seed 2: with seed 1 (since a5599c6) the refinement at 7 samples per span drops both starts at its
    # dense check, and the front it would find is the search's
    cmd = [sys.executable, "-m", "wmr_pymoo.cli", "run", "app1", "--pop", "40", "--gen", "15", "--refine", "full",
           "--refine-starts", "1", "--refine-points", "6", "--refine-samples", "7", "--export-samples", "100",
           "--seed", "2", "--out", str(out)]
    code, stdout, err = _interrupt_after(cmd, "refine: fastest from", tmp_path)  # after the first refined point
    assert code == 130 and "Traceback" not in err
    s = json.loads((out / "summary.json").read_text())
    assert s["interrupted"] is True and s["interrupted_stage"] == "refinement" and s["generations_done"] == 15
    refine = s["stages"]["refine"]
    assert refine["interrupted"] is True and refine["n_found"] >= 1
    assert refine["options"]["m"] == 7 and refine["options"]["points"] == 6  # the options given, recorded
    assert s["front_layout"]["kind"] == "piecewise"  # the refined front, not the search's
    front = np.loadtxt(out / "front.csv", delimiter=",", skiprows=1, ndmin=2)
    # the final front is the refined points found before the stop that passed the dense re-check
    assert len(front) == s["refine"]["n_front"] - s["refine"]["n_dropped_by_verification"] >= 1
    assert all(row in refine["front"] for row in front[:, :2].tolist())
    assert s["verification"]["feasible"] is True


def test_plan_with_the_adaptive_hmode_records_its_settings():
    # what `wmr-plan run --algorithm hmode-adaptive` runs: summary.json names the Adaptation it ran with
    import dataclasses
    from wmr_pymoo import plan
    from wmr_pymoo.operators.adaptation import Adaptation

    res = plan("app1", algorithm="hmode-adaptive", pop_size=20, n_gen=3, refine="none")
    settings = res.summary["settings"]
    assert settings["adaptive"] == dataclasses.asdict(Adaptation()) and settings["variants"][0] == "rand/1"
