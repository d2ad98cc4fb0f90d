"""HMODE(adaptive=True) as a pymoo algorithm: the paper preset unchanged against the code before the
adaptive HMODE (run from git in a subprocess), reproducible runs, island sizes and archive within
their bounds every generation, the registry name and the problem's own sampling.  The kernels are
tested in tests/operators/test_adaptation.py."""
import copy
import os
from pathlib import Path
import subprocess
import sys
import tarfile
import io

import numpy as np
import pytest
from pymoo.core.callback import Callback
from pymoo.optimize import minimize
from pymoo.problems import get_problem

from wmr_pymoo import WMRProblem
from wmr_pymoo.algorithms import HMODE, hmode_paper
from wmr_pymoo.algorithms.hmode import rejected_order
from wmr_pymoo.algorithms.registry import make_algorithm
from wmr_pymoo.operators.adaptation import Adaptation
from wmr_pymoo.operators.sampling import CorridorSampling
from wmr_pymoo.operators.time_scaling import fastest_scale, time_structure

#: The last commit before the adaptive HMODE (main at 8e61dca): its HMODE is the reference of the
#: paper preset.
BEFORE_ADAPTIVE = "8e61dca8b12c73e714ccf87211591070e1d9fc8f"
REPO = Path(__file__).resolve().parents[2]

# the same runs here and in the old code: paper preset, a small population, a WMR problem and a
# standard one (re-draws and bounce-back both happen on ZDT1 whose optimum is on the bounds)
RUNS = """
import sys, numpy as np
from pymoo.optimize import minimize
from pymoo.problems import get_problem
from wmr_pymoo import WMRProblem
from wmr_pymoo.algorithms import hmode_paper
out = []
for problem, n_gen, seed in ((get_problem("zdt1"), 15, 3), (WMRProblem("app1"), 3, 5)):
    out.append(minimize(problem, hmode_paper(pop_size=20), ("n_gen", n_gen), seed=seed).pop.get("X"))
np.savez(sys.argv[1], *out)
"""


