"""The benchmark suite: suite, statistics, runs, report, and resume after SIGKILL."""
import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from wmr_pymoo.experiments.benchmark.command import run_benchmark
from wmr_pymoo.experiments.benchmark.runner import load_result, pending_runs, run_grid, run_one
from wmr_pymoo.experiments.benchmark.suite import (ALGORITHMS, PROBLEMS, RunSpec, applicable, build_grid, make_algorithm,
                                       parse_list, termination)

# Dask clusters (LocalCluster worker processes): one such module at a time, on one xdist worker
pytestmark = pytest.mark.xdist_group("dask")


def test_suite_contents():
    assert {"hmode", "hmode-adaptive", "mode", "nsga2_paper", "nsga2", "nsga3", "unsga3", "smsemoa", "agemoea", "agemoea2",
            "spea2", "ctaea", "rvea", "moead", "gde3"} == set(ALGORITHMS)
    assert {"app1", "app2", "app3", "app4", "app5", "zdt1", "zdt2", "zdt3", "zdt4", "zdt6", "dtlz2", "bnh",
            "srn", "mw1", "c1dtlz1"} == set(PROBLEMS)


def test_moead_and_rvea_run_on_constrained_problems_through_the_penalty():
    # they were skipped there ("does not support any constraints"); the registry now wraps them in
    # pymoo's ConstraintsAsPenalty (tests/algorithms/test_registry.py checks their results)
    from wmr_pymoo.algorithms.penalty import PenaltyConstraints
    for a in ("moead", "rvea"):
        assert isinstance(make_algorithm(a, "bnh"), PenaltyConstraints)
        assert applicable(a, "bnh") == applicable(a, "app1") == (True, "")
    runs, skipped = build_grid(["zdt1", "bnh", "app1"], ["hmode", "moead", "rvea"], [1, 2], 500)
    assert skipped == [] and len(runs) == 2 * 3 * 3
    assert [r.seed for r in runs] == sorted(r.seed for r in runs)  # seed-major order


def test_parse_list():
    assert parse_list("ZDT1, app2", tuple(PROBLEMS), "problems") == ("zdt1", "app2")
    assert parse_list("all", ("a", "b"), "x") == ("a", "b")
    with pytest.raises(ValueError, match="'nope'"):
        parse_list("zdt1,nope", tuple(PROBLEMS), "problems")


def test_every_algorithm_constructs():
    for a in ALGORITHMS:
        if applicable(a, "zdt1")[0]:
            assert make_algorithm(a, "zdt1") is not None
    assert termination("rvea", 1000) == ("n_gen", 10)
    assert termination("nsga2", 1000) == ("n_eval", 1000)


def test_run_one_record():
    rec = run_one(RunSpec("zdt1", "hmode", 1, 300))
    assert rec["n_eval"] == 300 and len(rec["history"]) == 3
    assert [h["n_eval"] for h in rec["history"]] == [100, 200, 300]
    F = np.asarray(rec["front_F"])
    assert F.shape[1] == 2 and rec["n_front"] == len(F) > 0
    assert 0 < rec["rni"] <= 1 and rec["feasible_fraction"] == 1.0
    again = run_one(RunSpec("zdt1", "hmode", 1, 300))
    assert np.array_equal(again["front_F"], rec["front_F"])  # seeded: reproducible
    assert run_one(RunSpec("zdt1", "rvea", 1, 300))["n_eval"] == 300  # equal budget for RVEA too


@pytest.mark.slow  # a grid of planning runs
def test_serial_grid_and_report(tmp_path):
    counts = run_benchmark(problems="app2,bnh", algorithms="hmode,nsga2,moead", seeds=2, budget=200, workers=0,
                           out=tmp_path, progress=False, command="test")
    assert counts["ran"] == 12 and not counts["failed"]  # moead too: on ConstraintsAsPenalty
    text = (tmp_path / "REPORT.md").read_text()
    for s in ("## HMODE against each algorithm", "## Average rank", "### app2", "### bnh",
              "| MOEA/D |", "convergence_hv.png", "boxplot_hv.png"):
        assert s in text, s
    assert (tmp_path / "reference_fronts" / "app2.csv").exists()
    info = json.loads((tmp_path / "reference_fronts" / "app2.json").read_text())
    assert info["n_runs"] == 6 and info["seeds"] == [1, 2]
    lines = (tmp_path / "runs_summary.csv").read_text().splitlines()
    assert len(lines) == 1 + 12
    for f in ("convergence_hv.png", "boxplot_hv.png", "boxplot_igd_plus.png"):
        assert (tmp_path / "figures" / f).stat().st_size > 1000
    analysis = json.loads((tmp_path / "analysis.json").read_text())["analysis"]
    hv = analysis["problems"]["bnh"]["algorithms"]["hmode"]["hv"]
    assert len(hv) == 2 and all(0 < h <= 1.21 for h in hv)
    # rerun: nothing to do
    assert run_benchmark(problems="app2,bnh", algorithms="hmode,nsga2,moead", seeds=2, budget=200, workers=0,
                         out=tmp_path, progress=False, report=False)["ran"] == 0


