"""The sweep's rules (``refine.policies``) on small hand-made tables of efforts, each outcome worked out
from the rule's definition: no solve, no trajectory."""
import numpy as np
import pytest

from wmr_pymoo.refine.policies import (GAP_RATIO, NARROW_SHARE, PRUNE_FACTOR, REACH_SAFETY, TWIN_EFFORT, choose_gaps,
                                       drop_redundant, front_indices, long_path_reach, passage_spare, prune,
                                       reach_fraction, slowed_effort, sweep_ends, walk_stops, wide_gaps)
from wmr_pymoo.refine.tracks import TrackState

ACTIVE, BEHIND, DROPPED = TrackState.ACTIVE, TrackState.BEHIND, TrackState.DROPPED
nan = np.nan


# -- prune: more than PRUNE_FACTOR times the best, or failed, twice running ------------------------

@pytest.mark.parametrize("ratio, expected", [(2.1, DROPPED), (1.9, ACTIVE), (PRUNE_FACTOR, ACTIVE)])
def test_a_track_over_twice_the_best_at_two_times_in_a_row_is_dropped(ratio, expected):
    # the best (1.0, then 0.5) and a track `ratio` times it at both times; exactly PRUNE_FACTOR times
    # is not more than it
    efforts = np.array([[1.0, 0.5], [ratio * 1.0, ratio * 0.5]])
    assert prune([ACTIVE, ACTIVE], efforts) == [ACTIVE, expected]
    assert prune([ACTIVE, ACTIVE], efforts[:, :1]) == [ACTIVE, BEHIND if ratio > PRUNE_FACTOR else ACTIVE]


def test_the_best_is_taken_at_each_time_and_a_good_time_in_between_resets_a_track():
    # t1: B 2.1 x A; t2: A 3 x B (B the best now), B fine; t3: B 2.1 x A again: behind once each
    efforts = np.array([[1.0, 3.0, 1.0],
                        [2.1, 1.0, 2.1]])
    assert prune([ACTIVE, ACTIVE], efforts) == [ACTIVE, BEHIND]  # A: behind at t2, fine at t3
    assert prune([ACTIVE, ACTIVE], efforts[:, :2]) == [BEHIND, ACTIVE]


def test_a_failed_solve_counts_as_behind_and_a_time_not_reached_changes_nothing():
    assert prune([ACTIVE, ACTIVE], [[1.0, 1.0], [nan, nan]]) == [ACTIVE, DROPPED]
    # B's own time lies above the middle sweep time: B is neither worse nor better there
    efforts = np.array([[1.0, 1.0, 1.0], [2.1, nan, 2.1]])
    reached = np.array([[True, True, True], [True, False, True]])
    assert prune([ACTIVE, ACTIVE], efforts, reached) == [ACTIVE, DROPPED]
    assert prune([ACTIVE, BEHIND], efforts[:, 1:2], reached[:, 1:2]) == [ACTIVE, BEHIND]


def test_a_time_where_no_track_has_an_effort_changes_nothing():
    # (the sweep then tries its dropped tracks instead)
    assert prune([ACTIVE, BEHIND], [[nan], [nan]]) == [ACTIVE, BEHIND]
    assert prune([BEHIND, ACTIVE], [[nan], [nan]], [[True], [False]]) == [BEHIND, ACTIVE]


def test_a_dropped_track_is_not_carried_its_effort_no_measure_of_the_others():
    # C is dropped: its 0.1 is not the best; A (1) and B (2.1) are compared with each other only
    states = prune([ACTIVE, ACTIVE, DROPPED], [[1.0], [2.1], [0.1]])
    assert states == [ACTIVE, BEHIND, DROPPED]
    assert prune([ACTIVE, ACTIVE, DROPPED], [[1.0, 1.0], [2.1, 1.0], [0.1, 0.1]]) == [ACTIVE, ACTIVE, DROPPED]


# -- drop_redundant: twins, and the shadowed of one class, at the last two sweep times --------------

def classes(*k):
    """Signatures of tracks in the classes k (winding angles 10 rad apart between classes)."""
    return [np.array([10.0 * c]) for c in k]


def test_two_tracks_within_two_per_cent_at_the_last_two_times_the_higher_is_dropped():
    close = 1.0 + TWIN_EFFORT / 2
    efforts = np.array([[3.0, 1.0, 0.5], [0.2, close * 1.0, close * 0.5]])  # (the first time is not read)
    assert drop_redundant(efforts, [ACTIVE, ACTIVE], classes(0, 1)) == [ACTIVE, DROPPED]
    assert drop_redundant(efforts[::-1], [ACTIVE, ACTIVE], classes(0, 1)) == [DROPPED, ACTIVE]
    # 2.1 % apart at one of the two times: not twins (and of other classes: both stay)
    apart = np.array([[1.0, 0.5], [1.021, close * 0.5]])
    assert drop_redundant(apart, [ACTIVE, ACTIVE], classes(0, 1)) == [ACTIVE, ACTIVE]
    # twins at the last time only: both stay
    assert drop_redundant([[1.0, 0.5], [2.0, 0.5]], [ACTIVE, ACTIVE], classes(0, 1)) == [ACTIVE, ACTIVE]


