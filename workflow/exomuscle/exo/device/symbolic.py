"""CasADi functions of the device on its user: link poses, loop residual h(q_u, q_v), its Jacobians, the
device's inverse dynamics ID_e and its springs' generalised forces.

The user's segment poses come from the human model's `SymbolicModel` (same thorax frame, same Rodrigues
rotations), so h depends on the user's coordinates q_u exactly as the arm's kinematics do.

ID_e is written as the projected Newton-Euler equations (Kane's form of virtual power):
ID_e = Σ_links J_vᵀ m (a_G − g) + J_ωᵀ (I ω̇ + ω × I ω), with the COM velocity and the angular velocity
obtained by differentiating the link poses, so it needs no joint-type-specific recursion and is independent
of the human model's recursive Newton-Euler (the tests compare the two on a shared case).
"""
from __future__ import annotations

from functools import cached_property

import casadi as ca
import numpy as np

from exomuscle.exo.device.definition import BODY_CUT, PRISMATIC, ROOT, Device
from exomuscle.model.symbolic import SymbolicModel, rotation


def _col(v):
    """A location as a CasADi column: SX when the device is parametric in its dimensions, else numbers."""
    return v if isinstance(v, ca.SX) else ca.DM(np.asarray(v, float))


def vee_skew(E):
    """vee((E − Eᵀ)/2): the rotation vector of E to first order (sin θ · axis), zero at E = I."""
    return 0.5 * ca.vertcat(E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1])