def test_invalid_or_partial_files_are_rerun(tmp_path):
    runs, _ = build_grid(["zdt1"], ["hmode"], [1, 2], 200)
    run_grid(runs[:1], tmp_path, workers=0, progress=False)
    p2 = tmp_path / runs[1].relpath
    p2.parent.mkdir(parents=True, exist_ok=True)
    p2.write_text('{"version": 1, "front_F": [[0.1, ')  # a torn write (cannot happen with write_json)
    stale = p2.parent / ".seed002.json-abc123"
    stale.write_text("partial")
    todo, done = pending_runs(runs, tmp_path)
    assert todo == runs[1:] and done == runs[:1]
    counts = run_grid(runs, tmp_path, workers=0, progress=False)
    assert counts["ran"] == 1 and not stale.exists() and load_result(p2) is not None


def _result_files(runs_dir: Path):
    return sorted(runs_dir.rglob("seed*.json"))


@pytest.mark.slow
def test_sigkill_mid_run_then_resume(tmp_path):
    """Kill a tiny Dask benchmark with SIGKILL while it runs; the rerun completes it, losing nothing."""
    out = tmp_path / "bench"
    args = [sys.executable, "-m", "wmr_pymoo.experiments.benchmark", "--problems", "zdt1,bnh", "--algorithms", "hmode,nsga2",
            "--seeds", "3", "--budget", "1500", "--workers", "1", "--out", str(out), "--no-report"]
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
                            start_new_session=True)
    runs_dir = out / "runs"
    try:
        deadline = time.monotonic() + 60
        while len(_result_files(runs_dir)) < 3 and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.05)
        n_before_kill = len(_result_files(runs_dir))
        assert proc.poll() is None, "the benchmark finished before it could be killed"
        os.killpg(proc.pid, signal.SIGKILL)  # the client and its Dask scheduler and worker processes
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    files = _result_files(runs_dir)
    assert 3 <= n_before_kill <= len(files) < 12
    before = {f: f.read_bytes() for f in files}
    for f in files:
        assert load_result(f) is not None, f"{f} is not a complete result"
    # resumed serially (--workers 0: the same runner and files, without starting a second cluster)
    resume = [("0" if a == "1" and args[i - 1] == "--workers" else a) for i, a in enumerate(args)]
    r = subprocess.run(resume, capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    assert f"{len(files)} already done" in r.stderr
    after = _result_files(runs_dir)
    assert len(after) == 12  # 2 problems x 2 algorithms x 3 seeds
    for f, data in before.items():
        assert f.read_bytes() == data  # finished runs were not redone or touched
    assert all(load_result(f) is not None for f in after)
    assert not [p for p in runs_dir.rglob(".*") if p.is_file()]  # no temporary files left
    # a resumed run equals a run made from scratch (seeded)
    some = load_result(after[-1])
    spec = RunSpec(**some["spec"])
    assert np.array_equal(run_one(spec)["front_F"], some["front_F"])


def test_failed_run_is_recorded_and_retried(tmp_path):
    from wmr_pymoo.experiments.benchmark.runner import error_path

    bad = RunSpec("zdt1", "no-such-algorithm", 1, 200)
    counts = run_grid([bad], tmp_path, workers=0, progress=False)
    assert len(counts["failed"]) == 1 and "no-such-algorithm" in counts["failed"][0][1]
    assert "no-such-algorithm" in json.loads(error_path(tmp_path, bad).read_text())["error"]
    assert pending_runs([bad], tmp_path)[0] == [bad]  # tried again next time


def test_cli_benchmark(tmp_path, capsys):
    from wmr_pymoo.cli import main

    rc = main(["benchmark", "--problems", "zdt1", "--algorithms", "hmode,gde3", "--seeds", "1", "--budget", "200",
               "--workers", "0", "--out", str(tmp_path), "--quiet"])
    assert rc == 0 and (tmp_path / "REPORT.md").exists()
    assert len(list((tmp_path / "runs").rglob("seed001.json"))) == 2
    assert main(["benchmark", "--problems", "zdt1,nope", "--out", str(tmp_path)]) == 2
    assert "unknown 'nope'" in capsys.readouterr().err
    assert main(["benchmark", "--budget", "10", "--out", str(tmp_path)]) == 2


def test_scaling_section_states_each_bar_from_the_figures():
    from wmr_pymoo.experiments.benchmark.report import scaling_section

    rows = lambda c1000: {"10": {"evals_per_s": 1e4, "us_per_eval": 100.0, "cost_vs_10": 1.0},  # noqa: E731
                          "1000": {"evals_per_s": 1e6 / (100.0 * c1000), "us_per_eval": 100.0 * c1000,
                                   "cost_vs_10": c1000}}
    sc = {"command": "x", "cpu_count": 2, "pop": 100,
          "eval": {"app3": {"n_obstacles": 9, "evals_per_s": 9999.0, "clearance_share": 0.4}},
          "obstacles": {"worst": rows(2.99), "per_obstacle": rows(3.01)},
          "dask": {"grid_wall_s_1_workers": 10.0, "grid_wall_s_2_workers": 5.5, "grid_speedup": 10.0 / 5.5,
                   "population": [{"clearance": "worst", "n_samples": 100, "pop": 100, "serial_s": 0.3,
                                   "dask2_s": 0.2, "speedup": 1.5}]}}
    text = "\n".join(scaling_section(sc))
    assert "the 10,000/s bar is **missed**" in text  # 9,999 < 10,000
    assert "`worst`: 1,000 obstacles cost 2.99× the 10-obstacle scene: the 3× bar is **met**" in text
    assert "`per_obstacle`: 1,000 obstacles cost 3.01× the 10-obstacle scene: the 3× bar is **missed**" in text
    assert "speed-up 1.82×" in text and "| `worst` | 100 | 100 | 0.300 | 0.200 | 1.50× |" in text


def test_the_pair_comparison_tests_each_problem_and_corrects_within_each_family():
    # the adaptive HMODE against NSGA-II: apps and standard problems are separate Holm families.
    # 11 seeds completely separated from 11: the rank-sum statistic is (rank sum - n (2n + 1) / 2) /
    # sqrt(n n (2n + 1) / 12), its two-sided p erfc(z / sqrt 2) (the normal law), by hand here
    from math import erfc, sqrt

    from wmr_pymoo.experiments.benchmark.analysis import pair_comparison

    lo, hi = list(np.linspace(0.1, 0.2, 11)), list(np.linspace(0.5, 0.6, 11))
    hv = {"app1": {"hmode-adaptive": hi, "nsga2": lo},       # better
          "app2": {"hmode-adaptive": lo, "nsga2": hi},       # worse
          "app3": {"hmode-adaptive": hi, "nsga2": hi},       # the same values: p = 1
          "zdt1": {"hmode-adaptive": hi, "nsga2": lo},
          "zdt2": {"nsga2": lo}}                             # one side missing: not compared
    rows = pair_comparison(hv)
    n = 11
    z = (sum(range(n + 1, 2 * n + 1)) - n * (2 * n + 1) / 2) / sqrt(n * n * (2 * n + 1) / 12)
    p = erfc(z / sqrt(2))
    assert set(rows) == {"app1", "app2", "app3", "zdt1"}
    assert rows["app1"]["p"] == pytest.approx(p, rel=1e-12) and rows["app2"]["p"] == pytest.approx(p, rel=1e-12)
    assert rows["app3"]["p"] == 1.0
    # Holm over the three apps: the two smallest p times 3 and 2, the running maximum
    assert rows["app1"]["p_holm"] == pytest.approx(3 * p) and rows["app2"]["p_holm"] == pytest.approx(3 * p)
    assert rows["app3"]["p_holm"] == 1.0
    assert rows["zdt1"]["p_holm"] == pytest.approx(p)  # alone in its family
    assert [rows[k]["verdict"] for k in ("app1", "app2", "app3", "zdt1")] == ["win", "loss", "tie", "win"]
    assert rows["app1"]["ratio"] == pytest.approx(np.median(hi) / np.median(lo))
    assert rows["zdt1"]["family"] == "standard" and rows["app1"]["family"] == "apps"
