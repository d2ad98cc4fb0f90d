"""Bad values through ``plan()`` and ``wmr-plan``: refused before any work, exit 2, one line on stderr that
names the option or parameter (issue 13, items 9-14; the README's exit-code promise)."""
import subprocess
import sys

import pytest

from wmr_pymoo.cli import main
from wmr_pymoo.planner import plan


@pytest.mark.parametrize("kw,text", [
    (dict(seed=1.5), r"^seed: expected an integer in \[0, 9223372036854775807\] \(got 1.5\)"),
    (dict(seed=-1), r"^seed: expected an integer in \[0, "),
    (dict(pop_size=100_000), r"^pop_size: too large: .* would need 298.0 GiB of memory"),
    # the model takes 4 segments x 250,001 samples (m rounded to odd for Simpson): 1,000,004
    (dict(n_samples=10 ** 6), r"^n_samples: too large: evaluating 100 trajectories of 1000004 samples .*\(got 1000000\)"),
    (dict(refine=["full"]), r"^refine: expected one of none, retime, full, got \['full'\]"),
])
def test_plan_refuses_before_any_work(kw, text):
    with pytest.raises(ValueError, match=text):
        plan("app1", n_gen=1, **kw)


@pytest.mark.parametrize("argv,key", [
    (["run", "app1", "--seed", "-1"], "--seed: expected an integer in [0, "),
    (["run", "app1", "--pop", "100000"], "--pop: too large: "),
    (["run", "app1", "--samples", "1000000"], "--samples: too large: "),
    (["run", "app1", "--export-samples", "10000000"], "--export-samples: too large: "),
    (["animate", "nowhere", "--fps", "nan"], "--fps: expected a finite number (got nan)"),
    (["animate", "nowhere", "--fps", "1e308"], "--fps: expected a number in (0, 1000] frames/s (got 1e+308)"),
    (["export", "nowhere", "--format", "wheels", "--rate", "inf"], "--rate: expected a finite number (got inf)"),
    (["export", "nowhere", "--format", "wheels", "--index", "-2"], "--index: expected an integer >= 0 (got -2)"),
])
def test_cli_options_out_of_range_exit_2_with_one_line(argv, key, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"wmr-plan: error: {key}") and err.count("\n") == 1, err


def test_benchmark_report_only_without_results(tmp_path, capsys):
    # before: "number sections must be larger than 0." after the not-run notes
    assert main(["benchmark", "--report-only", "--out", str(tmp_path / "b")]) == 2
    err = capsys.readouterr().err
    assert err == (f"wmr-plan: error: --report-only: no result files of this grid in {tmp_path / 'b' / 'runs'} "
                   "(run 'wmr-plan benchmark' without --report-only first, or give --runs)\n")


def test_extreme_robot_value_in_a_file_gives_exactly_one_line(tmp_path):
    # before: tau_max = 1e308 ran, wrote half the files, printed matplotlib overflow warnings and ended
    # with "arange: cannot compute length"
    from wmr_pymoo.world.scenario import SCENARIO_DIR
    path = tmp_path / "strong.toml"
    text = (SCENARIO_DIR / "app1.toml").read_text()
    assert text.count('\npreset = "paper"') == 1
    path.write_text(text.replace('\npreset = "paper"', '\npreset = "paper"\ntau_max = 1e308'))
    r = subprocess.run([sys.executable, "-m", "wmr_pymoo.cli", "run", str(path), "--out", str(tmp_path / "o"),
                        "--gen", "1", "--pop", "10", "--quiet", "--refine", "none"], capture_output=True, text=True)
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr == (f"wmr-plan: error: {path}: robot.tau_max: expected a number in [1e-06, 1e+06] N*m "
                        "(got 1e+308)\n")
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("argv,key", [
    (["run", "app1", "--refine-points", "1000000000"], "--refine-points: expected an integer in [1, 10000]"),
    (["run", "app1", "--refine-starts", "1000000"], "--refine-starts: expected an integer in [1, 1000]"),
    (["run", "app1", "--refine-samples", "1001"], "--refine-samples: expected an integer in [5, 101]"),
    (["run", "app1", "--refine-samples", "3"], "--refine-samples: expected an integer in [5, 101]"),
    (["run", "app1", "--refine-samples", "10"], "--refine-samples: expected an odd integer (got 10)"),
    (["run", "app1", "--refine-fill", "1e-9"], "--refine-fill: expected 0 (no copies) or a number in [0.001, 1] (got 1e-09)"),
    (["run", "app1", "--refine-fill", "-0.5"], "--refine-fill: expected a number in [0, 1] (got -0.5)"),
    (["run", "app1", "--refine-fill", "nan"], "--refine-fill: expected a finite number (got nan)"),
    (["animate", "nowhere", "--max-frames", "1000000000"], "--max-frames: expected an integer in [1, 10000]"),
    (["reproduce", "--workers", "1000000"], "--workers: expected an integer in [0, 1024]"),
    (["benchmark", "--workers", "1000000"], "--workers: expected an integer in [0, 1024]"),
])
def test_work_size_options_are_bounded(argv, key, capsys):
    # siblings of the memory cases: 10^9 sweep times alone are 8 GB, 10^6 workers are processes
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"wmr-plan: error: {key}") and err.count("\n") == 1, err


@pytest.mark.parametrize("edge,start,key", [
    ('workspace_edge = "walls"', "[30.0, 40.0]", "workspace_edge: expected 'wall' or 'open' (got 'walls')"),
    ("", "[5.0, 40.0]", "start: the robot footprint (radius 0.16 m) crosses the workspace's edge, a wall"),
])
def test_a_footprint_through_the_wall_or_a_bad_edge_exits_2_with_one_line(tmp_path, capsys, edge, start, key):
    # app1 without its open edge (so the default, a wall) and its start 5 cm from the workspace's left
    # edge: the paper robot's 16 cm footprint crosses it; or a misspelt edge
    from wmr_pymoo.world.scenario import SCENARIO_DIR
    text = (SCENARIO_DIR / "app1.toml").read_text()
    assert text.count('\nworkspace_edge = "open"') == 1 and text.count("start = [30.0, 40.0]") == 1
    text = text.replace('\nworkspace_edge = "open"', f"\n{edge}").replace("start = [30.0, 40.0]", f"start = {start}")
    path = tmp_path / "edge.toml"
    path.write_text(text)
    assert main(["run", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"wmr-plan: error: {path}: {key}") and err.count("\n") == 1, err
    assert not (tmp_path / "o").exists()
