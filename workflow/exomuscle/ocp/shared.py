"""Several problems solved as one NLP that shares their parameter blocks: one motion each, one set of parameters.

The dynamic sizing chooses one spring set for several tasks (ES, ZC, AR together). Each task's OCP is built as
usual (its own grid, data and structured derivatives); its decision vector is w_i = [own_i, z], the parameters
last (ocp.layout), so the joint vector is W = [own_1, ..., own_n, z] and w_i = P_i W with P_i a constant
selection. Then f = Σ f_i, g = [g_1; ...; g_n], ∇f = Σ P_iᵀ ∇f_i, J = [J_1 P_1; ...], and the Lagrangian Hessian
Σ P_iᵀ H_i P_i stays upper-triangular because each P_i keeps the order of w_i's entries. Every task's weights are
the same NLP parameters.
"""
from __future__ import annotations

import time
from collections.abc import Mapping, Sequence

import casadi as ca
import numpy as np

from exomuscle.ocp.engine import OCP, Solution


class SharedParameters:
    """One NLP over the OCPs `ocps` (same parameter blocks, structured derivatives) with their parameters shared."""

    def __init__(self, ocps: Sequence[OCP]):
        if not ocps:
            raise ValueError("SharedParameters needs at least one OCP")
        first = ocps[0]
        blocks = [(b.name, b.labels) for b in first.problem.parameters]
        for o in ocps:
            if [(b.name, b.labels) for b in o.problem.parameters] != blocks:
                raise ValueError(f"problem {o.problem.name}: its parameter blocks differ from {first.problem.name}'s")
            if o.derivative_fns is None:
                raise ValueError(f"problem {o.problem.name}: shared parameters need the structured derivatives")
            if o.weight_names != first.weight_names or o.constant_names != first.constant_names:
                raise ValueError(f"problem {o.problem.name}: its weights and constants {o.weight_names} "
                                 f"{o.constant_names} differ from {first.weight_names} {first.constant_names}")
        self.ocps = list(ocps)
        nz = first.layout.nz
        own = [o.layout.n_w - nz for o in ocps]
        self.offsets = np.concatenate([[0], np.cumsum(own)]).astype(int)
        self.n_w = int(self.offsets[-1] + nz)
        self.nz = nz
        self.selections = []
        for i, o in enumerate(ocps):
            cols = np.r_[np.arange(self.offsets[i], self.offsets[i + 1]), np.arange(self.n_w - nz, self.n_w)]
            self.selections.append(ca.DM(ca.Sparsity.triplet(o.layout.n_w, self.n_w, list(range(cols.size)),
                                                             cols.tolist()), 1.0))
        W = ca.MX.sym("W", self.n_w)
        p = ca.MX.sym("p", first.nlp["p"].numel())
        lam_f = ca.MX.sym("lam_f")
        n_g = [o.nlp_size[1] for o in ocps]
        g_off = np.concatenate([[0], np.cumsum(n_g)]).astype(int)
        lam_g = ca.MX.sym("lam_g", int(g_off[-1]))
        f, grad, g, J, H = 0, 0, [], [], 0
        for i, (o, P) in enumerate(zip(ocps, self.selections)):
            w = ca.mtimes(P, W)
            fns = o.derivative_fns
            fi, gi = fns["grad_f"](w, p)
            f, grad = f + fi, grad + ca.mtimes(P.T, gi)
            gv, Ji = fns["jac_g"](w, p)
            g.append(gv)
            J.append(ca.mtimes(Ji, P))
            Hi = fns["hess_lag"](w, p, lam_f, lam_g[int(g_off[i]):int(g_off[i + 1])])
            H = H + ca.mtimes(P.T, ca.mtimes(Hi, P))
        g, J = ca.vertcat(*g), ca.vertcat(*J)
        derivatives = {
            "grad_f": ca.Function("shared_grad_f", [W, p], [f, ca.densify(grad)], ["x", "p"], ["f", "grad"]),
            "jac_g": ca.Function("shared_jac_g", [W, p], [g, J], ["x", "p"], ["g", "jac_g_x"]),
            "hess_lag": ca.Function("shared_hess_l", [W, p, lam_f, lam_g], [ca.triu(H)],
                                    ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])}
        opts = {"ipopt": first.ipopt_options(), "print_time": False, "record_time": True, "expand": False,
                "no_nlp_grad": True, "calc_lam_p": False, "calc_lam_x": False, "calc_f": False, "calc_g": False,
                **derivatives}
        self.solver = ca.nlpsol("shared", "ipopt", {"x": W, "p": p, "f": f, "g": g}, opts)
        self.lbx = self.join([o.lbx for o in ocps], "lbx")
        self.ubx = self.join([o.ubx for o in ocps], "ubx")
        self.lbg = np.concatenate([o.collocation.lbg for o in ocps])
        self.ubg = np.concatenate([o.collocation.ubg for o in ocps])

    def join(self, vectors: Sequence[np.ndarray], what: str = "vector") -> np.ndarray:
        """W from per-OCP vectors: their own parts, then the first's parameters (the others' must agree)."""
        z = np.asarray(vectors[0])[len(vectors[0]) - self.nz:]
        for v in vectors[1:]:
            if not np.allclose(np.asarray(v)[len(v) - self.nz:], z):
                raise ValueError(f"the OCPs' {what} differ on the shared parameters")
        return np.concatenate([np.asarray(v)[:len(v) - self.nz] for v in vectors] + [z])

    def split(self, W: np.ndarray) -> list[np.ndarray]:
        """Each OCP's decision vector from W."""
        z = W[self.n_w - self.nz:]
        return [np.r_[W[self.offsets[i]:self.offsets[i + 1]], z] for i in range(len(self.ocps))]

    def solve(self, weights: Mapping[str, float]) -> list[Solution]:
        """One solve; each OCP's Solution carries the joint solve's status, iterations and wall time."""
        p = self.ocps[0].parameters(weights)
        x0 = np.clip(self.join([o.initial_guess() for o in self.ocps], "initial guesses"), self.lbx, self.ubx)
        t0 = time.perf_counter()
        sol = self.solver(x0=x0, p=p, lbx=self.lbx, ubx=self.ubx, lbg=self.lbg, ubg=self.ubg)
        wall = time.perf_counter() - t0
        W = np.asarray(sol["x"]).ravel()
        stats = self.solver.stats()
        return [Solution(o, w, dict(zip(o.weight_names, p.tolist())), stats, wall, {"x": w})
                for o, w in zip(self.ocps, self.split(W))]
