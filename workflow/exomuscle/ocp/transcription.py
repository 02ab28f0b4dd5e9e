"""Direct collocation of a declared problem, with exact derivatives assembled from one collocation point.

Everything nonlinear happens at one collocation point: the dynamics residual Σ required − Σ applied, the path
constraints and the objective integrands, all functions of that point's states x, algebraic variables a and
acting controls u, of the problem's parameters z (time-invariant: the same variables at every point, so their
entries of the gradient and the Hessian sum over the points), and of the task data sampled there. The collocation equations Σ_r C[r, j] X_r − h ẋ_j = 0
(ẋ the state's declared derivative block) and the continuity equations are linear in the decision vector.

So the constraint Jacobian is a constant (the linear rows) plus one small block per point, and the Lagrangian
Hessian a sum of one block per point (the blocks of an interval's points overlap on its controls when they are
constant per interval). Differentiating one point in SX and mapping it over the grid builds in about a second,
where nlpsol's `expand` colours and differentiates the whole 7 500-variable graph (20 s at N=50); the small point
functions also evaluate faster than one big expanded graph (their work vectors stay in cache), and they compile to
C in seconds (compile_cache). `benchmarks/ocp_levers.py --sections derivatives` times both ways. The rows of one interval are, point after point, the collocation
rows of its states then the point's rows (dynamics residual, then path constraints); the continuity rows follow
all intervals.

The rate terms (parts.RateTerm) are the one part of the objective that couples neighbouring control columns: each
is |D w|² with D a constant sparse difference matrix, so its gradient 2 p DᵀD w and its constant Hessian 2 p DᵀD
are added to the assembled ones as they are, outside the point functions.
"""
from __future__ import annotations

from functools import reduce
from operator import add

import casadi as ca
import numpy as np

from exomuscle.ocp.grid import RadauGrid
from exomuscle.ocp.layout import Layout
from exomuscle.ocp.parts import APPLIED, REQUIRED, Point, Problem


class PointFunctions:
    """The point function of a problem, (x, a, u, z, data channels..., constants..., w) -> (rows, terms), and the Newton
    models of the terms that declare one, as (same inputs) -> their (ny, ny) Hessian in y = [x, a, u, z]."""

    def __init__(self, problem: Problem, layout: Layout, channel_sizes: dict[str, int]):
        nx, na, nu, nz = layout.nx, layout.na, layout.nu, layout.nz
        x, a, u, z = ca.SX.sym("x", nx), ca.SX.sym("a", na), ca.SX.sym("u", nu), ca.SX.sym("z", nz)
        w = ca.SX.sym("w")  # quadrature weight B_j h
        self.ny = nx + na + nu + nz
        variables, self.y_rows = {}, {}
        for blocks, symbol, start in ((problem.states, x, 0), (problem.algebraic, a, nx),
                                      (problem.controls, u, nx + na), (problem.parameters, z, nx + na + nu)):
            for b in blocks:
                rows = layout.rows[b.name]
                value = symbol[rows]
                variables[b.name] = value * ca.DM(b.scale) if b.scaled else value
                self.y_rows[b.name] = np.arange(start + rows.start, start + rows.stop)
        point = Point(variables, channel_sizes, w, {c.name: c.size for c in problem.constants})
        required = [d.force(point) for d in problem.dynamics if d.kind == REQUIRED]
        applied = [d.force(point) for d in problem.dynamics if d.kind == APPLIED]
        residual = reduce(add, required) - reduce(add, applied) if applied else reduce(add, required)
        n_coordinates = len(problem.coordinates)
        if residual.shape != (n_coordinates, 1):
            raise ValueError(f"problem {problem.name}: the dynamics contributions have shape {residual.shape}, "
                             f"expected ({n_coordinates}, 1): one generalised force per coordinate")
        rows = ca.vertcat(residual, *[c.expression(point) for c in problem.constraints])
        terms = ca.vertcat(*[w * t.integrand(point) for t in problem.terms])
        models = {i: self._embedded(problem, t.newton_model, point, w) for i, t in enumerate(problem.terms)
                  if t.newton_model}
        # Inverse dynamics and the muscle paths build the same rotations from q separately: merging the common
        # subexpressions (same values, computed once) cuts the residual from 4 200 to 2 800 instructions, and its
        # Jacobian and Hessian by 20 % and 16 %, which is compile and evaluation time saved (source not recorded;
        # Function.n_instructions() of the point functions with and without cse gives them).
        rows, terms = ca.cse(rows), ca.cse(terms)
        channels, constants = point.channels, point.constants
        self.channel_names, self.constant_names = list(channels), list(constants)
        self.inputs = [x, a, u, z, *channels.values(), *constants.values(), w]
        names = ["x", "a", "u", "z", *self.channel_names, *[f"constant_{c}" for c in self.constant_names], "w"]
        self.point = ca.Function("point", self.inputs, [rows, terms], names, ["rows", "terms"])
        self.newton_models = {i: ca.Function(f"newton_model_{i}", self.inputs, [H], names, ["hessian"])
                              for i, H in models.items()}
        self.n_rows, self.n_terms = rows.shape[0], terms.shape[0]
        self.n_residual = n_coordinates

    def _embedded(self, problem: Problem, model, point: Point, w: ca.SX) -> ca.SX:
        """w · the model's block Hessian, placed in y = [x, a, u] (and scaled with its block)."""
        rows = self.y_rows[model.block]
        block = model.hessian(point)
        declared = problem.block(model.block)
        if declared.scaled:
            block = ca.diag(ca.DM(declared.scale)) @ block @ ca.diag(ca.DM(declared.scale))
        H = ca.SX(self.ny, self.ny)
        H[int(rows[0]):int(rows[-1]) + 1, int(rows[0]):int(rows[-1]) + 1] = w * block
        return H


