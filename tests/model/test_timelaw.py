"""The rest-to-rest time law: boundary values, C2 continuity, monotonicity, finite differences."""
import numpy as np
import pytest

from wmr_pymoo.model.timelaw import locate, time_law


def _at(h, t):
    """Evaluate the time law of one trajectory at absolute times (via locate)."""
    seg, x = locate(h, t)
    law = time_law(h[None], x)
    idx = np.arange(len(t))
    return (law.xi[0, seg, idx] + seg, law.s1[0, seg, idx], law.s2[0, seg, idx], law.s3[0, seg, idx])


H = [np.array([5.0, 5.0, 5.0, 5.0]), np.array([0.5, 20.0, 0.5, 20.0]), np.array([20.0, 0.5, 0.5, 20.0]),
     np.array([1.0, 3.0, 7.0, 2.0])]


@pytest.mark.parametrize("h", H)
def test_rest_at_both_ends_and_unit_progress(h):
    T = h.sum()
    u, s1, s2, _ = _at(h, np.array([0.0, T]))
    np.testing.assert_allclose(u, [0.0, len(h)], atol=1e-12)
    np.testing.assert_allclose(s1, 0.0, atol=1e-12)
    np.testing.assert_allclose(s2, 0.0, atol=1e-12)
    # each segment advances u by exactly one unit in its duration
    edges = np.concatenate([[0], np.cumsum(h)])
    u_edges, *_ = _at(h, edges[1:-1] + 1e-12)
    np.testing.assert_allclose(u_edges, np.arange(1, len(h)), atol=1e-9)


@pytest.mark.parametrize("h", H)
def test_u_prime_and_u_second_continuous_at_junctions(h):
    edges = np.cumsum(h)[:-1]
    eps = 1e-9
    _, a1, a2, _ = _at(h, edges - eps)
    _, b1, b2, _ = _at(h, edges + eps)
    np.testing.assert_allclose(a1, b1, atol=1e-7)
    np.testing.assert_allclose(a2, b2, atol=1e-6)


@pytest.mark.parametrize("h", H)
def test_derivatives_match_finite_differences(h):
    T = h.sum()
    t = np.linspace(0.01 * T, 0.99 * T, 37)
    step = 1e-6 * T
    up, s1p, s2p, _ = _at(h, t + step)
    um, s1m, s2m, _ = _at(h, t - step)
    _, s1, s2, s3 = _at(h, t)
    np.testing.assert_allclose(s1, (up - um) / (2 * step), rtol=1e-5, atol=1e-8)
    # the third derivative jumps at the junctions, so central differences of u' and u'' are off by
    # O(step) there: compare away from them (continuity at the junctions is the previous test)
    far = np.min(np.abs(t[:, None] - np.cumsum(h)[None, :-1]), axis=1) > 10 * step
    np.testing.assert_allclose(s2[far], ((s1p - s1m) / (2 * step))[far], rtol=1e-4, atol=1e-7)
    np.testing.assert_allclose(s3[far], ((s2p - s2m) / (2 * step))[far], rtol=1e-3, atol=1e-6)


def test_rate_is_positive_inside_for_extreme_duration_ratios():
    # the proof in docs/formulation.md: sigma is a convex combination bounded below by 0
    rng = np.random.default_rng(0)
    h = np.exp(rng.uniform(np.log(0.01), np.log(100.0), (500, 4)))
    x = np.linspace(0, 1, 101)[1:-1]
    law = time_law(h, x)
    assert np.all(law.s1[:, 1:-1] > 0)  # interior segments: strictly positive
    assert np.all(law.s1 >= 0)
    assert np.all(np.diff(law.xi, axis=2) >= -1e-12)  # u never goes backwards


def test_paper_law_coefficients_of_many_laws_are_each_laws_own():
    # the batched call (the adaptive subdivision's) is the one-law call row by row, to the bit
    from wmr_pymoo.model.timelaw import paper_law_coefficients
    H = np.random.default_rng(3).uniform(0.2, 9.0, (7, 5))
    batch = paper_law_coefficients(H)
    assert batch.shape == (7, 5, 6)
    np.testing.assert_array_equal(batch, np.stack([paper_law_coefficients(row) for row in H]))
    # and one law's coefficients still describe xi: 0 at x = 0, 1 at x = 1 on every segment
    A = paper_law_coefficients(H[0])
    np.testing.assert_allclose(A.sum(axis=1), 1.0, atol=1e-12)
    assert np.all(A[:, 0] == 0.0)
