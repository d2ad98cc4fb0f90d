"""The NLP's clearance rows with a fraction of the between-samples reach (``NLPFormulation(reach=f)``)
against the NumPy model's distances and speeds at the same samples."""
import numpy as np
import pytest

ca = pytest.importorskip("casadi")

from wmr_pymoo.model.robot import Limits, RobotParams  # noqa: E402
from wmr_pymoo.model.timelaw import PiecewiseLaw  # noqa: E402
from wmr_pymoo.refine.nlp import NLPFormulation  # noqa: E402
from wmr_pymoo.refine.nlp.formulation import scene_parameters  # noqa: E402
from wmr_pymoo.trajectory import Trajectory, TrajectoryModel  # noqa: E402
from wmr_pymoo.world.geometry import CircleObstacle  # noqa: E402
from wmr_pymoo.world.scene import Scene  # noqa: E402

LIMITS = Limits(v_max=0.3, a_max=0.2, j_max=0.5)
DISC = CircleObstacle("c", np.array([1.0, 0.9]), 0.2)


def field():
    return Scene(name="field", robot=RobotParams(), limits=LIMITS, workspace=(-1.0, 3.0, -2.0, 2.0),
                 start=np.array([0.0, 0.0]), goal=np.array([2.0, 0.0]), obstacles=(DISC,))


def disc_row(nlp, ctrl, law):
    """The disc's clearance row at every sample (S m,): the last row of each sample's block."""
    g = ca.Function("g", [nlp._x, nlp._p], [nlp._g])
    p = np.concatenate([[law.T], ctrl[1:-1].T.ravel(), scene_parameters(nlp.scene), np.zeros(5)])
    values = np.array(g(nlp.pack(ctrl, law), p)).ravel()
    n = nlp._n_span_rows // nlp.m
    return values[:nlp._n_span_rows * nlp.S].reshape(nlp.S * nlp.m, n)[:, -1]


# the cap's weight in the NLP (``NLP_RAMP`` = (2, 4)): r = a_max dt / (4 v_max) = h / 36 at dt = h / 6;
# w = 3 s^2 - 2 s^3, s = (r - 2) / 2 in [0, 1]: 0 at 4 s spans, 1/2 at 108 s, 1 at 160 s
@pytest.mark.parametrize("h, w_want", [(4.0, 0.0), (108.0, 0.5), (160.0, 1.0)])
def test_the_rows_keep_the_given_fraction_of_the_distance_covered_within_half_a_sample_interval(h, w_want):
    sc = field()
    S, m, f = 4, 7, 0.25
    weights = (1.0,) * (S + 3)
    x = np.linspace(0.0, 2.0, S + 3)
    ctrl = np.column_stack([x, 0.3 * np.sin(np.pi * x / 2.0)])
    law = PiecewiseLaw.from_durations(np.full(S, h))
    full = disc_row(NLPFormulation(sc, S, weights, m=m), ctrl, law)
    part = disc_row(NLPFormulation(sc, S, weights, m=m, reach=f), ctrl, law)
    # independently: the NumPy trajectory's distance to the disc at each sample, and the largest of its
    # speeds there and at the two neighbours dt = h / (m - 1) away (inside the spans, where both
    # neighbours are the span's own samples)
    dt = h / (m - 1)
    t = (np.arange(S)[:, None] * h + np.linspace(0.0, h, m)).ravel()
    inner = np.tile(np.arange(m), S) % (m - 1) != 0
    model = TrajectoryModel(sc, spans=(S, weights))
    traj = Trajectory.from_law(model, ctrl, law)
    s = traj.sample(t)
    d = np.hypot(s.x - DISC.center[0], s.y - DISC.center[1]) - DISC.radius
    v = np.max([traj.sample(t + k * dt).v for k in (-1, 0, 1)], axis=0)
    # dt/2 (v + a_max dt / 4); on long intervals (a_max dt / 4 from 2 v_max to 4 v_max, blended) at most
    # dt/2 v_max
    b_a = 0.5 * dt * v + LIMITS.a_max * dt * dt / 8.0
    x = np.clip((LIMITS.a_max * dt / (4.0 * LIMITS.v_max) - 2.0) / 2.0, 0.0, 1.0)
    w = x * x * (3.0 - 2.0 * x)
    assert w == pytest.approx(w_want, abs=1e-12)
    reach = b_a - w * (b_a - np.minimum(b_a, 0.5 * dt * LIMITS.v_max))
    R = sc.robot.radius
    tol = 2e-3 * LIMITS.v_max * dt  # the rows' smooth upper bounds of the neighbours' speeds and the cap
    np.testing.assert_allclose(full[inner], (d - R - reach)[inner], atol=tol)
    np.testing.assert_allclose(part[inner], (d - R - f * reach)[inner], atol=tol)
    # what the fraction gives back is (1 - f) of the reach, at every sample
    np.testing.assert_allclose((part - full)[inner], ((1 - f) * reach)[inner], atol=tol)


@pytest.mark.parametrize("reach", [0.0, -0.5, 1.5, True])
def test_a_reach_outside_zero_to_one_is_refused(reach):
    with pytest.raises(ValueError, match="reach: expected a fraction in"):
        NLPFormulation(field(), 2, (1.0,) * 5, m=5, reach=reach)
