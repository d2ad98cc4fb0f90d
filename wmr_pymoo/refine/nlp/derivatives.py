"""The refinement NLP's derivatives: the Hessian of the Lagrangian, the Jacobian of the rows and the
objective's gradient assembled block by block (a block: one sample, or one span) through the constant
map from the variables to each span's local inputs, their C code generation, and the compile step
(``native``), which falls back to CasADi's virtual machine where no compiler is found.
"""
from __future__ import annotations

import re
import time

import casadi as ca
import numpy as np

from wmr_pymoo.refine import native
from wmr_pymoo.refine.nlp.formulation import NLPFormulation

#: The generated functions compiled at ``native.FLAGS``' -O1 (a name pattern); every other one at -O0
#: (``unoptimized``).  These are the per-sample blocks and their loops over the samples (CasADi's
#: ``map``), the same code whatever the span count, where an iteration's evaluations spend their time
#: (with CasADi's sparse helpers, ``casadi_mtimes`` and the like, which keep -O1 too).  The rest -- the
#: assembly over the spans (the products with the constant map L, the junctions' rows), the reverse
#: derivatives IPOPT's interface evaluates once per solve -- grows with the span count, and gcc spent
#: most of its time there: the 100 m warehouse's pair 1 (50 spans) compiled in 14.1-16.8 s of CPU at
#: -O1 throughout, 5.6-7.8 s so; its Hessian, Jacobian and rows took as long an evaluation within the
#: loaded machine's spread (Hessian 3.2-4.4 ms either way), to the same bits (gcc keeps IEEE
#: arithmetic at every level: no fast-math, and no FMA contraction on x86-64's base instruction set).
OPTIMIZED = re.compile(r"(map\d+_)?(block_hess|block_jac|block_grad|position)")

#: A generated function's head: CasADi's comment "/* NAME:(inputs)->(outputs) */", then its definition.
_HEAD = re.compile(r"(/\* ([A-Za-z0-9_]+):\(.*?\)->\(.*?\) \*/\n)(static int casadi_f\d+\(|"
                   r"CASADI_SYMBOL_EXPORT int [A-Za-z0-9_]+\()")


def unoptimized(source: str, keep: re.Pattern = OPTIMIZED) -> str:
    """CasADi's generated C ``source`` with every generated function whose name ``keep`` does not match
    (in full) marked for gcc's -O0 (``__attribute__((optimize("O0")))``; clang ignores it)."""
    return _HEAD.sub(lambda m: m.group(0) if keep.fullmatch(m.group(2)) else
                     f'{m.group(1)}__attribute__((optimize("O0"))) {m.group(3)}', source)


