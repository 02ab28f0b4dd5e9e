"""The optimal control problem of the study (Eq. 4.1-4.9) by direct collocation on a Radau grid.

States x = [q, q̇] of the twelve coordinates, controls per interval u = Q_H (AOM) or [Q_H, F_M] (AMM),
piecewise constant. Dynamics are imposed implicitly: q̈ at every collocation point is a variable, and
inverse dynamics must equal the applied torques there, ID(q, q̇, q̈) = Q_H + D(q)ᵀ F_M, with D the muscles'
moment arms about every coordinate. That avoids factorising the mass matrix inside the NLP; a prototype measured
it several times faster than the explicit M⁻¹ form, for the same solution. One interval is one CasADi SX
function, mapped over the grid, so the NLP builds in seconds and the weights p_T, p_Q, p_Mu are parameters:
a process builds the problem once per (task, model, cost, grid) and solves every design point with it.
"""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
import pandas as pd
from scipy.interpolate import CubicSpline

from exomuscle.kinematics import gravity_in_thorax, lab_gravity
from exomuscle.model.definition import Model
from exomuscle.model.symbolic import SymbolicModel
from exomuscle.muscles.definition import MUSCLES, load_parameters
from exomuscle.muscles.geometry import MuscleGeometry
from exomuscle.ocp.costs import COSTS, muscle_cost
from exomuscle.stages.kinematics import POSE_COLUMNS

log = logging.getLogger(__name__)
MODELS = ("aom", "amm")
ELBOW = "elbow_flexion"


@dataclass
class TaskData:
    """The identified motion of one task: what the OCP tracks and starts from."""

    time: np.ndarray
    q: np.ndarray       # (N, n) rad
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray     # (N, n) inverse-dynamics torques, N·m
    gravity: np.ndarray  # (N, 3) in the thorax frame
    names: list[str]

    @classmethod
    def from_files(cls, kinematics_csv: str, torques_csv: str, thorax_csv: str, names: list[str],
                   lab_up_axis: str = "z", gravity_m_s2: float = 9.81) -> "TaskData":
        kin = pd.read_csv(kinematics_csv)
        tau = pd.read_csv(torques_csv)
        pose = pd.read_csv(thorax_csv)
        R = pose[POSE_COLUMNS[:9]].to_numpy().reshape(-1, 3, 3)
        return cls(kin["time"].to_numpy(), kin[names].to_numpy(), kin[[f"{n}_vel" for n in names]].to_numpy(),
                   kin[[f"{n}_acc" for n in names]].to_numpy(), tau[names].to_numpy(),
                   gravity_in_thorax(R, lab_gravity(lab_up_axis, gravity_m_s2)), list(names))

    def at(self, t: np.ndarray) -> dict[str, np.ndarray]:
        """Everything interpolated at times t (cubic splines; gravity linearly)."""
        out = {k: CubicSpline(self.time, getattr(self, k), axis=0)(t) for k in ("q", "qd", "qdd", "tau")}
        out["gravity"] = np.stack([np.interp(t, self.time, self.gravity[:, i]) for i in range(3)], axis=1)
        return out


@dataclass
class OCPSettings:
    model: str = "amm"
    cost: str = "cr"
    n_intervals: int = 50
    degree: int = 3
    beta_elbow: float = 1000.0
    wen_epsilon: float = 1e-3
    wen_torque: str = "inverse_dynamics"  # or "control": x_s from the residual elbow torque Q_H,E
    muscle_variant: str = "corrected"
    conditional_switch_deg: float = 2.0
    velocity_bound: float = 20.0     # rad/s
    torque_bound: float = 500.0      # N·m
    ipopt: dict = field(default_factory=dict)
    expand: bool = True

    def __post_init__(self):
        if self.model not in MODELS:
            raise ValueError(f"OCP model {self.model!r} is not one of {MODELS}")
        if self.model == "amm" and self.cost not in COSTS:
            raise ValueError(f"muscle cost {self.cost!r} is not one of {COSTS}")
        if self.wen_torque not in ("inverse_dynamics", "control"):
            raise ValueError(f"wen_torque {self.wen_torque!r} must be 'inverse_dynamics' or 'control'")


DEFAULT_IPOPT = {"print_level": 0, "tol": 1e-6, "max_iter": 3000, "linear_solver": "mumps",
                 "mumps_scaling": 0, "mumps_pivot_order": 0, "sb": "yes"}


