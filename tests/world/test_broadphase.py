"""The grid index returns exactly the (point, circle) pairs within reach, against a dense check."""
import numpy as np
import pytest

from wmr_pymoo.world.broadphase import GridIndex


def dense_pairs(points, reach, centers, radii):
    d = np.linalg.norm(points[:, None, :] - centers[None], axis=2)
    i, j = np.nonzero(d < reach[:, None] + radii[None])
    return set(zip(i.tolist(), j.tolist()))


@pytest.mark.parametrize("seed,max_entries", [(0, None), (1, None), (2, None), (3, 3000)])
def test_query_equals_dense_pairs(seed, max_entries, monkeypatch):
    if max_entries:  # a memory budget that stops the levels early: the rest goes to the dense test
        monkeypatch.setattr("wmr_pymoo.world.broadphase.MAX_ENTRIES", max_entries)
    rng = np.random.default_rng(seed)
    centers = rng.uniform(0, 20, (400, 2))
    radii = rng.uniform(0.05, 0.6, 400)
    index = GridIndex(centers, radii, base_reach=0.3, n_levels=4)
    if max_entries is None:
        assert len(index.levels) == 4
    else:
        assert 1 <= len(index.levels) < 4
    points = rng.uniform(-8, 28, (3000, 2))  # many outside the grids of the finer levels
    # reaches on every level, zero, and beyond the last level (0.3 * 2^3 = 2.4 m): the dense fallback
    reach = np.concatenate([rng.uniform(0, 0.3, 1000), rng.uniform(0.3, 2.4, 1500), rng.uniform(2.4, 9.0, 500)])
    reach[:10] = 0.0
    i, j = index.query(points, reach)
    got = list(zip(i.tolist(), j.tolist()))
    assert len(got) == len(set(got))  # each pair once
    expected = dense_pairs(points, reach, centers, radii)
    assert set(got) == expected and len(expected) > 1000


def test_empty_index_and_empty_query():
    index = GridIndex(np.empty((0, 2)), np.empty(0), base_reach=0.3)
    i, j = index.query(np.zeros((5, 2)), np.ones(5))
    assert i.size == j.size == 0
    index = GridIndex(np.zeros((1, 2)), np.ones(1), base_reach=0.3)
    i, j = index.query(np.empty((0, 2)), np.empty(0))
    assert i.size == 0
    with pytest.raises(ValueError, match="base_reach"):
        GridIndex(np.zeros((1, 2)), np.ones(1), base_reach=0.0)