class NLPDerivatives(NLPFormulation):
    """``NLPFormulation`` with the derivatives IPOPT is given (``derivatives``: compiled where a C
    compiler is found)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._derivs = None  # the Hessian and the Jacobian as the solvers evaluate them (``derivatives``)
        self._values = None  # the objective, the rows and the gradient, when compiled (``derivatives``)
        self.compiled, self.compile_time = False, 0.0  # whether they are compiled C, and the time it took

    def _local_block(self, per_sample: bool) -> tuple:
        """SX symbols of a block's inputs and, in them, the block's rows and effort (weighted by
        Simpson's rule).  A block is one sample (``per_sample``: inputs its span's local inputs z (8
        path power coefficients, d - 1 inner Bernstein coefficients, h, t0), the denominator
        coefficients wd, the margins, its local times and its quadrature weight; small enough for the C
        compiler to optimize) or a whole span (inputs z, wd and the margins; its samples' common
        subexpressions, the speeds each sample reads at its neighbours, merged: fewer operations for
        CasADi's virtual machine, but one straight block of about 10^5 statements for a compiler)."""
        nz = 8 + self.d - 1 + 2
        z, wd, margins = ca.SX.sym("z", nz), ca.SX.sym("wd", 4), ca.SX.sym("margins", 5)
        b = ca.vertcat(0.0, z[8:nz - 2], 1.0)
        if self.fields and not per_sample:
            raise ValueError("maps' fields need per-sample blocks")
        if per_sample:
            xs, weight = ca.SX.sym("x", 3), ca.SX.sym("w")
            extra = [ca.SX.sym("field", 6 * len(self.fields)), ca.SX.sym("p0", 2)] if self.fields else []
            rows, effort = self._sample(z[:8], wd, b, z[-2], z[-1], margins, xs, *extra)
            return [z, wd, margins, xs, weight] + extra, rows, weight * effort
        _, X, quad = self._samples()
        out = [self._sample(z[:8], wd, b, z[-2], z[-1], margins, X[:, k]) for k in range(self.m)]
        rows = ca.vertcat(*[o[0] for o in out])
        effort = sum(float(quad[0, k]) * out[k][1] for k in range(self.m))
        rows, effort = ca.cse([rows, effort])
        return [z, wd, margins], rows, effort

    def _block_arguments(self, Z, margins, per_sample: bool, field_inputs=()) -> tuple:
        """The arguments of the blocks' functions mapped over all blocks (spans major), and the number
        of blocks per span; ``field_inputs``: the maps' (values (6 n_maps, S m), positions (2, S m))."""
        if not per_sample:
            return [Z, self._wd, margins], 1
        span, X, quad = self._samples()
        idx = span.tolist()
        return [Z[:, idx], self._wd[:, idx], margins[:, idx], X, quad, *field_inputs], self.m

    def _field_symbols(self) -> list:
        """Symbols of the maps' values and positions at the samples (``_block_arguments``), or none."""
        if not self.fields:
            return []
        n = self.S * self.m
        return [ca.MX.sym("FV", 6 * len(self.fields), n), ca.MX.sym("P0", 2, n)]

    def with_fields(self, f: ca.Function, n_lead: int, uses_fields: bool = True) -> ca.Function:
        """``f`` (inputs: its first ``n_lead`` (x, p, ...), then the maps' values and positions) as the
        solvers call it: the positions from (x, p) (``positions``), the fields there (``field_values``).
        ``uses_fields`` False: ``f``'s outputs do not depend on those inputs (the objective and its
        gradient: the travel time and the effort), which get zeros, so that IPOPT's calls of the
        objective neither compute the positions nor call the fields' callback."""
        if not self.fields:
            return f
        args = [ca.MX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(n_lead)]
        if uses_fields:
            P0 = self._positions(args[0], args[1][:self._p.shape[0]])
            out = f(*args, self.field_values(P0), P0)
        else:
            out = f(*args, *(ca.DM.zeros(f.sparsity_in(i)) for i in range(n_lead, f.n_in())))
        return ca.Function(f.name(), args, list(out) if isinstance(out, (list, tuple)) else [out],
                           [f.name_in(i) for i in range(n_lead)], [f.name_out(i) for i in range(f.n_out())])

    def _span_sums(self, per_span: int, width: int) -> ca.DM:
        """The sparse matrix that sums, right-multiplied, each span's ``per_span`` consecutive blocks of
        ``width`` columns (spans major) into one block per span."""
        return ca.sparsify(ca.DM(np.kron(np.kron(np.eye(self.S), np.ones((per_span, 1))), np.eye(width))))

    def _block_hessian(self, per_sample: bool) -> ca.Function:
        """The lower triangle of the Hessian of one block's Lagrangian (its rows weighted by lam, its
        effort by sigma) in its span's local inputs z, as an SX Function (block inputs..., lam, sigma)."""
        inputs, rows, effort = self._local_block(per_sample)
        sigma = ca.SX.sym("sigma")
        lam = ca.SX.sym("lam", rows.shape[0])
        H = ca.hessian(ca.dot(lam, rows) + sigma * effort, inputs[0])[0]
        return ca.Function("block_hess", [*inputs, lam, sigma], [ca.tril(H)])

    def _span_inputs(self):
        """Symbols (x, p) of ``problem()``'s variables and parameters, the spans' local inputs Z
        (nz, S) in them, the constant Jacobian L (nz S, nx) of vec(Z) in x (Z is affine in x), and
        the margins (the last 5 parameters before the weights) repeated for the S spans."""
        nx, np_ = self._x.shape[0], self._p.shape[0]
        x, p = ca.MX.sym("x", nx), ca.MX.sym("p", np_ + 2)
        L = ca.jacobian(ca.vec(self._z), self._x)
        if ca.depends_on(L, ca.vertcat(self._x, self._p)):
            raise AssertionError("the spans' inputs are not affine in the variables")
        L = ca.sparsify(ca.Function("L", [self._x, self._p], [L])(np.zeros(nx), np.zeros(np_)))
        Z = ca.reshape(ca.Function("z", [self._x, self._p], [ca.vec(self._z)])(x, p[:np_]), self._z.shape[0], self.S)
        return x, p, Z, L, ca.repmat(p[np_ - 5:np_], 1, self.S)

    def _rest(self) -> tuple:
        """SX symbols x and p (without the objective's weights) and, in them, the rows after the spans'
        (junctions, ends, headings, and the last row T - T_target of ``problem()``)."""
        nr = self._n_span_rows * self.S
        rest = ca.Function("rest", [self._x, self._p], [ca.vertcat(self._g_rest, self._T - self._p[0])]).expand()
        xs, ps = ca.SX.sym("x", self._x.shape[0]), ca.SX.sym("p", self._p.shape[0])
        return xs, ps, rest(xs, ps)

    def hessian_function(self, per_sample: bool = True) -> ca.Function:
        """The upper triangle of the Hessian of ``problem()``'s Lagrangian, (x, p, lam_f, lam_g), as
        IPOPT takes it: assembled from the blocks' Hessians in their spans' local inputs
        (``_block_hessian``, mapped over the samples, or over the spans) through the constant map L from
        the variables to those inputs, plus the Hessian of the other rows (the junctions'
        continuity).  The same matrix as CasADi's own Hessian of the expanded NLP, in fewer operations."""
        x, p, Z, L, margins = self._span_inputs()
        nx, np_, ng = self._x.shape[0], self._p.shape[0], self._g.shape[0] + 1
        S, nz, nr = self.S, self._z.shape[0], self._n_span_rows
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", ng)
        sigma = lam_f * p[np_ + 1]  # the objective is w_T T + w_E effort
        fsym = self._field_symbols()
        args, per_span = self._block_arguments(Z, margins, per_sample, fsym)
        Hm = self._block_hessian(per_sample).map(S * per_span)(
            *args, ca.reshape(lam_g[:nr * S], nr // per_span, S * per_span), sigma)
        if per_span > 1:  # each span's Hessian, the sum of its blocks'
            Hm = ca.mtimes(Hm, self._span_sums(per_span, nz))
        H = ca.MX(nx, nx)
        for s in range(S):
            Hs = Hm[:, s * nz:(s + 1) * nz]
            Hs = Hs + Hs.T - ca.diag(ca.diag(Hs))
            Ls = L[s * nz:(s + 1) * nz, :]
            H += ca.mtimes(Ls.T, ca.mtimes(Hs, Ls))
        xs, ps, rest = self._rest()
        ls = ca.SX.sym("lam", ng - nr * S)
        rest_hess = ca.Function("rest_hess", [xs, ps, ls], [ca.hessian(ca.dot(ls, rest), xs)[0]])
        H += rest_hess(x, p[:np_], lam_g[nr * S:])
        return ca.Function("hess_lag", [x, p, lam_f, lam_g, *fsym], [ca.triu(H)],
                           ["x", "p", "lam_f", "lam_g"] + ["FV", "P0"][:len(fsym)], ["triu_hess_gamma_x_x"])

    def jacobian_function(self, per_sample: bool = True) -> ca.Function:
        """``problem()``'s rows g and their Jacobian, (x, p) -> (g, jac_g_x), as IPOPT takes them:
        each block's rows and their Jacobian in its span's local inputs (mapped over the blocks) times
        the constant map L, then the other rows'."""
        x, p, Z, L, margins = self._span_inputs()
        np_, S, nz = self._p.shape[0], self.S, self._z.shape[0]
        inputs, rows, _ = self._local_block(per_sample)
        block_jac = ca.Function("block_jac", inputs, [rows, ca.jacobian(rows, inputs[0])])
        fsym = self._field_symbols()
        args, per_span = self._block_arguments(Z, margins, per_sample, fsym)
        R, Jm = block_jac.map(S * per_span)(*args)
        xs, ps, rest = self._rest()
        rest_jac = ca.Function("rest_jac", [xs, ps], [rest, ca.jacobian(rest, xs)])
        g_rest, J_rest = rest_jac(x, p[:np_])
        # a span's rows, block after block, times the map L from the variables to its local inputs
        J = ca.vertcat(*[ca.mtimes(ca.vertcat(*ca.horzsplit(Jm[:, s * per_span * nz:(s + 1) * per_span * nz], nz)),
                                   L[s * nz:(s + 1) * nz, :]) for s in range(S)], J_rest)
        return ca.Function("jac_g", [x, p, *fsym], [ca.vertcat(ca.vec(R), g_rest), J],
                           ["x", "p"] + ["FV", "P0"][:len(fsym)], ["g", "jac_g_x"])

    def value_functions(self, per_sample: bool = True) -> tuple:
        """``problem()``'s objective, rows and objective gradient as the solvers evaluate them where
        they are compiled: (x, p) -> f, (x, p) -> g and (x, p) -> (f, grad_f_x), block by block like
        the derivatives (the travel time T is linear in x, the effort the sum of the blocks', its
        gradient each block's in its span's local inputs times the map L)."""
        x, p, Z, L, margins = self._span_inputs()
        np_, S, nz, nx = self._p.shape[0], self.S, self._z.shape[0], self._x.shape[0]
        inputs, rows, effort = self._local_block(per_sample)
        block_grad = ca.Function("block_grad", inputs, [rows, effort, ca.gradient(effort, inputs[0])])
        fsym = self._field_symbols()
        args, per_span = self._block_arguments(Z, margins, per_sample, fsym)
        R, E, Gm = block_grad.map(S * per_span)(*args)
        xs, ps, rest = self._rest()
        g = ca.vertcat(ca.vec(R), ca.Function("rest_g", [xs, ps], [rest])(x, p[:np_]))
        dT = ca.Function("dT", [self._x, self._p], [ca.jacobian(self._T, self._x)])(np.zeros(nx), np.zeros(np_))
        w = p[np_:np_ + 2]
        f = w[0] * ca.mtimes(dT, x) + w[1] * ca.sum2(E)
        # each span's effort gradient in its local inputs, the sum of its blocks'
        per_span_grad = ca.mtimes(Gm, self._span_sums(per_span, 1))
        grad = w[0] * dT.T + w[1] * ca.mtimes(L.T, ca.vec(per_span_grad))
        names = ["x", "p"] + ["FV", "P0"][:len(fsym)]
        return (ca.Function("nlp_f", [x, p, *fsym], [f], names, ["f"]),
                ca.Function("nlp_g", [x, p, *fsym], [g], names, ["g"]),
                ca.Function("grad_f", [x, p, *fsym], [f, grad], names, ["f", "grad_f_x"]))


    def derivatives(self) -> tuple:
        """``hessian_function()`` and ``jacobian_function()`` as the solvers evaluate them: compiled to
        C (``native.shared_library``; cached, a few seconds the first time) unless no compiler is
        found, then by CasADi's virtual machine (the same values, 7-8 times slower); built at the
        first call (or the first solve).  The same library holds ``value_functions()`` (then kept for
        the solvers, which otherwise evaluate the expanded NLP's objective and rows)."""
        if self._derivs is None:
            path = None
            if native.compiler() is not None:  # per sample: small functions, which compile well
                H, J, values = self.hessian_function(), self.jacobian_function(), self.value_functions()
                gen = ca.CodeGenerator("derivatives.c", {"with_header": False})
                # with the reverse derivatives of the objective and the rows (IPOPT's interface builds
                # its gradient of the Lagrangian in the parameters from them, once per solve)
                # and, on a map, the samples' positions, where the fields' callback is asked (CasADi's
                # virtual machine took 70-110 us a call on arena_1, 3.6 calls an iteration; compiled the
                # same values to the bit, ``tests/refine/test_nlp_fields.py``), with their reverse
                # derivative (for that gradient of the Lagrangian)
                maps = [self._positions, self._positions.reverse(1)] if self.fields else []
                for f in (H, J, *values, values[0].reverse(1), values[1].reverse(1), *maps):
                    gen.add(f)
                t0 = time.perf_counter()
                path = native.shared_library(unoptimized(gen.dump()), "derivatives")
                self.compile_time = time.perf_counter() - t0  # wall time (compiling, or finding it in the cache)
            if path is not None:
                virtual = getattr(self, "_positions", None)
                try:
                    if self.fields:  # before ``with_fields``, which calls it
                        self._positions = ca.external(virtual.name(), path)
                    self._derivs = (self.with_fields(ca.external(H.name(), path), 4),
                                    self.with_fields(ca.external(J.name(), path), 2))
                    # the objective (nlp_f) and its gradient (grad_f) do not depend on the fields
                    # (``tests/refine/test_nlp_fields.py`` checks their Jacobians' sparsity); the rows do
                    self._values = tuple(self.with_fields(ca.external(f.name(), path), 2, uses_fields=k == 1)
                                         for k, f in enumerate(values))
                except RuntimeError:  # a library that does not load (a damaged cache file): CasADi's
                    self._values, path = None, None
                    if self.fields:
                        self._positions = virtual
            if path is None:  # CasADi's virtual machine: per span, with fewer operations (maps: per sample)
                per = bool(self.fields)
                self._derivs = (self.with_fields(self.hessian_function(per_sample=per), 4),
                                self.with_fields(self.jacobian_function(per_sample=per), 2))
            self.compiled = path is not None
        return self._derivs