def test_of_two_equal_tracks_the_first_in_order_is_dropped():
    efforts = np.array([[1.0, 0.5], [1.0, 0.5]])
    assert drop_redundant(efforts, [ACTIVE, ACTIVE], classes(0, 1)) == [DROPPED, ACTIVE]
    assert drop_redundant(efforts, [ACTIVE, ACTIVE], classes(0, 1), order=[1, 0]) == [ACTIVE, DROPPED]


def test_a_track_higher_at_both_times_is_dropped_only_in_its_own_class():
    efforts = np.array([[1.0, 0.5], [1.3, 0.6]])
    assert drop_redundant(efforts, [ACTIVE, ACTIVE], classes(0, 0)) == [ACTIVE, DROPPED]
    assert drop_redundant(efforts, [ACTIVE, ACTIVE], classes(0, 1)) == [ACTIVE, ACTIVE]
    # one class: every winding angle within pi of the other's
    near = [np.array([0.0, 1.0]), np.array([3.1, -1.0])]
    assert drop_redundant(efforts, [ACTIVE, ACTIVE], near) == [ACTIVE, DROPPED]
    far = [np.array([0.0, 1.0]), np.array([3.2, 1.0])]
    assert drop_redundant(efforts, [ACTIVE, ACTIVE], far) == [ACTIVE, ACTIVE]
    # lower at one of the two times: kept, whatever its class
    assert drop_redundant([[1.0, 0.5], [0.9, 0.6]], [ACTIVE, ACTIVE], classes(0, 0)) == [ACTIVE, ACTIVE]


def test_a_dropped_track_shadows_no_other_and_pairs_are_taken_in_order():
    # B is A's twin; C is higher than B at both times and of B's class, not of A's: taken after B
    # (dropped as A's twin), C stays; taken before B, C is dropped as B's shadow
    efforts = np.array([[1.0, 0.5], [1.01, 0.505], [1.3, 0.6]])
    sig = classes(0, 1, 1)
    assert drop_redundant(efforts, [ACTIVE] * 3, sig) == [ACTIVE, DROPPED, ACTIVE]
    assert drop_redundant(efforts, [ACTIVE] * 3, sig, order=[0, 2, 1]) == [ACTIVE, DROPPED, DROPPED]
    # already dropped: B shadows nothing, and is not dropped again
    assert drop_redundant(efforts, [ACTIVE, DROPPED, ACTIVE], sig) == [ACTIVE, DROPPED, ACTIVE]
    # a row not in the order neither drops nor is dropped
    assert drop_redundant(efforts, [ACTIVE] * 3, sig, order=[1, 2]) == [ACTIVE, ACTIVE, DROPPED]


def test_tracks_with_no_effort_at_one_of_the_last_two_times_are_left_alone():
    close = 1.0 + TWIN_EFFORT / 2
    efforts = np.array([[1.0, 0.5], [close, nan], [nan, 0.5 * close]])
    assert drop_redundant(efforts, [ACTIVE] * 3, [None] * 3) == [ACTIVE] * 3  # (no class read)
    assert drop_redundant([[1.0], [1.0]], [ACTIVE, ACTIVE], [None] * 2) == [ACTIVE, ACTIVE]  # one time only


# -- walk_stops: PRUNE_FACTOR times another track's efforts at two times in a row ------------------

@pytest.mark.parametrize("walk, others, stops", [
    ([3.0, 3.0], [1.0, 1.0], True),
    ([2.1, 4.2], [1.0, 2.0], True),
    ([1.9, 3.8], [1.0, 2.0], False),
    ([2.0, 2.0], [1.0, 1.0], False),  # exactly PRUNE_FACTOR times: not more
    ([3.0, 1.0], [1.0, 1.0], False),
    ([3.0], [1.0], False),  # one time only
    ([1.0, 3.0, 3.0], [1.0, 1.0, 1.0], True),
    ([3.0, 1.0, 3.0], [1.0, 1.0, 1.0], False),  # not in a row
    ([3.0, 3.0], [np.inf, 1.0], False),  # no other track at the first time
])
def test_a_walk_stops_far_above_another_track_twice_running(walk, others, stops):
    assert walk_stops(walk, others) is stops


# -- gaps: which gaps of the front are solved in ---------------------------------------------------