class SymbolicDevice:
    """Symbolic twin of a `Device` attached to a user model; build once, reuse the functions."""

    def __init__(self, device: Device, user: SymbolicModel):
        self.device, self.user = device, user
        self.q_u = user.q
        self.q_v = ca.SX.sym("q_E", device.n_q)
        self.n_u, self.n_v, self.n_h = user.model.n_q, device.n_q, device.n_equations
        self._R, self._p = self._link_poses(self.q_v)

    # --- kinematics -------------------------------------------------------------------------------------
    def _link_poses(self, q):
        R = {ROOT: ca.SX.eye(3)}
        p = {ROOT: ca.SX.zeros(3)}
        for i, j in enumerate(self.device.joints):
            Rp, pp = R[j.parent], p[j.parent]
            a, o, s = ca.DM(j.axis), _col(j.origin), _col(j.axis_point)
            if j.kind == PRISMATIC:
                R[j.child], p[j.child] = Rp, pp + Rp @ (o + a * q[i])
            else:
                Rj = rotation(j.axis, q[i])
                R[j.child], p[j.child] = Rp @ Rj, pp + Rp @ (s + Rj @ (o - s))
        return R, p

    def link_pose(self, link: str):
        return self._R[link], self._p[link]

    def link_point(self, link: str, local) -> ca.SX:
        R, p = self.link_pose(link)
        return p + R @ _col(local)

    def _other_pose(self, cut):
        return self.user.body_pose(cut.other) if cut.other_is_user else self.link_pose(cut.other)

    def cut_residual(self, cut) -> ca.SX:
        """The cut's selected equations (position in m, orientation as sin-angle vector)."""
        R_l, p_l = self.link_pose(cut.link)
        R_o, p_o = self._other_pose(cut)
        F = ca.DM(np.asarray(cut.frame))
        position = F.T @ R_o.T @ ((p_l + R_l @ _col(cut.point_link)) - (p_o + R_o @ _col(cut.point_other)))
        rows = [position[k] for k in range(3)]
        if cut.kind == BODY_CUT:
            orientation = vee_skew(F.T @ R_o.T @ R_l @ ca.DM(np.asarray(cut.rotation)) @ F)
            rows += [orientation[k] for k in range(3)]
        return ca.vertcat(*[rows[c] for c in cut.components])

    @cached_property
    def h_expr(self) -> ca.SX:
        return ca.vertcat(*[self.cut_residual(c) for c in self.device.cuts])

    @cached_property
    def loop(self) -> ca.Function:
        """(q_u, q_v) -> h, the loop-closure residual (n_h)."""
        return ca.Function("loop", [self.q_u, self.q_v], [self.h_expr], ["q_u", "q_v"], ["h"])

    @cached_property
    def loop_jacobians(self) -> ca.Function:
        """(q_u, q_v) -> (h, h_u, h_v)."""
        h = self.h_expr
        return ca.Function("loop_jacobians", [self.q_u, self.q_v],
                           [h, ca.jacobian(h, self.q_u), ca.jacobian(h, self.q_v)],
                           ["q_u", "q_v"], ["h", "h_u", "h_v"])

    @cached_property
    def loop_bias(self) -> ca.Function:
        """(q_u, q_v, qd_u, qd_v) -> γ = d/dt(h_u) q̇_u + d/dt(h_v) q̇_v, so that ḧ = h_u q̈_u + h_v q̈_v + γ."""
        qd_u, qd_v = ca.SX.sym("qd_u", self.n_u), ca.SX.sym("qd_v", self.n_v)
        q = ca.vertcat(self.q_u, self.q_v)
        qd = ca.vertcat(qd_u, qd_v)
        hdot = ca.jtimes(self.h_expr, q, qd)
        gamma = ca.jtimes(hdot, q, qd)
        return ca.Function("loop_bias", [self.q_u, self.q_v, qd_u, qd_v], [gamma],
                           ["q_u", "q_v", "qd_u", "qd_v"], ["gamma"])

    # --- dynamics ---------------------------------------------------------------------------------------
    @cached_property
    def inverse_dynamics(self) -> ca.Function:
        """(q_v, qd_v, qdd_v, g) -> ID_e (n_v): the device links' inertia and gravity as generalised forces
        on its own coordinates, g the gravity vector in the thorax frame."""
        q, qd, qdd = self.q_v, ca.SX.sym("qd_v", self.n_v), ca.SX.sym("qdd_v", self.n_v)
        g = ca.SX.sym("g", 3)
        tau = ca.SX.zeros(self.n_v)
        for link, body in self.device.inertia.items():
            if body.mass == 0.0:
                continue
            R, p = self.link_pose(link)
            com = p + R @ ca.DM(body.com)
            J_v = ca.jacobian(com, q)
            v = J_v @ qd
            a = ca.jtimes(v, q, qd) + J_v @ qdd
            Rdot = ca.reshape(ca.jtimes(ca.vec(R), q, qd), 3, 3)
            W = Rdot @ R.T  # ω× in the thorax frame
            omega = ca.vertcat(W[2, 1], W[0, 2], W[1, 0])
            J_w = ca.jacobian(omega, qd)
            omega_dot = ca.jtimes(omega, q, qd) + J_w @ qdd
            I_world = R @ ca.DM(np.asarray(body.inertia)) @ R.T
            tau += J_v.T @ (body.mass * (a - g)) + J_w.T @ (I_world @ omega_dot + ca.cross(omega, I_world @ omega))
        return ca.Function("device_inverse_dynamics", [q, qd, qdd, g], [tau],
                           ["q_v", "qd_v", "qdd_v", "g"], ["tau"])

    @cached_property
    def motor_selection(self) -> np.ndarray:
        """S (n_v, n_motors): motor torques Q_A act on their joints as S Q_A."""
        S = np.zeros((self.n_v, len(self.device.motors)))
        for k, m in enumerate(self.device.motors):
            S[self.device.joint_index(m.joint), k] = 1.0
        return S

    @cached_property
    def spring_forces(self) -> ca.Function:
        """(q_v, k, q0, F) -> Q_springs (n_v): torsion springs −k(q − q0) on their joints and each tension gas
        spring's −F ∂ℓ/∂q_v (it pulls its ends together: its potential is F ℓ)."""
        n_t, n_g = len(self.device.torsion_springs), len(self.device.tension_springs)
        k, q0, F = ca.SX.sym("k", n_t), ca.SX.sym("q0", n_t), ca.SX.sym("F", n_g)
        Q = ca.SX.zeros(self.n_v)
        for i, s in enumerate(self.device.torsion_springs):
            j = self.device.joint_index(s.joint)
            Q[j] = Q[j] - k[i] * (self.q_v[j] - q0[i])
        for i, s in enumerate(self.device.tension_springs):
            length = ca.norm_2(self.link_point(s.link_a, s.point_a) - self.link_point(s.link_b, s.point_b))
            Q -= F[i] * ca.gradient(length, self.q_v)
        return ca.Function("spring_forces", [self.q_v, k, q0, F], [Q], ["q_v", "k", "q0", "F"], ["Q"])

    @cached_property
    def spring_lengths(self) -> ca.Function:
        lengths = [ca.norm_2(self.link_point(s.link_a, s.point_a) - self.link_point(s.link_b, s.point_b))
                   for s in self.device.tension_springs]
        return ca.Function("spring_lengths", [self.q_v], [ca.vertcat(*lengths) if lengths else ca.SX(0, 1)])

    def default_spring_values(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        d = self.device
        return (np.array([s.stiffness for s in d.torsion_springs]), np.array([s.rest_angle for s in d.torsion_springs]),
                np.array([s.force for s in d.tension_springs]))

    @cached_property
    def potential_energy(self) -> ca.Function:
        """(q_v, g) -> V = −Σ m g·x_G: the device's gravitational potential (checks ID_e's gravity part)."""
        g = ca.SX.sym("g", 3)
        V = 0
        for link, body in self.device.inertia.items():
            V -= body.mass * ca.dot(g, self.link_point(link, body.com))
        return ca.Function("device_potential", [self.q_v, g], [V], ["q_v", "g"], ["V"])

    def link_frames(self) -> ca.Function:
        """q_v -> every link's (R, p), stacked as 12 numbers per link (R row-major, then p), in `device.links`."""
        out = [ca.vertcat(ca.vec(self._R[link].T), self._p[link]) for link in self.device.links]
        return ca.Function("link_frames", [self.q_v], [ca.horzcat(*out)])
