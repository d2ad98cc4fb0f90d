"""Maps in the refinement NLP as distance fields, the compile-once parameters, and plans on a small map."""
import numpy as np
import pytest

ca = pytest.importorskip("casadi")

from wmr_pymoo.model.robot import Limits, RobotParams  # noqa: E402
from wmr_pymoo.refine import native  # noqa: E402
from wmr_pymoo.refine.nlp import TrajectoryNLP  # noqa: E402
from wmr_pymoo.refine.starts import refined_weights, straight_line  # noqa: E402
from wmr_pymoo.trajectory import Trajectory, TrajectoryModel, verify  # noqa: E402
from wmr_pymoo.world.field_clearance import FieldClearanceModel, map_field  # noqa: E402
from wmr_pymoo.world.fields import MARGIN_CELLS  # noqa: E402
from wmr_pymoo.world.maps import OccupancyGrid, map_obstacles  # noqa: E402
from wmr_pymoo.world.scene import Scene  # noqa: E402

RES = 0.05


def small_map():
    """A 3 m x 2 m room (60 x 40 cells of 5 cm): walls of 2 cells round it and a block in the middle."""
    occ = np.zeros((40, 60), dtype=bool)
    occ[:2, :] = occ[-2:, :] = occ[:, :2] = occ[:, -2:] = True
    occ[14:26, 26:34] = True  # a 0.4 m x 0.6 m block, rows from the top: y in [0.7, 1.3], x in [1.3, 1.7]
    return OccupancyGrid(occupied=occ, unknown=np.zeros_like(occ), resolution=RES, origin=(0.0, 0.0, 0.0),
                         name="room")


def room_scene(start=(0.4, 1.0), goal=(2.6, 1.0), grid=None):
    grid = small_map() if grid is None else grid
    return Scene(name="room", robot=RobotParams(radius=0.1), limits=Limits(v_max=0.3, a_max=0.2, j_max=0.5),
                 workspace=(0.15, 2.85, 0.15, 1.85), start=np.array(start, float), goal=np.array(goal, float),
                 obstacles=tuple(map_obstacles(grid, "room")), maps=(grid,), segments=4, duration_bounds=(0.5, 30.0))


def test_field_values_match_numpy_and_their_derivatives_match_finite_differences():
    scene = room_scene()
    nlp = TrajectoryNLP(scene, 4, refined_weights(scene, 1), m=5, obstacles=(), fields=(map_field(scene.maps[0]),))
    f = map_field(scene.maps[0])
    rng = np.random.default_rng(0)
    P = rng.uniform([0.2, 0.2], [2.8, 1.8], (40, 2))
    q = ca.MX.sym("q", 2, P.shape[0])
    F = ca.Function("F", [q], [nlp.field_values(q)])
    vals = np.array(F(P.T))  # (6, n)
    np.testing.assert_allclose(vals[0], f.lower_bound(P), atol=1e-12)  # CasADi's spline is NumPy's
    h = 1e-6
    for axis in range(2):
        e = np.zeros(2)
        e[axis] = h
        up, down = np.array(F((P + e).T)), np.array(F((P - e).T))
        np.testing.assert_allclose(vals[1 + axis], (up[0] - down[0]) / (2 * h), atol=1e-6)
        # the Hessian's column of this axis: central differences of the gradient
        col = (up[1:3] - down[1:3]) / (2 * h)
        np.testing.assert_allclose(vals[3 + axis], col[0], atol=1e-4 * (1 + np.abs(col[0]).max()))
        np.testing.assert_allclose(vals[4 + axis], col[1], atol=1e-4 * (1 + np.abs(col[1]).max()))