def test_gaps_no_wider_than_the_copies_spacing_are_left_alone():
    T = np.array([10.0, 10.1, 10.5, 10.7])
    assert wide_gaps(T, 0.2).tolist() == [False, True, False]  # 0.2 is not wider than 0.2
    assert wide_gaps(T[:1], 0.2).tolist() == []


def test_a_gap_is_solved_in_where_the_slowed_copy_needs_more_than_gap_ratio_times_the_slower_effort():
    # members' efforts 8, 4, 1; member 0 slowed to member 1's time needs 4.9 (< 1.25 x 4 = 5: the
    # copies fill it), member 1 slowed to member 2's needs 1.3 (> 1.25 x 1)
    E = np.array([8.0, 4.0, 1.0])
    assert choose_gaps(E, [4.9, 1.3]).tolist() == [False, True]
    assert choose_gaps(E, [5.1, 1.2]).tolist() == [True, False]
    assert choose_gaps(E, [GAP_RATIO * 4.0, 1.2]).tolist() == [False, False]  # not more than
    # a copy that fails its check (NaN): the faster member's own effort counts (8 > 5, 4 > 1.25)
    assert choose_gaps(E, [nan, nan]).tolist() == [True, True]
    assert choose_gaps([1.0, 0.9], [nan]).tolist() == [False]


# -- front_indices ---------------------------------------------------------------------------------

def test_the_front_is_the_non_dominated_rows_by_travel_time():
    F = np.array([[3.0, 1.0], [1.0, 3.0], [2.0, 2.0], [2.5, 2.5]])  # (2.5, 2.5) dominated by (2, 2)
    assert front_indices(F).tolist() == [1, 2, 0]
    assert front_indices(F, np.array([True, True, False, True])).tolist() == [1, 3, 0]
    assert front_indices(np.empty((0, 2))).tolist() == []


# -- reach_fraction, passage_spare -------------------------------------------------------------------

DOOR = 0.02  # m per side: a door 0.36 m wide for a footprint of radius 0.16 m


def test_reach_fraction_is_safety_times_the_check_share_plus_the_chord_dip_in_a_narrow_passage():
    # 3 cm between samples (r = 1.5 cm, at least half of a 2 cm spare), R = 0.16 m, a check 8 times
    # denser: 1/8 + 0.03 / 0.64 = 0.171875 (times REACH_SAFETY = 1)
    assert REACH_SAFETY == 1.0
    assert reach_fraction(0.03, 0.16, 8, DOOR) == pytest.approx(0.125 + 0.046875, rel=1e-12)
    assert reach_fraction(0.03, 0.16, 8, DOOR, safety=1.5) == pytest.approx(1.5 * 0.171875, rel=1e-12)


def test_the_full_reach_stays_where_it_takes_less_than_half_the_passage_spare():
    assert NARROW_SHARE == 0.5
    assert reach_fraction(0.03, 0.16, 8) == 1.0  # no passage: the full bound
    assert reach_fraction(0.03, 0.16, 8, 0.0301) == 1.0  # r = 0.015 < 0.5 x 0.0301
    assert reach_fraction(0.03, 0.16, 8, 0.03) < 1.0  # r = 0.5 x 0.03: the fraction


def test_reach_fraction_is_the_full_bound_at_most():
    # samples 0.6 m apart on a 0.16 m robot: 1/8 + 0.6 / 0.64 > 1, so the rows keep the whole reach
    assert reach_fraction(0.6, 0.16, 8, DOOR) == 1.0
    assert reach_fraction(0.5, 0.16, 8, DOOR) == pytest.approx(0.125 + 0.5 / 0.64, rel=1e-12)  # just below
    assert reach_fraction(0.03, 0.16, 1, DOOR) == 1.0  # a check no denser than the NLP: nothing to leave to it
    assert reach_fraction(0.03, 0.16, 2, DOOR, safety=2.0) == 1.0  # 2 (1/2 + 0.047) > 1


def test_a_long_paths_reach_is_the_narrow_passage_fraction_at_the_spacing_rules_bound():
    # samples at most 3 radii apart, a check 8 times denser: 1/8 + 3/4 = 0.875, the value of
    # reach_fraction for any radius at that spacing (s = 3 R) and no spare; wider spacings keep the
    # whole reach (1/8 + 4/4 > 1)
    assert long_path_reach(3.0, 8) == pytest.approx(0.875, rel=1e-12)
    for R in (0.105, 0.16, 0.5):
        assert long_path_reach(3.0, 8) == pytest.approx(reach_fraction(3.0 * R, R, 8, 0.0), rel=1e-12)
    assert long_path_reach(1.0, 4) == pytest.approx(0.5, rel=1e-12)
    assert long_path_reach(4.0, 8) == 1.0 and long_path_reach(3.0, 1) == 1.0


