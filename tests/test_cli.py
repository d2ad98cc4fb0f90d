"""wmr-plan end to end: every file written with the documented schema; infeasible runs exit 3."""
import csv
import json
import subprocess
import sys

import numpy as np
import pytest

from wmr_pymoo.cli import main


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    code = main(["run", "app1", "--pop", "40", "--gen", "30", "--seed", "1", "--out", str(out),
                 "--export-samples", "300", "--quiet", "--refine", "none"])
    return code, out


def test_run_writes_every_file(run_dir):
    code, out = run_dir
    assert code == 0
    for name in ("scene.json", "front.csv", "best.csv", "summary.json", "path.png", "front.png", "profiles.png"):
        assert (out / name).stat().st_size > 0, name
    assert not list(out.glob(".*"))  # no temporary files left behind


def test_scene_json_schema(run_dir):
    scene = json.loads((run_dir[1] / "scene.json").read_text())
    assert set(scene) == {"name", "robot", "limits", "start", "goal", "goal_velocity", "obstacles"}
    assert set(scene["robot"]) == {"mass", "wheel_radius", "half_track", "inertia", "tau_max", "radius"}
    assert set(scene["limits"]) == {"v_max", "a_max", "j_max"}
    assert scene["start"] == [0.3, 0.4]  # 30 cm, 40 cm in SI
    for ob in scene["obstacles"]:
        assert ob["kind"] == "polygon" and set(ob) == {"name", "kind", "vertices", "velocity"}
        v = np.array(ob["vertices"])
        assert 0.5 * np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]) > 0  # CCW


def test_best_csv_is_the_compromise_at_full_precision(run_dir):
    out = run_dir[1]
    summary = json.loads((out / "summary.json").read_text())
    rows = list(csv.reader((out / "best.csv").open()))
    assert rows[0] == ["t", "x", "y", "theta", "v", "omega", "a", "jerk", "tau_r", "tau_l", "clearance"]
    data = np.array(rows[1:], dtype=float)
    assert len(data) == 300
    assert data[-1, 0] == summary["best"]["T"]  # the float round-trips exactly
    assert np.all(np.diff(data[:, 0]) > 0) and np.all(data[:, -1] >= 0)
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


def test_infeasible_run_exits_3_and_exports_least_violating(tmp_path):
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


def test_animate_a_finished_run(run_dir, tmp_path):
    from PIL import Image

    from wmr_pymoo.viz.animation import animation_frames
    from wmr_pymoo.problems.trajectory import TrajectorySamples
    out = run_dir[1]
    gif = tmp_path / "a.gif"
    assert main(["animate", str(out), "--output", str(gif), "--fps", "0.5", "--max-frames", "15"]) == 0
    s = TrajectorySamples.from_table(np.loadtxt(out / "best.csv", delimiter=",", skiprows=1))
    assert Image.open(gif).n_frames == len(animation_frames(s, 0.5, 15))


def test_animate_missing_run_is_a_clear_error(tmp_path, capsys):
    assert main(["animate", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "scene.json" in err and len(err.strip().splitlines()) == 1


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


def test_run_progress_is_the_verbose_table(tmp_path, capsys):
    # the rows of pymoo's progress table (and min T) at generation 1, every n_gen // 10-th and the last
    assert main(["run", "app4", "--pop", "20", "--gen", "20", "--out", str(tmp_path), "--export-samples", "50",
                 "--refine", "none"]) in (0, 3)
    table = [ln for ln in capsys.readouterr().out.splitlines() if "|" in ln]
    assert [c.strip() for c in table[0].split("|")][-1] == "min T"
    assert [int(ln.split("|")[0]) for ln in table[1:]] == [1] + list(range(2, 21, 2))


def test_run_options_come_from_the_registry():
    from wmr_pymoo.algorithms.presets import PAPER_N_GEN, PAPER_POP_SIZE
    from wmr_pymoo.algorithms.registry import PRESETS
    from wmr_pymoo.cli import build_parser
    run = build_parser()._subparsers._group_actions[0].choices["run"]
    opts = {a.dest: a for a in run._actions}
    assert opts["algorithm"].choices == list(PRESETS)
    assert (opts["pop"].default, opts["gen"].default) == (PAPER_POP_SIZE, PAPER_N_GEN)