class OCP:
    """One (task, model, cost, grid): build once, then `solve(weights)` as many times as needed."""

    def __init__(self, model: Model, data: TaskData, settings: OCPSettings):
        t0 = time.perf_counter()
        self.model, self.data, self.s = model, data, settings
        self.names = model.coordinate_names
        if list(data.names) != self.names:
            raise ValueError("task data coordinates differ from the model's")
        self.n = model.n_q
        self.muscles = settings.model == "amm"
        self.n_f = len(MUSCLES) if self.muscles else 0
        self.sym = SymbolicModel(model)
        params = load_parameters()
        self.fmax = np.array([params[m].peak_force for m in MUSCLES])
        self.pcsa = np.array([params[m].pcsa for m in MUSCLES]) * 1e-4  # cm² -> m²
        self.geometry = MuscleGeometry(self.sym, settings.muscle_variant, settings.conditional_switch_deg)
        self.elbow = self.names.index(ELBOW)
        self._grid()
        self._build()
        self.build_s = time.perf_counter() - t0
        log.info("OCP %s/%s built: %d variables, %d constraints, %.2f s", settings.model, settings.cost,
                 self.nlp_size[0], self.nlp_size[1], self.build_s)

    # --- grid ------------------------------------------------------------------------------------------
    def _grid(self):
        d, N = self.s.degree, self.s.n_intervals
        tau = np.append(0.0, ca.collocation_points(d, "radau"))
        self.C = np.zeros((d + 1, d + 1))  # C[r, j]: derivative of basis r at collocation point j
        self.B = np.zeros(d + 1)           # quadrature weights
        for r in range(d + 1):
            basis = np.poly1d([1.0])
            for m in range(d + 1):
                if m != r:
                    basis *= np.poly1d([1.0, -tau[m]]) / (tau[r] - tau[m])
            deriv = np.polyder(basis)
            self.C[r] = [deriv(tau[j]) for j in range(d + 1)]
            self.B[r] = np.polyint(basis)(1.0)
        t0, tf = self.data.time[0], self.data.time[-1]
        self.h = (tf - t0) / N
        self.t_nodes = t0 + self.h * np.arange(N + 1)
        self.t_coll = (self.t_nodes[:-1, None] + self.h * tau[None, 1:]).ravel()  # (N d,) interval-major
        self.ref = self.data.at(self.t_coll)
        self.ref_nodes = self.data.at(self.t_nodes)

    # --- NLP ---------------------------------------------------------------------------------------------
    def _interval_function(self) -> ca.Function:
        n, d, nf = self.n, self.s.degree, self.n_f
        x0 = ca.SX.sym("x0", 2 * n)
        xc = ca.SX.sym("xc", 2 * n, d)
        a = ca.SX.sym("a", n, d)
        u = ca.SX.sym("u", n + nf)
        qref = ca.SX.sym("qref", n, d)
        grav = ca.SX.sym("g", 3, d)
        tau_ref = ca.SX.sym("tau_ref", d)  # inverse-dynamics elbow torque (Wen's x_s)
        Q, F = u[:n], u[n:]
        beta = np.ones(n)
        if self.muscles:
            beta[self.elbow] = self.s.beta_elbow
        ID = self.sym.inverse_dynamics
        D = self.geometry.moment_arms if self.muscles else None
        eqs, JT, JQ, JM = [], 0, 0, 0
        X = [x0] + [xc[:, j] for j in range(d)]
        for j in range(d):
            xp = sum(self.C[r, j + 1] * X[r] for r in range(d + 1))
            q, v = xc[:n, j], xc[n:, j]
            eqs.append(xp - self.h * ca.vertcat(v, a[:, j]))
            applied = Q + (D(q).T @ F if self.muscles else 0)
            eqs.append(ID(q, v, a[:, j], grav[:, j]) - applied)
            w = self.B[j + 1] * self.h
            JT += w * ca.sumsqr(q - qref[:, j])
            JQ += w * ca.sum1(beta * Q**2)
            if self.muscles:
                torque = tau_ref[j] if self.s.wen_torque == "inverse_dynamics" else Q[self.elbow]
                JM += w * muscle_cost(self.s.cost, F, self.fmax, self.pcsa, torque, self.s.wen_epsilon)
        return ca.Function("interval", [x0, xc, a, u, qref, grav, tau_ref], [ca.vertcat(*eqs), JT, JQ, JM])

    def _build(self):
        n, d, N, nf = self.n, self.s.degree, self.s.n_intervals, self.n_f
        X = ca.MX.sym("X", 2 * n, N + 1)
        XC = ca.MX.sym("XC", 2 * n, d * N)
        A = ca.MX.sym("A", n, d * N)
        U = ca.MX.sym("U", n + nf, N)
        p = ca.MX.sym("p", 3)
        interval = self._interval_function().map(N, "serial")
        tau_ref = self.ref["tau"][:, self.elbow].reshape(N, d).T
        # Matrix inputs of a mapped function are concatenated horizontally, interval after interval, which is
        # how XC, A and the references at the collocation times are laid out.
        eqs, JT, JQ, JM = interval(X[:, :-1], XC, A, U, ca.DM(self.ref["q"].T), ca.DM(self.ref["gravity"].T),
                                   ca.DM(tau_ref))
        continuity = X[:, 1:] - XC[:, d - 1::d]
        terms = ca.vertcat(ca.sum2(JT), ca.sum2(JQ), ca.sum2(JM))
        w = ca.vertcat(ca.vec(X), ca.vec(XC), ca.vec(A), ca.vec(U))
        g = ca.vertcat(ca.vec(eqs), ca.vec(continuity))
        f = ca.dot(p, terms)
        self._layout = (X.shape, XC.shape, A.shape, U.shape)
        self.nlp_size = (w.shape[0], g.shape[0])
        opts = {"expand": self.s.expand, "ipopt": {**DEFAULT_IPOPT, **self.s.ipopt}, "print_time": False}
        self.solver = ca.nlpsol("ocp", "ipopt", {"x": w, "p": p, "f": f, "g": g}, opts)
        self.terms_fn = ca.Function("terms", [w], [terms])
        self.n_g = g.shape[0]
        self._bounds()

    def _bounds(self):
        n, N, d, nf = self.n, self.s.n_intervals, self.s.degree, self.n_f
        lo_x = np.concatenate([self.model.lower, -self.s.velocity_bound * np.ones(n)])
        hi_x = np.concatenate([self.model.upper, self.s.velocity_bound * np.ones(n)])
        lo_u = np.concatenate([-self.s.torque_bound * np.ones(n), np.zeros(nf)])
        hi_u = np.concatenate([self.s.torque_bound * np.ones(n), self.fmax if nf else []])
        big = np.inf * np.ones(n * d * N)
        self.lbx = np.concatenate([np.tile(lo_x, N + 1), np.tile(lo_x, d * N), -big, np.tile(lo_u, N)])
        self.ubx = np.concatenate([np.tile(hi_x, N + 1), np.tile(hi_x, d * N), big, np.tile(hi_u, N)])

    def initial_guess(self) -> np.ndarray:
        """States from the identified kinematics, Q_H from inverse dynamics, F_M at 1 % of F_max (the study's)."""
        N, d = self.s.n_intervals, self.s.degree
        xn = np.hstack([self.ref_nodes["q"], self.ref_nodes["qd"]]).T
        xc = np.hstack([self.ref["q"], self.ref["qd"]]).T
        a = self.ref["qdd"].T
        tau_mid = self.data.at(self.t_nodes[:-1] + self.h / 2)["tau"].T
        u = np.vstack([tau_mid, np.tile(0.01 * self.fmax[:, None], (1, N))]) if self.muscles else tau_mid
        x0 = np.concatenate([xn.ravel(order="F"), xc.ravel(order="F"), a.ravel(order="F"), u.ravel(order="F")])
        return np.clip(x0, self.lbx, self.ubx)

    def unpack(self, w: np.ndarray) -> dict[str, np.ndarray]:
        sizes = [r * c for r, c in self._layout]
        parts = np.split(np.asarray(w).ravel(), np.cumsum(sizes)[:-1])
        X, XC, A, U = (p.reshape(shape, order="F") for p, shape in zip(parts, self._layout))
        return {"X": X, "XC": XC, "A": A, "U": U}

    def solve(self, p_T: float, p_Q: float, p_Mu: float = 0.0, warm_start: dict | None = None) -> "Solution":
        if not self.muscles and p_Mu:
            raise ValueError("the arm-only model has no muscle term: p_Mu must be 0")
        args = dict(x0=self.initial_guess(), p=[p_T, p_Q, p_Mu], lbx=self.lbx, ubx=self.ubx,
                    lbg=np.zeros(self.n_g), ubg=np.zeros(self.n_g))
        if warm_start:
            args.update(x0=warm_start["x"], lam_x0=warm_start["lam_x"], lam_g0=warm_start["lam_g"])
        t0 = time.perf_counter()
        sol = self.solver(**args)
        wall = time.perf_counter() - t0
        stats = self.solver.stats()
        return Solution(self, np.asarray(sol["x"]).ravel(), (p_T, p_Q, p_Mu), stats, wall,
                        {"x": np.asarray(sol["x"]).ravel(), "lam_x": np.asarray(sol["lam_x"]).ravel(),
                         "lam_g": np.asarray(sol["lam_g"]).ravel()})


@dataclass
class Solution:
    ocp: OCP
    w: np.ndarray
    weights: tuple[float, float, float]
    solver_stats: dict
    wall_s: float
    primal_dual: dict

    @property
    def success(self) -> bool:
        return bool(self.solver_stats.get("success", False))

    @property
    def status(self) -> str:
        return str(self.solver_stats.get("return_status", "unknown"))

    @property
    def iterations(self) -> int:
        return int(self.solver_stats.get("iter_count", -1))