def test_nlp_map_rows_and_their_jacobian_are_the_fields_at_the_samples():
    scene = room_scene()
    fields = (map_field(scene.maps[0]),)
    nlp = TrajectoryNLP(scene, 4, refined_weights(scene, 1), m=5, obstacles=(), fields=fields)
    start = straight_line(scene, 1, 12.0)
    x = nlp.pack(start.ctrl, start.law)
    x0, p, *_ = nlp.pose("min_time", start.ctrl, start.law)
    p = np.concatenate([p, [1.0, 1e-6]]) if p.size == nlp._p.shape[0] else p
    p = p[:nlp._p.shape[0] + 2]
    J_fun = nlp.with_fields(nlp.jacobian_function(), 2)
    g, J = (np.array(ca.densify(v)) for v in J_fun(x, p))
    n_rows = nlp._n_span_rows // nlp.m
    rows = g[:nlp._n_span_rows * nlp.S, 0].reshape(nlp.S * nlp.m, n_rows)
    # the map's row: field lower bound at the sample minus R + margin + reach (>= R: independent of the
    # reach, which only adds); at the straight line through the block it is negative in the middle
    P0 = np.array(nlp._positions(x, p[:nlp._p.shape[0]])).T
    need = rows[:, -1] - fields[0].lower_bound(P0)
    assert np.all(need <= -scene.robot.radius + 1e-12)
    assert rows[:, -1].min() < 0  # the straight line runs through the block
    # its Jacobian by central differences of the values
    rng = np.random.default_rng(1)
    idx = np.arange(nlp._n_span_rows * nlp.S).reshape(nlp.S * nlp.m, n_rows)[:, -1]
    G = nlp.with_fields(nlp.value_functions()[1], 2)
    for _ in range(3):
        d = rng.standard_normal(x.size) * 1e-6
        fd = (np.array(G(x + d, p)).ravel() - np.array(G(x - d, p)).ravel())[idx] / 2
        np.testing.assert_allclose(J[idx] @ d, fd, atol=1e-9, rtol=1e-4)


def test_a_new_goal_or_start_on_the_same_map_compiles_nothing(monkeypatch):
    # the generated C is the compile cache's key (native.library_name hashes it): two plans on one map
    # with different goals and starts give the same source, so the second finds the first's library
    sources = []
    monkeypatch.setattr(native, "compiler", lambda: "cc")
    monkeypatch.setattr(native, "shared_library", lambda source, name, link=(): sources.append(source) or None)
    for start, goal in (((0.4, 1.0), (2.6, 1.0)), ((0.5, 0.4), (2.5, 1.6))):
        scene = room_scene(start, goal)
        nlp = TrajectoryNLP(scene, 4, refined_weights(scene, 1), m=5, obstacles=(), fields=(map_field(scene.maps[0]),))
        nlp.derivatives()
    assert len(sources) == 2 and sources[0] == sources[1]
    assert "room" not in sources[0]
    # a different map (same structure) compiles nothing either: its data never enter the code
    other = small_map()
    other.occupied[30:34, 10:14] = True
    scene = room_scene(grid=other)
    TrajectoryNLP(scene, 4, refined_weights(scene, 1), m=5, obstacles=(), fields=(map_field(scene.maps[0]),)).derivatives()
    assert sources[2] == sources[0]


def _straight(model, y, T=20.0):
    """A straight rest-to-rest trajectory at height y across the room (x 0.4 -> 2.6), the refinement's
    straight-line start (control points evenly on the line, a smooth law)."""
    st = straight_line(model.scene, 1, T)
    return Trajectory.from_law(model, st.ctrl, st.law)


def test_the_field_is_conservative_and_the_exact_check_judges_the_cells():
    # the block's top face is y = 1.3; a footprint of R = 0.1 at y = 1.3 + R + c clears the cells by c
    R = 0.1
    f = map_field(small_map())
    for c, exact_ok in ((0.02, True), (-0.005, False)):
        y = 1.3 + R + c
        scene = room_scene(start=(0.4, y), goal=(2.6, y))
        search = TrajectoryModel(scene)
        assert isinstance(search.clearance, FieldClearanceModel) and not search.clearance.exact
        tr = _straight(search, y)
        dense = verify(tr)["constraints"]["clearance:room"]  # the exact cells: the margin never enters
        assert (dense <= 0) is exact_ok, (c, dense)
        # the search's model (the field's lower bound) is never clear where the cells are not (the
        # margin); 2 cm clear of a flat face it may pass: there the field is the exact distance
        G = search.evaluate_law(tr.control_points, tr.law).G[0]
        if not exact_ok:
            assert G[search.clearance_columns].max() > 0
    # the margin without a clearance is MARGIN_CELLS of the lattice; for clearances >= R = 0.1 m,
    # spacing^2 / (3 R) (the lattice's spacing is at most the map's 5 cm cell)
    assert f.margin == pytest.approx(MARGIN_CELLS * f.resolution, rel=1e-12) and f.resolution <= 0.05
    import wmr_pymoo.world.fields as fields_module
    want = f.resolution ** 2 / (3 * R) if fields_module.CLEARANCE_MARGIN else MARGIN_CELLS * f.resolution
    assert map_field(small_map(), R).margin == pytest.approx(want, rel=1e-12)