def _old_package(tmp_path, commit=BEFORE_ADAPTIVE):
    try:
        blob = subprocess.run(["git", "-C", str(REPO), "archive", commit, "wmr_pymoo"],
                              check=True, capture_output=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip(f"git or commit {commit[:7]} not available")
    with tarfile.open(fileobj=io.BytesIO(blob)) as tar:
        tar.extractall(tmp_path / "old", filter="data")
    return tmp_path / "old"


def _runs_here(tmp_path, script, name="new"):
    """Final populations of ``script`` run in this process: the code under test."""
    sys_argv = sys.argv
    try:
        sys.argv = ["runs", str(tmp_path / f"{name}.npz")]
        exec(compile(script, "runs", "exec"), {"__name__": "runs"})
    finally:
        sys.argv = sys_argv
    return np.load(tmp_path / f"{name}.npz")


def _same_runs(tmp_path, commit, old_script, new_script):
    """Final populations of ``old_script`` under the package of ``commit`` (subprocess) and ``new_script`` here."""
    old = _old_package(tmp_path, commit)
    env = dict(os.environ, PYTHONPATH=str(old))
    subprocess.run([sys.executable, "-c", old_script, str(tmp_path / "old.npz")], check=True, env=env, cwd=tmp_path)
    return np.load(tmp_path / "old.npz"), _runs_here(tmp_path, new_script)


#: main before the adaptive HMODE's sixth (SBX) island: its adaptive HMODE is what
#: ``Adaptation(sbx_island=False)`` must still be.
BEFORE_SBX_ISLAND = "9c7c7ca"
ADAPTIVE_RUNS = """
import sys, numpy as np
from pymoo.optimize import minimize
from pymoo.problems import get_problem
from wmr_pymoo.algorithms import HMODE
from wmr_pymoo.operators.adaptation import Adaptation
out = [minimize(get_problem("zdt1"), HMODE(pop_size=20, adaptive=ADAPTIVE), ("n_gen", 15), seed=3).pop.get("X")]
np.savez(sys.argv[1], *out)
"""


#: The settings of the adaptive HMODE before the multiplicative island qualities (main at 4a04ece).
SMOOTH = 'quality_rule="smooth", island_floor=0.05'
BEFORE_MULTIPLICATIVE = "4a04ece"


@pytest.mark.slow  # about 3 s: a fresh interpreter imports the old package
@pytest.mark.parametrize("commit, settings", [
    (BEFORE_SBX_ISLAND, f"Adaptation(sbx_island=False, {SMOOTH})"),  # before the sixth (SBX) island
    (BEFORE_MULTIPLICATIVE, f"Adaptation({SMOOTH})"),  # before the multiplicative island qualities
], ids=["sbx_island", "multiplicative"])
def test_the_adaptive_hmode_before_a_change_is_the_setting_that_turns_it_off(tmp_path, commit, settings):
    old, new = _same_runs(tmp_path, commit, ADAPTIVE_RUNS.replace("ADAPTIVE", "True"),
                          ADAPTIVE_RUNS.replace("ADAPTIVE", settings))
    np.testing.assert_array_equal(old["arr_0"], new["arr_0"])  # bit for bit
    default = _runs_here(tmp_path, ADAPTIVE_RUNS.replace("ADAPTIVE", "True"), "default")
    assert not np.array_equal(old["arr_0"], default["arr_0"])  # with the change (the default) the run differs


@pytest.mark.slow  # about 3 s: a fresh interpreter imports the old package
def test_paper_preset_is_identical_to_the_code_before_the_adaptive_hmode(tmp_path):
    old = _old_package(tmp_path)
    env = dict(os.environ, PYTHONPATH=str(old))
    subprocess.run([sys.executable, "-c", RUNS, str(tmp_path / "old.npz")], check=True, env=env, cwd=tmp_path)
    sys_argv = sys.argv
    try:  # the same script in this process: the code under test
        sys.argv = ["runs", str(tmp_path / "new.npz")]
        exec(compile(RUNS, "runs", "exec"), {"__name__": "runs"})
    finally:
        sys.argv = sys_argv
    a, b = np.load(tmp_path / "old.npz"), np.load(tmp_path / "new.npz")
    assert len(a.files) == len(b.files) == 2
    for k in a.files:
        np.testing.assert_array_equal(a[k], b[k])  # bit for bit


class _Record(Callback):
    def notify(self, algorithm):
        st = algorithm.mating.state
        self.data.setdefault("sizes", []).append(np.array(algorithm.data.get("island_sizes", [])))
        self.data.setdefault("archive", []).append(0 if st is None else len(st.archive))


def test_adaptive_runs_keep_island_sizes_and_archive_in_bounds():
    cb = _Record()
    algo = HMODE(pop_size=40, adaptive=Adaptation(archive_rate=0.5, island_floor=0.1))
    res = minimize(get_problem("zdt1"), algo, ("n_gen", 25), seed=2, callback=cb)
    sizes = [s for s in cb.data["sizes"] if len(s)]
    assert len(sizes) == 24  # every generation after the initial one
    assert all(s.sum() == 40 and s.min() >= 4 and len(s) == 6 for s in sizes)  # floor round(0.1 * 40); 5 DE + SBX
    assert len({tuple(s) for s in sizes}) > 1  # the sizes do move
    assert max(cb.data["archive"]) == 20  # archive_rate 0.5 x 40, reached: 40 parents per generation compete
    st = res.algorithm.mating.state
    assert np.all((st.M_CR >= 0) & (st.M_CR <= 1)) and np.all((st.M_F >= 0) & (st.M_F <= 1))
    assert not np.all(st.M_CR == 0.5)  # memories were written


def test_adaptive_runs_are_reproducible_and_resume_from_a_copy():
    p = get_problem("zdt2")
    a = minimize(p, HMODE(pop_size=30, adaptive=True), ("n_gen", 12), seed=7).pop.get("X")
    b = minimize(p, HMODE(pop_size=30, adaptive=True), ("n_gen", 12), seed=7).pop.get("X")
    np.testing.assert_array_equal(a, b)
    algo = HMODE(pop_size=30, adaptive=True)
    algo.setup(p, termination=("n_gen", 12), seed=7)
    for _ in range(6):
        algo.next()
    twin = copy.deepcopy(algo)  # memories, qualities, archive and the Generator travel with it
    while algo.has_next():
        algo.next()
    while twin.has_next():
        twin.next()
    np.testing.assert_array_equal(algo.pop.get("X"), twin.pop.get("X"))
    np.testing.assert_array_equal(algo.pop.get("X"), a)


def test_adaptive_on_a_wmr_problem_starts_from_its_corridor_sampling_and_is_in_the_registry():
    algo = make_algorithm("hmode-adaptive", 20)
    assert isinstance(algo, HMODE) and isinstance(algo.adaptive, Adaptation)
    a = minimize(WMRProblem("app2"), algo, ("n_gen", 2), seed=4).pop.get("X")
    b = minimize(WMRProblem("app2"), HMODE(pop_size=20, adaptive=True, sampling=CorridorSampling()), ("n_gen", 2),
                 seed=4).pop.get("X")
    np.testing.assert_array_equal(a, b)


def test_adaptive_arguments_are_checked():
    with pytest.raises(ValueError, match="adaptive must be True, False or an Adaptation, got adaptive='yes'"):
        HMODE(adaptive="yes")
    with pytest.raises(ValueError, match="node_assignment must be 'random' with adaptive=True"):
        HMODE(adaptive=True, node_assignment="sorted")
    assert HMODE().adaptive is False and hmode_paper().adaptive is False


#: main before the time-scaling island: its adaptive HMODE is ``Adaptation(time_scaling=0)`` on a WMR
#: problem, and the default on a problem without durations (ZDT1: no island, the same random stream).
BEFORE_TIME_SCALING = "0f0cb7e"
WMR_ADAPTIVE_RUNS = """
import sys, numpy as np
from pymoo.optimize import minimize
from pymoo.problems import get_problem
from wmr_pymoo import WMRProblem
from wmr_pymoo.algorithms import HMODE
from wmr_pymoo.operators.adaptation import Adaptation
out = [minimize(WMRProblem("app1"), HMODE(pop_size=20, adaptive=ADAPTIVE), ("n_gen", 4), seed=5).pop.get("X"),
       minimize(get_problem("zdt1"), HMODE(pop_size=20, adaptive=True), ("n_gen", 8), seed=3).pop.get("X")]
np.savez(sys.argv[1], *out)
"""


@pytest.mark.slow  # about 3 s: a fresh interpreter imports the old package
def test_time_scaling_off_is_the_adaptive_hmode_before_it(tmp_path):
    old, new = _same_runs(tmp_path, BEFORE_TIME_SCALING, WMR_ADAPTIVE_RUNS.replace("ADAPTIVE", "True"),
                          WMR_ADAPTIVE_RUNS.replace("ADAPTIVE", "Adaptation(time_scaling=0)"))
    for k in old.files:
        np.testing.assert_array_equal(old[k], new[k])  # bit for bit, app1 and ZDT1
    default = _runs_here(tmp_path, WMR_ADAPTIVE_RUNS.replace("ADAPTIVE", "True"), "default")
    assert not np.array_equal(old["arr_0"], default["arr_0"])  # the island changes the WMR run
    np.testing.assert_array_equal(old["arr_1"], default["arr_1"])  # and nothing on ZDT1


#: main before the time-scaling island's parents among the rejected trials: its adaptive HMODE is
#: ``Adaptation(time_scaling_rejected=0)``.
BEFORE_REJECTED_PARENTS = "36ce729"


@pytest.mark.slow  # about 3 s: a fresh interpreter imports the old package
def test_rejected_parents_off_is_the_adaptive_hmode_before_them(tmp_path):
    runs = WMR_ADAPTIVE_RUNS.replace('WMRProblem("app1")', 'WMRProblem("app3")').replace('("n_gen", 4)', '("n_gen", 12)')
    old, new = _same_runs(tmp_path, BEFORE_REJECTED_PARENTS, runs.replace("ADAPTIVE", "True"),
                          runs.replace("ADAPTIVE", "Adaptation(time_scaling_rejected=0)"))
    for k in old.files:
        np.testing.assert_array_equal(old[k], new[k])  # bit for bit, app3 and ZDT1
    default = _runs_here(tmp_path, runs.replace("ADAPTIVE", "True"), "default")
    assert not np.array_equal(old["arr_0"], default["arr_0"])  # the rejected parents change the WMR run
    np.testing.assert_array_equal(old["arr_1"], default["arr_1"])  # and nothing on ZDT1 (no island)


def test_rejected_order_sorts_the_predicted_points_among_the_members():
    P = np.array([[1.0, 5.0], [2.0, 2.0], [3.0, 3.0], [5.0, 1.0]])
    # alone: front 0 is (1, 5), (2, 2), (5, 1), its two ends first (infinite crowding, in P's order),
    # then (2, 2); (3, 3), dominated by (2, 2), last
    np.testing.assert_array_equal(rejected_order(P, np.empty((0, 2))), [0, 2, 3, 1])
    # a member at (0.9, 4) dominates (1, 5) only: front 0 is the member, (2, 2) and (5, 1), of which
    # (5, 1) is an end and (2, 2) not; front 1 is (1, 5) and (3, 3), both ends, in P's order
    np.testing.assert_array_equal(rejected_order(P, np.array([[0.9, 4.0]])), [2, 1, 3, 0])


def test_time_scaling_island_runs_rejected_trials_at_their_fastest_feasible_scale():
    p = WMRProblem("app3")  # from generation 10 on, most rejected trials clear the blocks
    algo = minimize(p, HMODE(pop_size=30, adaptive=True), ("n_gen", 15), seed=1).algorithm
    rej = algo.mating.rejected
    RX, RG = rej.get("X", "G")
    k, st = p.model.n_coord, time_structure(p)
    assert algo.mating._rejected(st, *algo.pop.get("F", "CV"), 6) is not None
    off = algo.mating.do(p, algo.pop, random_state=np.random.default_rng(0), algorithm=algo)
    isl, T = np.asarray(off.get("hm_island")), off.get("X")
    trials = T[isl == 6]
    assert len(trials) == 6  # round(0.2 x 30), every one of them from a rejected trial
    for row in trials:
        same = np.flatnonzero(np.all(RX[:, :k] == row[:k], axis=1))
        assert len(same)  # a rejected trial's path, exactly
        c = fastest_scale(RG[same], st.powers) * np.exp(1e-9)  # at its c_fast (FAST_SLACK)
        assert np.any(np.all(np.isclose(row[k:], RX[same, k:] * c[:, None], rtol=1e-12), axis=1))
    new = p.evaluate(trials, return_as_dictionary=True)
    assert np.all(new["G"][:, :4] <= 1e-8)  # every limit met, as predicted


def test_time_scaling_island_on_a_wmr_problem_holds_its_share_and_scales_paths():
    cb = _Record()
    p = WMRProblem("app1")
    algo = minimize(p, HMODE(pop_size=30, adaptive=Adaptation(time_scaling=0.2, time_scaling_rejected=0)),
                    ("n_gen", 6), seed=1, callback=cb).algorithm
    sizes = [s for s in cb.data["sizes"] if len(s)]
    assert all(len(s) == 7 and s.sum() == 30 and s[-1] == 6 for s in sizes)  # 5 DE + SBX + round(0.2 x 30)
    # the island's trials of the last generation: each a member's path with other durations
    parents = algo.pop  # after the last survival; make one more generation's trials from it
    off = algo.mating.do(p, parents, random_state=np.random.default_rng(0), algorithm=algo)
    isl = np.asarray(off.get("hm_island"))
    X, T = parents.get("X"), off.get("X")
    k = p.model.n_coord
    for row in T[isl == 6]:
        same = np.flatnonzero(np.all(X[:, :k] == row[:k], axis=1))
        assert len(same)  # the path of a member, exactly (several members may share it, at other speeds)
        ratio = row[k:] / X[same, k:]  # one scale for every duration of one of them (within the bounds)
        assert np.any(np.all(np.isclose(ratio, ratio[:, :1], rtol=1e-12), axis=1))
