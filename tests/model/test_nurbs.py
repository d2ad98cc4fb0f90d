"""NURBS evaluation against scipy's BSpline (an independent implementation) and finite differences."""
import numpy as np
import pytest
from scipy.interpolate import BSpline

from wmr_pymoo.model.nurbs import NurbsCurveFamily, clamped_uniform_knots, repeat_segment_weights


@pytest.mark.parametrize("n_spans", [1, 4, 6])
def test_unit_weights_equal_scipy_bspline(n_spans):
    # with all weights 1 the rational curve is the polynomial B-spline itself
    rng = np.random.default_rng(n_spans)
    V = rng.uniform(-1, 1, (n_spans + 3, 2))
    fam = NurbsCurveFamily(n_spans, (1.0,) * (n_spans + 3))
    ref = BSpline(clamped_uniform_knots(n_spans), V, 3)
    u = np.linspace(0, n_spans, 57)
    C = fam.evaluate_at(V, u)
    for q in range(4):
        np.testing.assert_allclose(C[q], ref(u, q), atol=1e-12)


def test_rational_curve_equals_ratio_of_bsplines():
    # C = B(w V) / B(w): numerator and denominator are plain B-splines (scipy), derivatives by
    # the quotient rule computed independently here
    n = 4
    w = np.array(repeat_segment_weights(n))
    V = np.random.default_rng(3).uniform(0, 2, (n + 3, 2))
    t = clamped_uniform_knots(n)
    A, W = BSpline(t, w[:, None] * V, 3), BSpline(t, w, 3)
    u = np.linspace(0, n, 41)
    C = NurbsCurveFamily(n, tuple(w)).evaluate_at(V, u)
    np.testing.assert_allclose(C[0], A(u) / W(u)[:, None], atol=1e-12)
    d1 = (A(u, 1) * W(u)[:, None] - A(u) * W(u, 1)[:, None]) / W(u)[:, None] ** 2
    np.testing.assert_allclose(C[1], d1, atol=1e-10)


def test_derivatives_match_finite_differences():
    n = 4
    fam = NurbsCurveFamily(n, repeat_segment_weights(n))
    V = np.random.default_rng(5).uniform(0, 1, (n + 3, 2))
    u = np.array([0.2, 0.9, 1.5, 2.6, 3.3])  # inside spans: the curve is smooth there
    h = 1e-5
    plus, minus, mid = fam.evaluate_at(V, u + h), fam.evaluate_at(V, u - h), fam.evaluate_at(V, u)
    for q in range(3):
        fd = (plus[q] - minus[q]) / (2 * h)
        np.testing.assert_allclose(mid[q + 1], fd, rtol=1e-5, atol=1e-6)


def test_curve_is_c2_across_span_boundaries():
    n = 4
    fam = NurbsCurveFamily(n, repeat_segment_weights(n))
    V = np.random.default_rng(7).uniform(0, 1, (n + 3, 2))
    for k in range(1, n):
        left = fam.evaluate_at(V, np.array([k - 1e-9]))
        right = fam.evaluate_at(V, np.array([k + 1e-9]))
        for q in range(3):
            np.testing.assert_allclose(left[q], right[q], atol=1e-6)


def test_endpoints_interpolate_first_and_last_control_point():
    fam = NurbsCurveFamily(4, repeat_segment_weights(4))
    V = np.random.default_rng(1).uniform(0, 1, (7, 2))
    C = fam.evaluate_at(V, np.array([0.0, 4.0]))[0]
    np.testing.assert_allclose(C, V[[0, -1]], atol=1e-14)


def test_weights_follow_the_paper_pattern():
    # the first and last segments see exactly {1, 2, 2, 1}
    w = repeat_segment_weights(4)
    assert w[:4] == (1.0, 2.0, 2.0, 1.0) and w[-4:] == (1.0, 2.0, 2.0, 1.0)


def test_bad_weights_are_rejected():
    with pytest.raises(ValueError, match="path.weights"):
        NurbsCurveFamily(4, (1.0, 2.0, 2.0))
    with pytest.raises(ValueError, match="positive"):
        NurbsCurveFamily(4, (1.0, 2.0, 0.0, 1.0, 2.0, 2.0, 1.0))
