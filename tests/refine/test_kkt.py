"""IPOPT's KKT solver of ``refine/kkt.c``: solutions and inertia against dense linear algebra, and
IPOPT's solves with it against MUMPS."""
import ctypes
import os
import shutil

import numpy as np
import pytest

casadi = pytest.importorskip("casadi")

from wmr_pymoo.refine import kkt, native  # noqa: E402
from wmr_pymoo.refine.nlp import CASADI_BLAS  # noqa: E402

pytestmark = pytest.mark.skipif((shutil.which("cc") is None and shutil.which("gcc") is None)
                                or not os.path.isfile(CASADI_BLAS), reason="no C compiler or CasADi's LAPACK")

INT, DBL = ctypes.POINTER(ctypes.c_int), ctypes.POINTER(ctypes.c_double)


@pytest.fixture
def compiled_env(tmp_path, monkeypatch):
    monkeypatch.setenv("WMR_PYMOO_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("WMR_PYMOO_COMPILE", "1")


@pytest.fixture
def library(compiled_env, monkeypatch):
    monkeypatch.delenv("CC", raising=False)
    path = kkt.library(CASADI_BLAS)
    assert path is not None
    return ctypes.CDLL(path)


def _i(a):
    return a.ctypes.data_as(INT)


def _d(a):
    return a.ctypes.data_as(DBL)


class MA27:
    """The calling sequence of IPOPT's Ma27TSolverInterface, through ctypes."""

    def __init__(self, lib, rows, cols):
        self.lib, self.n, self.nz = lib, int(max(rows.max(), cols.max())) + 1, len(rows)
        self.irn, self.icn = (np.ascontiguousarray(a, dtype=np.int32) + 1 for a in (rows, cols))
        self.icntl, self.cntl = np.zeros(30, np.int32), np.zeros(5)
        lib.ma27id_(_i(self.icntl), _d(self.cntl))
        self.ikeep, info = np.zeros(3 * self.n, np.int32), np.zeros(20, np.int32)
        iw, iw1 = np.zeros(1, np.int32), np.zeros(2 * self.n, np.int32)
        n, nz, liw, nsteps, iflag, ops = (ctypes.c_int(self.n), ctypes.c_int(self.nz), ctypes.c_int(1),
                                          ctypes.c_int(0), ctypes.c_int(0), ctypes.c_double(0))
        lib.ma27ad_(ctypes.byref(n), ctypes.byref(nz), _i(self.irn), _i(self.icn), _i(iw), ctypes.byref(liw),
                    _i(self.ikeep), _i(iw1), ctypes.byref(nsteps), ctypes.byref(iflag), _i(self.icntl),
                    _d(self.cntl), _i(info), ctypes.byref(ops))
        assert iflag.value == 0
        self.la, self.liw, self.nsteps = int(info[4]), int(info[5]), nsteps.value

    def factorize(self, values, la=None):
        """INFO after MA27BD on ``values`` (the factor is kept for ``solve``)."""
        self.a = np.zeros(la or self.la)
        self.a[:self.nz] = values
        self.iw, info = np.zeros(self.liw, np.int32), np.zeros(20, np.int32)
        iw1 = np.zeros(2 * self.n, np.int32)
        n, nz, la_, liw, nsteps, self.maxfrt = (ctypes.c_int(v) for v in (self.n, self.nz, len(self.a), self.liw,
                                                                           self.nsteps, 0))
        self.lib.ma27bd_(ctypes.byref(n), ctypes.byref(nz), _i(self.irn), _i(self.icn), _d(self.a), ctypes.byref(la_),
                         _i(self.iw), ctypes.byref(liw), _i(self.ikeep), ctypes.byref(nsteps),
                         ctypes.byref(self.maxfrt), _i(iw1), _i(self.icntl), _d(self.cntl), _i(info))
        return info

    def solve(self, rhs):
        x = np.array(rhs, dtype=float)
        w, iw1, info = np.zeros(max(self.maxfrt.value, 1)), np.zeros(self.nsteps, np.int32), np.zeros(20, np.int32)
        n, la, liw, nsteps = (ctypes.c_int(v) for v in (self.n, len(self.a), self.liw, self.nsteps))
        self.lib.ma27cd_(ctypes.byref(n), _d(self.a), ctypes.byref(la), _i(self.iw), ctypes.byref(liw), _d(w),
                         ctypes.byref(self.maxfrt), _d(x), _i(iw1), ctypes.byref(nsteps), _i(self.icntl), _i(info))
        return x


def augmented(rng, n=9, mc=2, md=25, per_row=3, indefinite=False, sigma_s=None, dc=0.0):
    """IPOPT's augmented system [[W + Sx, 0, Jc', Jd'], [0, Ss, 0, -I], [Jc, 0, -dc, 0], [Jd, -I, 0, -dc]]
    as a dense matrix and as triplets of its lower triangle (each diagonal entry split into two
    duplicates, as IPOPT passes the Hessian's and the barrier's diagonal separately)."""
    W = rng.normal(size=(n, n))
    W = W @ W.T + n * np.eye(n) if not indefinite else (W + W.T) / 2
    Jc = rng.normal(size=(mc, n))
    Jd = np.zeros((md, n))
    for i in range(md):
        Jd[i, rng.choice(n, per_row, replace=False)] = rng.normal(size=per_row)
    Ss = np.exp(rng.uniform(-12, 12, md)) if sigma_s is None else sigma_s  # inactive to strongly active rows
    N = n + md + mc + md
    K = np.zeros((N, N))
    x, s, yc, yd = np.arange(n), n + np.arange(md), n + md + np.arange(mc), n + md + mc + np.arange(md)
    K[np.ix_(x, x)] = W
    K[s, s] = Ss
    K[np.ix_(yc, x)], K[np.ix_(x, yc)] = Jc, Jc.T
    K[np.ix_(yd, x)], K[np.ix_(x, yd)] = Jd, Jd.T
    K[yd, s] = K[s, yd] = -1.0
    K[yc, yc] = K[yd, yd] = -dc
    r, c = np.nonzero(np.tril(K, -1))
    d = np.arange(N)
    rows, cols = np.concatenate([r, d, d]), np.concatenate([c, d, d])
    vals = np.concatenate([K[r, c], K[d, d] / 4, 3 * K[d, d] / 4])
    perm = rng.permutation(len(rows))  # in no particular order; some entries given as (col, row)
    rows, cols, vals = rows[perm], cols[perm], vals[perm]
    flip = rng.random(len(rows)) < 0.5
    rows, cols = np.where(flip, cols, rows), np.where(flip, rows, cols)
    return K, rows, cols, vals, mc + md


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("indefinite", [False, True])
def test_solution_and_inertia_equal_dense_linear_algebra(library, seed, indefinite):
    rng = np.random.default_rng(seed)
    K, rows, cols, vals, m = augmented(rng, indefinite=indefinite, dc=0.0 if seed % 2 else 1e-8)
    solver = MA27(library, rows, cols)
    info = solver.factorize(vals)
    assert info[0] == 0
    eig = np.linalg.eigvalsh(K)
    assert np.min(np.abs(eig)) > 1e-9 * np.max(np.abs(eig))  # nonsingular, so the inertia is well defined
    assert info[14] == np.count_nonzero(eig < 0)
    if not indefinite:
        assert info[14] == m  # the inertia IPOPT asks for: one negative eigenvalue per constraint row
    for _ in range(2):  # the factor is reused for more right-hand sides
        b = rng.normal(size=len(K))
        x = solver.solve(b)
        np.testing.assert_allclose(K @ x, b, rtol=0, atol=1e-8 * np.abs(b).max() * np.linalg.cond(K) ** 0.5)
        np.testing.assert_allclose(x, np.linalg.solve(K, b), rtol=1e-6, atol=1e-9 * np.abs(x).max())


@pytest.mark.parametrize("n", [3, 12])  # 3: too small to keep the counts in IKEEP, counted again
def test_a_matrix_without_leaves_is_solved_densely(library, n):
    rng = np.random.default_rng(7)
    A = rng.normal(size=(n, n))
    K = A + A.T
    r, c = np.tril_indices(n)
    solver = MA27(library, r, c)
    assert list(solver.ikeep[:n]) == [3] * n  # all core
    info = solver.factorize(K[r, c])
    assert info[0] == 0 and info[14] == np.count_nonzero(np.linalg.eigvalsh(K) < 0)
    b = rng.normal(size=n)
    np.testing.assert_allclose(solver.solve(b), np.linalg.solve(K, b), rtol=1e-9)


def test_a_zero_pivot_is_reported_singular_and_small_workspace_asks_for_more(library):
    rng = np.random.default_rng(3)
    sigma = np.exp(rng.uniform(-3, 3, 25))
    sigma[4] = 0.0  # a slack with no barrier term: its fixed pivot is zero
    K, rows, cols, vals, m = augmented(rng, sigma_s=sigma)
    solver = MA27(library, rows, cols)
    assert solver.factorize(vals)[0] == -5  # MA27's "singular": IPOPT perturbs the diagonal and retries
    sigma[4] = 1.0
    K, rows, cols, vals, m = augmented(np.random.default_rng(3), sigma_s=sigma)
    solver = MA27(library, rows, cols)
    info = solver.factorize(vals, la=solver.nz + 1)
    assert info[0] == -4 and info[1] == solver.la  # LA too small: the size it needs
    assert solver.factorize(vals)[0] == 0


def test_ipopt_with_the_solver_reaches_mumps_solution_in_as_many_iterations(compiled_env):
    # a nonconvex NLP with many inequality rows (some active) and equality rows
    x = casadi.SX.sym("x", 20)
    rng = np.random.default_rng(0)
    A = rng.normal(size=(300, 20))
    f = casadi.sumsqr(x - 1) + 0.3 * casadi.sum1(casadi.sin(3 * x)) + x[0] ** 4
    g = casadi.vertcat(casadi.mtimes(A, x), casadi.sumsqr(x) - 4, x[0] * x[1] + x[2])
    lbg, ubg = np.r_[-np.full(300, 2.5), -np.inf, 0.5], np.r_[np.full(300, 2.5), 0.0, 0.5]
    runs = []
    for extra in ({}, kkt.options(CASADI_BLAS)):
        S = casadi.nlpsol("s", "ipopt", {"x": x, "f": f, "g": g},
                          dict({"ipopt.print_level": 0, "print_time": 0, "ipopt.sb": "yes"}, **extra))
        r = S(x0=np.zeros(20), lbg=lbg, ubg=ubg)
        runs.append((S.stats()["return_status"], S.stats()["iter_count"], np.array(r["x"]).ravel(),
                     np.array(r["lam_g"]).ravel()))
    (st0, it0, x0, l0), (st1, it1, x1, l1) = runs
    assert st0 == st1 == "Solve_Succeeded" and it0 == it1
    assert np.count_nonzero(np.abs(l0) > 1e-6) >= 3  # rows are active at the solution
    np.testing.assert_allclose(x1, x0, atol=1e-8)
    np.testing.assert_allclose(l1, l0, atol=1e-6)


def test_options_select_the_library_and_fall_back_to_mumps(compiled_env, tmp_path, monkeypatch):
    opts = kkt.options(CASADI_BLAS)
    assert opts["ipopt.linear_solver"] == "ma27" and opts["ipopt.hsllib"].startswith(str(tmp_path / "cache"))
    assert kkt.options(str(tmp_path / "no-such-blas.so")) == {}
    assert kkt.options(CASADI_BLAS, core=kkt.MAX_CORE) == opts  # a dense core of that size: still chosen
    assert kkt.options(CASADI_BLAS, core=kkt.MAX_CORE + 1) == {}  # larger: MUMPS
    bad = tmp_path / "kkt-damaged.so"
    bad.write_text("not a shared library")
    monkeypatch.setattr(native, "shared_library", lambda source, name, link=(): str(bad))
    assert kkt.options(CASADI_BLAS) == {}
    monkeypatch.undo()
    monkeypatch.setenv("WMR_PYMOO_COMPILE", "0")
    assert kkt.options(CASADI_BLAS) == {}