class Collocation:
    """The NLP of a problem on a grid: g = lin·w + place·vec(point rows), f = p · Σ terms, their bounds, and the
    point functions' inputs mapped over the grid. `derivatives()` gives nlpsol's grad_f, jac_g and hess_lag
    assembled from the point (the structured path); without them nlpsol differentiates f and g itself."""

    def __init__(self, problem: Problem, layout: Layout, grid: RadauGrid, fns: PointFunctions,
                 channels: dict[str, np.ndarray], w: ca.MX, p: ca.MX):
        self.problem, self.layout, self.grid, self.fns = problem, layout, grid, fns
        nx, d, N = layout.nx, grid.degree, grid.n_intervals
        self.P = grid.n_points
        self.n_w = layout.n_w
        self.n_point_rows = fns.n_rows
        self.n_eq = d * (nx + self.n_point_rows)          # equations of one interval
        self.n_g = N * self.n_eq + nx * N                 # + continuity
        self.columns = layout.point_columns()
        self.point_rows = self._point_rows()
        self.lin = ca.DM.triplet(*self._linear_part(), self.n_g, self.n_w)
        n_rows = self.n_point_rows * self.P
        self.place = ca.DM.triplet(self.point_rows.ravel().tolist(), list(range(n_rows)), [1.0] * n_rows, self.n_g,
                                   n_rows)
        self.w, self.p = w, p
        self.channels = [ca.DM(channels[name].T) for name in fns.channel_names]
        self.constant_rows = self._constant_rows(problem, len(problem.objective_terms))
        self.quadrature = ca.DM(grid.quadrature[None, :])
        mapped = fns.point.map(self.P, "serial")
        rows, terms = mapped(*self.args(w))
        # the rate terms: |D w|² with a constant D of the control differences (NLP units in, physical out)
        self.rate_matrices = [self._rate_matrix(t) for t in problem.rate_terms]
        self.terms = ca.vertcat(ca.sum2(terms), *[ca.sumsqr(ca.mtimes(D, w)) for D in self.rate_matrices])
        self.f = ca.dot(p[:self.terms.numel()], self.terms)  # p = [weights, constants]
        self.g = self.constraints(w, rows)
        self.lbg, self.ubg = self._row_bounds()

    def args(self, w: ca.MX) -> list:
        """Inputs of the mapped point functions: one column per collocation point."""
        m = self.layout.symbols(w)
        constants = [ca.repmat(self.p[self.constant_rows[name]], 1, self.P) for name in self.fns.constant_names]
        return [m["XC"], m["A"], m["U"][:, self.grid.control_of_point.tolist()], ca.repmat(m["Z"], 1, self.P),
                *self.channels, *constants, self.quadrature]

    @staticmethod
    def _constant_rows(problem, n_weights: int) -> dict[str, slice]:
        """Each constant's rows in the NLP's parameter vector p = [weights, constants]."""
        rows, start = {}, n_weights
        for c in problem.constants:
            rows[c.name], start = slice(start, start + c.size), start + c.size
        return rows

    def constraints(self, w, point_rows):
        return ca.mtimes(self.lin, w) + ca.mtimes(self.place, ca.vec(point_rows))

    def _rate_matrix(self, term) -> ca.DM:
        """D with |D w|² = Σ_k Σ_i ((u_{i,k+1} − u_{i,k}) / scale_i)² / Δt_k over the block's control columns, or
        for order 2, Σ_k Σ_i ((v_{i,k} − v_{i,k−1}) / scale_i)² Δt̄_k, v_k = (u_{k+1} − u_k) / Δt_k and Δt̄_k the
        mean of Δt_{k−1} and Δt_k (parts.RateTerm)."""
        L, g = self.layout, self.grid
        block = self.problem.block(term.block)
        n, rows = block.size, L.rows[block.name]
        coef = (L.scales["U"][rows] if L.scaled else np.ones(n)) / np.broadcast_to(np.asarray(term.scale, float), (n,))
        dt = np.diff(g.control_times)
        K = dt.size + 1
        first = np.zeros((K - 1, K))  # one muscle's differences over the K samples, as weights of its samples
        first[np.arange(K - 1), np.arange(K - 1)], first[np.arange(K - 1), np.arange(1, K)] = -1.0, 1.0
        if term.order == 1:
            per_sample = first / np.sqrt(dt)[:, None]
        else:
            mean_dt = 0.5 * (dt[1:] + dt[:-1])
            per_sample = np.sqrt(mean_dt)[:, None] * np.diff(first / dt[:, None], axis=0)
        r, k = np.nonzero(per_sample)
        i = np.arange(n)
        rows_d = (r[:, None] * n + i).ravel()
        cols = (L.offsets["U"] + L.nu * k[:, None] + rows.start + i).ravel()
        values = (per_sample[r, k][:, None] * coef[None, :]).ravel()
        return ca.DM.triplet(rows_d.tolist(), cols.tolist(), values.tolist(), per_sample.shape[0] * n, self.n_w)

    # --- index bookkeeping (numpy, once) --------------------------------------------------------------
    def _point_rows(self) -> np.ndarray:
        """(P, n_point_rows): rows of g holding each point's rows (after its collocation rows)."""
        nx, d = self.layout.nx, self.grid.degree
        pt = np.arange(self.P)[:, None]
        return (pt // d) * self.n_eq + (pt % d) * (nx + self.n_point_rows) + nx + np.arange(self.n_point_rows)

    def _linear_part(self):
        """Constant triplets of the linear rows of g: collocation Σ_r C[r, j] X_r − h ẋ_j = 0 (in physical
        units, so each variable's coefficient carries its scale), then continuity X_{k+1} − XC_{k, d} = 0."""
        L, g = self.layout, self.grid
        nx, d, N, h = L.nx, g.degree, g.n_intervals, g.h
        o_xc = L.offsets["XC"]
        sx = L.scales["X"] if L.scaled else np.ones(nx)
        rows, cols, vals = [], [], []
        i = np.arange(nx)
        for pt in range(self.P):
            k, j = divmod(pt, d)
            r0 = k * self.n_eq + j * (nx + self.n_point_rows) + i
            node = [nx * k + i] + [o_xc + nx * (k * d + r) + i for r in range(d)]
            for r in range(d + 1):
                rows.append(r0), cols.append(node[r]), vals.append(g.C[r, j + 1] * sx)
            derivative, scale = L.derivative_columns(pt)
            rows.append(r0), cols.append(derivative), vals.append(-h * scale)
        c = N * self.n_eq + np.arange(nx * N)
        k, r = np.divmod(np.arange(nx * N), nx)
        rows += [c, c]
        cols += [nx * (k + 1) + r, o_xc + nx * (d * k + d - 1) + r]
        vals += [np.ones(c.size), -np.ones(c.size)]
        return np.concatenate(rows).tolist(), np.concatenate(cols).tolist(), np.concatenate(vals).tolist()

    def _row_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """0 for the collocation, continuity and dynamics rows; the declared bounds for the path constraints."""
        lbg, ubg = np.zeros(self.n_g), np.zeros(self.n_g)
        start = self.fns.n_residual
        for c in self.problem.constraints:
            lo, hi = np.atleast_1d(np.asarray(c.lower, float)), np.atleast_1d(np.asarray(c.upper, float))
            size = max(lo.size, hi.size)
            rows = self.point_rows[:, start:start + size]
            lbg[rows] = np.broadcast_to(lo, (self.P, size))
            ubg[rows] = np.broadcast_to(hi, (self.P, size))
            start += size
        if start != self.n_point_rows:
            declared = self.n_point_rows - self.fns.n_residual
            raise ValueError(f"problem {self.problem.name}: the path constraints have {declared} rows, their bounds "
                             f"{start - self.fns.n_residual}")
        return lbg, ubg

    # --- the structured derivatives -----------------------------------------------------------------------
    def point_derivatives(self) -> dict[str, ca.Function]:
        """SX functions of one point, y = [x, a, u, z] its variables; σ weighs the terms (σ = λ_f p), λ the point's
        rows: rows, terms, jac -> (rows, d rows/dy), grad -> (σ·terms, d(σ·terms)/dy), hess -> triu
        d²(λ·rows + σ·terms)/dy², with each Newton model in place of its term's own second derivatives."""
        fns = self.fns
        args = fns.inputs
        y = ca.vertcat(*args[:4])
        rows, terms = fns.point(*args)
        sigma = ca.SX.sym("sigma", fns.n_terms)
        lam = ca.SX.sym("lam", rows.shape[0])
        weighted = ca.dot(sigma, terms)
        if not fns.newton_models:
            hess = ca.hessian(ca.dot(lam, rows) + weighted, y)[0]
        else:
            exact = [i for i in range(fns.n_terms) if i not in fns.newton_models]
            hess = ca.hessian(ca.dot(lam, rows) + ca.dot(sigma[exact], terms[exact]), y)[0]
            for i, model in fns.newton_models.items():
                hess = hess + sigma[i] * model(*args)
        return {
            "residual": ca.Function("exo_point_residual", args, [rows]),
            "terms": ca.Function("exo_point_terms", args, [terms]),
            "jac": ca.Function("exo_point_jac", args, [rows, ca.jacobian(rows, y)]),
            "grad": ca.Function("exo_point_grad", args + [sigma], [weighted, ca.densify(ca.gradient(weighted, y))]),
            "hess": ca.Function("exo_point_hess", args + [lam, sigma], [ca.triu(hess)]),
        }

    def derivatives(self, point_fns: dict[str, ca.Function]) -> dict[str, ca.Function]:
        """nlpsol's grad_f, jac_g and hess_lag from (possibly compiled) point derivative functions."""
        mapped = {k: f.map(self.P, "serial") for k, f in point_fns.items()}
        sp = {k: f.sparsity_out(f.n_out() - 1) for k, f in point_fns.items()}
        args = self.args(self.w)
        n_point = self.fns.n_terms
        weighted, grad = mapped["grad"](*args, self.p[:n_point])
        cols = self.columns.ravel()
        g = _assemble(ca.vec(grad), cols, np.zeros(cols.size, int), (self.n_w, 1))
        f = ca.sum2(weighted)
        # the rate terms p_j |D_j w|²: gradient 2 p_j D_jᵀ D_j w, Hessian 2 p_j D_jᵀ D_j (constant)
        rate_hessians = [2 * ca.mtimes(D.T, D) for D in self.rate_matrices]
        for j, (D, M) in enumerate(zip(self.rate_matrices, rate_hessians)):
            f = f + self.p[n_point + j] * ca.sumsqr(ca.mtimes(D, self.w))
            g = g + self.p[n_point + j] * ca.mtimes(M, self.w)
        grad_f = ca.Function("nlp_grad_f", [self.w, self.p], [f, ca.densify(g)], ["x", "p"], ["f", "grad"])
        rows, jac = mapped["jac"](*args)
        jr, jc = _triplet(sp["jac"])
        lr, lc = _triplet(self.lin.sparsity())
        J = _assemble(ca.vertcat(ca.DM(self.lin.nonzeros()), jac.nz[:]),
                      np.concatenate([lr, self.point_rows[:, jr].ravel()]),
                      np.concatenate([lc, self.columns[:, jc].ravel()]), (self.n_g, self.n_w))
        jac_g = ca.Function("nlp_jac_g", [self.w, self.p], [self.constraints(self.w, rows), J], ["x", "p"],
                            ["g", "jac_g_x"])
        lam_f = ca.MX.sym("lam_f")
        lam_g = ca.MX.sym("lam_g", self.n_g)
        lam = ca.reshape(lam_g[self.point_rows.ravel().tolist()], self.n_point_rows, self.P)
        H = mapped["hess"](*args, lam, lam_f * self.p[:n_point])
        hr, hc = _triplet(sp["hess"])
        H = _assemble(H.nz[:], self.columns[:, hr].ravel(), self.columns[:, hc].ravel(), (self.n_w, self.n_w))
        for j, M in enumerate(rate_hessians):
            H = H + lam_f * self.p[n_point + j] * ca.triu(M)
        hess_lag = ca.Function("nlp_hess_l", [self.w, self.p, lam_f, lam_g], [H], ["x", "p", "lam_f", "lam_g"],
                               ["triu_hess_gamma_x_x"])
        return {"grad_f": grad_f, "jac_g": jac_g, "hess_lag": hess_lag}


def _triplet(sp: ca.Sparsity) -> tuple[np.ndarray, np.ndarray]:
    """Row and column of every structural nonzero, in CasADi's (column-major) order."""
    r, c = sp.get_triplet()
    return np.asarray(r, int), np.asarray(c, int)


def _assemble(values: ca.MX, rows: np.ndarray, cols: np.ndarray, shape: tuple[int, int]) -> ca.MX:
    """Sparse MX of `shape` whose entry (rows[i], cols[i]) is the sum of the values[i] that land there.
    Unique positions need only a gather; overlapping ones (the controls shared by an interval's points) are
    summed by one constant sparse matrix product."""
    key = cols.astype(np.int64) * shape[0] + rows
    unique, slot = np.unique(key, return_inverse=True)  # sorted: CasADi's column-major order
    sp = ca.Sparsity.triplet(shape[0], shape[1], (unique % shape[0]).tolist(), (unique // shape[0]).tolist())
    if unique.size == key.size:
        nz = values[np.argsort(key, kind="stable").tolist()]
    else:
        S = ca.DM(ca.Sparsity.triplet(unique.size, key.size, slot.tolist(), list(range(key.size))), 1.0)
        nz = ca.mtimes(S, values)
    return ca.sparsity_cast(nz, sp)