@pytest.mark.parametrize("spacing, d", [(0.03, 0.16), (0.06, 0.16), (0.03, 0.5), (0.1, 0.2)])
def test_with_no_safety_the_fraction_covers_the_check_and_the_dip_past_a_vertex(spacing, d):
    # independent geometry: a straight chord between two NLP samples `spacing` apart passes a vertex at
    # least distance d >= R; the samples are sqrt(d^2 + (s/2)^2) from it, the nearest point d.  A sample
    # that keeps R + f r (r = s/2) leaves the chord's nearest point at least R + f r - dip, and the
    # dense check asks R + r / dense there: f r - dip >= r / dense must hold
    R, dense = 0.16, 8
    r = spacing / 2
    dip = np.hypot(d, spacing / 2) - d
    f = reach_fraction(spacing, R, dense, DOOR, safety=1.0)
    assert f * r - dip >= r / dense - 1e-15
    assert f < 1.0


@pytest.mark.parametrize("args", [(-0.01, 0.16, 8), (0.03, 0.0, 8), (0.03, 0.16, 0), (0.03, 0.16, 8, DOOR, 0.0),
                                  (0.03, 0.16, 8, np.nan)])
def test_reach_fraction_refuses_impossible_inputs(args):
    with pytest.raises(ValueError, match="reach_fraction"):
        reach_fraction(*args)


def _boxes(*boxes):
    """Signed distances (n_boxes, n) to axis-aligned boxes (x0, x1, y0, y1), the exact closed form."""
    def distance(P):
        out = []
        for x0, x1, y0, y1 in boxes:
            cx, cy, hx, hy = (x0 + x1) / 2, (y0 + y1) / 2, (x1 - x0) / 2, (y1 - y0) / 2
            qx, qy = np.abs(P[:, 0] - cx) - hx, np.abs(P[:, 1] - cy) - hy
            out.append(np.hypot(np.maximum(qx, 0), np.maximum(qy, 0)) + np.minimum(np.maximum(qx, qy), 0))
        return np.array(out)
    return distance


def test_the_spare_of_a_door_is_its_width_less_the_footprint_halved():
    # a wall at x in [1.9, 2.1] with a door y in [0.82, 1.18] (0.36 m): a path through it off centre by
    # 5 mm has 0.18 - 0.005 to one jamb and 0.18 + 0.005 to the other, so (0.36 - 0.32) / 2 = 0.02
    walls = _boxes((1.9, 2.1, -3.0, 0.82), (1.9, 2.1, 1.18, 3.0))
    P = np.column_stack([np.linspace(1.0, 3.0, 201), np.full(201, 1.005)])
    assert passage_spare(walls, P, 0.16, 1.0) == pytest.approx(0.02, abs=1e-4)


def test_a_path_past_one_obstacle_has_no_passage_and_colliding_points_are_ignored():
    # one box: away from it nothing is met within reach (inf); points inside the footprint's radius of
    # it (a path through it) count for nothing
    box = _boxes((1.0, 2.0, 0.5, 1.5))
    P = np.column_stack([np.linspace(0.0, 3.0, 101), np.full(101, 0.3)])
    assert passage_spare(box, P, 0.16, 1.0) == np.inf
    through = np.column_stack([np.linspace(0.0, 3.0, 101), np.full(101, 1.0)])
    assert passage_spare(box, through, 0.16, 1.0) == np.inf
    # a second box 0.5 m across the path (y in [-0.5, 0.0]): width 0.2 + 0.3 = 0.5 at x in [1, 2]
    two = _boxes((1.0, 2.0, 0.5, 1.5), (1.0, 2.0, -1.0, 0.0))
    assert passage_spare(two, P, 0.16, 1.0) == pytest.approx((0.5 - 0.32) / 2, abs=1e-4)
    assert passage_spare(two, P, 0.16, 0.1) == np.inf  # the other side lies beyond the reach traced


# -- slowed_effort, sweep_ends: a static track's sweep ends above its slowed last point ---------------

def test_a_slowed_trajectorys_effort_falls_as_the_cube_of_the_time_ratio():
    # the torques fall as 1 / c^2 over a time c times longer: c / c^4 (test_fill.py checks it on a path)
    assert slowed_effort(8.0, 10.0, 20.0) == 1.0
    assert slowed_effort(7.03e-8, 1116.091, 1271.496) == pytest.approx(4.7545e-8, rel=1e-4)  # warehouse pair 1


@pytest.mark.parametrize("effort, ends", [(1.01, True), (1.0, True), (0.99, False)])
def test_a_sweep_ends_at_a_solve_no_lower_than_its_last_point_slowed_down(effort, ends):
    # the last point (10 s, 8) slowed to 20 s needs exactly 1: a solve at 20 s needing 1 or more added
    # nothing its copies do not give
    assert sweep_ends(8.0, 10.0, effort, 20.0) is ends
