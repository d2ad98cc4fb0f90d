"""The refinement's stop hook (``RefineOptions.stop``): how ``wmr-plan run`` ends the refinement on
Ctrl-C, keeping what was refined so far (issue 13, item 6)."""
from dataclasses import replace

import numpy as np
import pytest

from wmr_pymoo.planner import plan, verify

pytestmark = pytest.mark.slow  # planning runs with refinement (conftest's block_plans, and one stopped)


class StopAfter:
    """Asked before each solve: True from the (k+1)-th question on."""

    def __init__(self, k):
        self.k, self.calls = k, 0

    def __call__(self):
        self.calls += 1
        return self.calls > self.k


def test_stop_ends_the_refinement_and_keeps_what_was_refined(block_scene, small_refine, block_first_point_solves,
                                                             block_compiled):
    # k: the solves the unstopped refinement (block_plans["full"], whose hook never stops) needed for
    # its first point, plus one (block_compiled: the same derivatives as that run, so the same solves)
    assert block_first_point_solves is not None, "the unstopped refinement found no point"
    k = block_first_point_solves + 1
    stop = StopAfter(k)
    stopped = plan(block_scene, pop_size=30, n_gen=15, seed=3, refine="full",
                   refine_options=replace(small_refine, stop=stop))
    info = stopped.summary["stages"]["refine"]
    assert info["interrupted"] is True and info["n_solves"] == k  # not one solve after the stop
    assert stop.calls > k  # asked again, and refused, for every later solve
    assert 1 <= info["n_found"] <= k and len(stopped.trajectories) >= 1  # the first start's fastest is kept
    assert stopped.refine_mode == "full" and "fallback" not in stopped.summary["refine"]
    assert all(verify(t)["feasible"] for t in stopped.trajectories)
    assert np.isfinite(stopped.F).all()


def test_without_a_stop_nothing_is_interrupted(block_plans):
    for mode in ("retime", "full"):  # retime without a hook; full with one that never stops
        assert block_plans[mode].summary["stages"]["refine"]["interrupted"] is False