@pytest.mark.slow
def test_plans_on_a_small_map_refine_through_the_field_pass_the_exact_check_and_compile_once(tmp_path, monkeypatch,
                                                                                              small_refine):
    from wmr_pymoo.planner import plan
    monkeypatch.setenv("WMR_PYMOO_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("WMR_PYMOO_COMPILE", "1")  # (the test session turns compiling off)
    if native.compiler() is None:
        pytest.skip("no C compiler")
    compiled = []
    real = native._compile

    def counting(cc, source, name, *args, **kwargs):
        compiled.append(name)
        return real(cc, source, name, *args, **kwargs)
    monkeypatch.setattr(native, "_compile", counting)
    for start, goal in (((0.4, 0.5), (2.6, 1.5)), ((0.4, 1.5), (2.6, 0.5))):  # one map, two goals
        scene = room_scene(start=start, goal=goal)
        result = plan(scene, "nsga2", pop_size=30, n_gen=15, seed=1, refine="full", refine_options=small_refine)
        info = result.refined.info
        assert info["nlp_fields"] == 1 and info["nlp_pieces"] == 0
        assert len(result.refined.trajectories) > 0
        for tr in result.refined.trajectories:
            assert verify(tr)["feasible"]
    assert compiled.count("derivatives") == 1  # the second goal found the first's library


def test_a_trajectorys_reported_clearance_is_the_exact_distance_to_the_cells():
    # best.csv's clearance column (Trajectory.sample) is the exact distance, not the field's bound
    y = 1.3 + 0.1 + 0.05
    scene = room_scene(start=(0.4, y), goal=(2.6, y))
    tr = _straight(TrajectoryModel(scene), y)
    s = tr.sample(n=200)
    # the straight line at height y passes over the block's top face (y = 1.3): 5 cm clear in the middle
    middle = (s.x > 1.35) & (s.x < 1.65)
    np.testing.assert_allclose(s.clearance[middle], y - 1.3 - 0.1, atol=1e-9)


def test_the_field_callbacks_buffer_and_matrix_entries_give_the_fields_taylor_values(monkeypatch):
    # CasADi's numeric calls use eval_buffer (raw column-major buffers, no DM made); eval (DMs) stays
    # for other callers: both are the fields' Taylor values, column by column, to the bit
    from wmr_pymoo.refine.nlp.formulation import _FieldCallback
    scene = room_scene()
    f = map_field(scene.maps[0])
    other = map_field(small_map())  # a second map: the values of both, one map's six rows after the other's
    P = np.random.default_rng(2).uniform([0.2, 0.2], [2.8, 1.8], (30, 2))
    cb = _FieldCallback("fields_test", (f, other), len(P))
    q = ca.MX.sym("q", 2, len(P))
    F = ca.Function("F", [q], [cb(q)])
    used = []
    real = _FieldCallback.eval_buffer
    monkeypatch.setattr(_FieldCallback, "eval_buffer", lambda self, arg, res: used.append(1) or real(self, arg, res))
    by_buffer = np.array(F(P.T))
    assert used  # the numeric call went through the buffers
    expected = np.vstack([f.taylor(P).T, other.taylor(P).T])  # (12, n)
    np.testing.assert_array_equal(by_buffer, expected)
    cb._key = None  # not the kept value: computed again through the matrix entry
    np.testing.assert_array_equal(np.array(cb.eval([ca.DM(P.T)])[0]), expected)


def test_the_objective_and_its_gradient_do_not_read_the_fields_and_skip_them_where_compiled(monkeypatch):
    # the travel time and the effort do not depend on the maps' values or positions (their Jacobians in
    # those inputs are structurally zero), so the objective and its gradient are called with zeros
    # there: the same numbers as through the fields' callback, without calling it
    from wmr_pymoo.refine.nlp.formulation import _FieldCallback
    scene = room_scene()
    nlp = TrajectoryNLP(scene, 4, refined_weights(scene, 1), m=5, obstacles=(), fields=(map_field(scene.maps[0]),))
    f, g, grad = nlp.value_functions()
    for fun in (f, grad):
        for i in (2, 3):  # FV, P0
            assert all(fun.sparsity_jac(i, o).nnz() == 0 for o in range(fun.n_out()))
    assert g.sparsity_jac(2, 0).nnz() > 0  # the rows do read them
    start = straight_line(scene, 1, 12.0)
    x = nlp.pack(start.ctrl, start.law)
    _, p, *_ = nlp.pose("min_time", start.ctrl, start.law)
    p = np.concatenate([p, [1.0, 1e-6]]) if p.size == nlp._p.shape[0] else p
    p = p[:nlp._p.shape[0] + 2]
    calls = []
    real = _FieldCallback.eval_buffer
    monkeypatch.setattr(_FieldCallback, "eval_buffer", lambda self, arg, res: calls.append(1) or real(self, arg, res))
    for fun in (f, grad):
        through = nlp.with_fields(fun, 2)(x, p)
        n = len(calls)
        skipped = nlp.with_fields(fun, 2, uses_fields=False)(x, p)
        assert len(calls) == n > 0  # the callback is not called
        through = through if isinstance(through, (list, tuple)) else [through]
        skipped = skipped if isinstance(skipped, (list, tuple)) else [skipped]
        for a, b in zip(through, skipped):
            np.testing.assert_array_equal(np.array(a), np.array(b))
    if native.compiler() is not None:  # the compiled objective the solvers take: the same value
        nlp.derivatives()
        F = nlp._values[0]
        n = len(calls)
        np.testing.assert_allclose(np.array(F(x, p)), np.array(nlp.with_fields(f, 2)(x, p)), rtol=1e-13)
        assert len(calls) == n + 1  # only the uncompiled reference's call


@pytest.mark.slow  # compiles the NLP's library (10-20 s on a loaded machine)
def test_the_compiled_positions_are_the_virtual_machines_to_the_bit(compiled):
    # on a map the samples' positions (where the fields' callback is asked) are compiled into the
    # derivatives' library with the rest: the same operations as CasADi's virtual machine evaluates,
    # so the same numbers to the bit (the fronts of a map's plans unchanged), at random variables
    if native.compiler() is None:
        pytest.skip("no C compiler")
    scene = room_scene()
    nlp = TrajectoryNLP(scene, 4, refined_weights(scene, 1), m=5, obstacles=(), fields=(map_field(scene.maps[0]),))
    virtual = nlp._positions
    nlp.derivatives()
    if not nlp.compiled:
        pytest.skip("the library did not build")
    assert virtual.class_name() == "MXFunction" and nlp._positions.class_name() == "External"
    start = straight_line(scene, 1, 12.0)
    x = nlp.pack(start.ctrl, start.law)
    _, p, *_ = nlp.pose("min_time", start.ctrl, start.law)
    p = p[:nlp._p.shape[0]]
    rng = np.random.default_rng(3)
    for _ in range(20):
        xr = x * (1.0 + 0.05 * rng.standard_normal(x.size))
        np.testing.assert_array_equal(np.array(nlp._positions(xr, p)), np.array(virtual(xr, p)))
    # IPOPT's interface differentiates them (its gradient of the Lagrangian in the parameters): the
    # solvers build, and a solve runs
    sol = nlp.solve("min_effort", start.ctrl, start.law, T=12.0)
    assert np.all(np.isfinite(sol.x)) and sol.iterations > 0
