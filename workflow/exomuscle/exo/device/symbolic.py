"""CasADi functions of the device on its user: link poses, loop residual h(q_u, q_v), its Jacobians, the
device's inverse dynamics ID_e and its springs' generalised forces.

The user's segment poses come from the human model's `SymbolicModel` (same thorax frame, same Rodrigues
rotations), so h depends on the user's coordinates q_u exactly as the arm's kinematics do.

ID_e is the recursive Newton-Euler algorithm on the device's joint tree, in thorax-frame vectors: link angular
velocities and accelerations and origin accelerations outwards (gravity as the root's acceleration −g), each link's
inertial wrench, the subtree wrenches inwards, and each joint's torque as the axis component of its subtree's
moment about the axis (its force along the axis for a prismatic joint). Its cost is linear in the links. The
projected Newton-Euler form, Σ J_vᵀ m (a_G − g) + J_ωᵀ (I ω̇ + ω × I ω) with the Jacobians of the link poses, gives
the same torques with an expression an order of magnitude larger, whose Hessian the coupled validation NLP would
evaluate at every point (`benchmarks/exo_point_functions.py` counts what it compiles); the tests keep that form as
the independent reference.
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

    @cached_property
    def loop_rates(self) -> ca.Function:
        """(q_u, q_v, qd_u, qd_v, qdd_u, qdd_v) -> (ḣ, ḧ): the loop residual's first and second time derivatives,
        h_u q̇_u + h_v q̇_v and h_u q̈_u + h_v q̈_v + γ, as forward directional derivatives of h. They never form
        h_u, h_v or γ, so their expressions, and the OCP's Hessian of them, stay a few times h's own."""
        qd_u, qd_v = ca.SX.sym("qd_u", self.n_u), ca.SX.sym("qd_v", self.n_v)
        qdd_u, qdd_v = ca.SX.sym("qdd_u", self.n_u), ca.SX.sym("qdd_v", self.n_v)
        q, qd, qdd = ca.vertcat(self.q_u, self.q_v), ca.vertcat(qd_u, qd_v), ca.vertcat(qdd_u, qdd_v)
        hdot = ca.jtimes(self.h_expr, q, qd)
        hddot = ca.jtimes(hdot, ca.vertcat(q, qd), ca.vertcat(qd, qdd))
        return ca.Function("loop_rates", [self.q_u, self.q_v, qd_u, qd_v, qdd_u, qdd_v], [hdot, hddot],
                           ["q_u", "q_v", "qd_u", "qd_v", "qdd_u", "qdd_v"], ["hdot", "hddot"])

    @cached_property
    def loop_transposed(self) -> ca.Function:
        """(q_u, q_v, λ) -> (h_uᵀ λ, h_vᵀ λ): a multiplier's generalised forces on both sides of the loop, one reverse
        sweep of h instead of its two Jacobians."""
        lam = ca.SX.sym("lambda", self.n_h)
        q = ca.vertcat(self.q_u, self.q_v)
        both = ca.jtimes(self.h_expr, q, lam, True)
        return ca.Function("loop_transposed", [self.q_u, self.q_v, lam], [both[:self.n_u], both[self.n_u:]],
                           ["q_u", "q_v", "lambda"], ["h_u_T_lambda", "h_v_T_lambda"])

    # --- dynamics ---------------------------------------------------------------------------------------
    @cached_property
    def inverse_dynamics(self) -> ca.Function:
        """(q_v, qd_v, qdd_v, g) -> ID_e (n_v): the device links' inertia and gravity as generalised forces
        on its own coordinates, g the gravity vector in the thorax frame (recursive Newton-Euler)."""
        q, qd, qdd = self.q_v, ca.SX.sym("qd_v", self.n_v), ca.SX.sym("qdd_v", self.n_v)
        g = ca.SX.sym("g", 3)
        zero = ca.SX.zeros(3)
        omega, alpha, accel = {ROOT: zero}, {ROOT: zero}, {ROOT: -g}  # origin accelerations, gravity at the root
        axes, pivots = [], []
        for i, j in enumerate(self.device.joints):
            R_p, p_p, p_c = self._R[j.parent], self._p[j.parent], self._p[j.child]
            w_p, a_p = omega[j.parent], alpha[j.parent]
            z = R_p @ ca.DM(j.axis)  # fixed in the parent
            if j.kind == PRISMATIC:
                d = p_c - p_p
                omega[j.child], alpha[j.child] = w_p, a_p
                accel[j.child] = (accel[j.parent] + ca.cross(a_p, d) + ca.cross(w_p, ca.cross(w_p, d))
                                  + 2 * ca.cross(w_p, z * qd[i]) + z * qdd[i])
                pivots.append(None)
            else:  # the axis point is fixed in both links: the child's origin turns about it
                s = p_p + R_p @ _col(j.axis_point)
                accel_s = accel[j.parent] + ca.cross(a_p, s - p_p) + ca.cross(w_p, ca.cross(w_p, s - p_p))
                omega[j.child] = w_p + z * qd[i]
                alpha[j.child] = a_p + z * qdd[i] + ca.cross(w_p, z * qd[i])
                r = p_c - s
                accel[j.child] = (accel_s + ca.cross(alpha[j.child], r)
                                  + ca.cross(omega[j.child], ca.cross(omega[j.child], r)))
                pivots.append(s)
            axes.append(z)
        force = {link: ca.SX.zeros(3) for link in omega}  # each subtree's inertial wrench: force, moment about
        moment = {link: ca.SX.zeros(3) for link in omega}  # the link's origin
        for link, body in self.device.inertia.items():
            if body.mass == 0.0 or link == ROOT:
                continue
            R, w, a = self._R[link], omega[link], alpha[link]
            r = R @ ca.DM(body.com)
            f = body.mass * (accel[link] + ca.cross(a, r) + ca.cross(w, ca.cross(w, r)))
            I_world = R @ ca.DM(np.asarray(body.inertia)) @ R.T
            force[link] = f
            moment[link] = I_world @ a + ca.cross(w, I_world @ w) + ca.cross(r, f)
        tau = [None] * self.n_v
        for i in reversed(range(len(self.device.joints))):
            j = self.device.joints[i]
            f, m, p_c = force[j.child], moment[j.child], self._p[j.child]
            tau[i] = (ca.dot(axes[i], f) if pivots[i] is None
                      else ca.dot(axes[i], m + ca.cross(p_c - pivots[i], f)))
            force[j.parent] = force[j.parent] + f
            moment[j.parent] = moment[j.parent] + m + ca.cross(p_c - self._p[j.parent], f)
        return ca.Function("device_inverse_dynamics", [q, qd, qdd, g], [ca.vertcat(*tau)],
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
