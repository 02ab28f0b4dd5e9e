"""CasADi functions of the multibody model: forward kinematics, inverse dynamics, mass matrix.

The chain is serial and every coordinate is a revolute sub-joint, so kinematics is a product of Rodrigues
rotations and inverse dynamics is the recursive Newton-Euler algorithm written once in SX; the mass
matrix is its exact Jacobian with respect to the accelerations (inverse dynamics is linear in them).
Gravity is an input, expressed in the thorax (ground) frame, so that a moving thorax can rotate it.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np

from exomuscle.model.definition import BODIES, Model


def rotation(axis, angle):
    """Rotation matrix (child -> parent) of `angle` about unit `axis` (Rodrigues)."""
    a = ca.DM(axis) if not isinstance(axis, (ca.SX, ca.MX)) else axis
    k = ca.skew(a)
    return ca.DM.eye(3) + ca.sin(angle) * k + (1 - ca.cos(angle)) * (k @ k)


@dataclass
class _Link:
    """One revolute sub-joint: its frame, parent link, offset and, for the last of a joint, the body."""

    coordinate: int
    parent: int  # -1: the thorax
    offset: np.ndarray
    axis: np.ndarray
    body: str | None


class SymbolicModel:
    """Symbolic twin of a `Model`; build once per model, reuse the CasADi functions everywhere."""

    def __init__(self, model: Model):
        self.model = model
        self.q = ca.SX.sym("q", model.n_q)
        self.links = self._links()
        self._R, self._p = self._body_poses(self.q)

    def _links(self) -> list[_Link]:
        last_link_of_body = {"thorax": -1}
        links: list[_Link] = []
        for joint in self.model.joints:
            parent = last_link_of_body[joint.parent]
            for k, c in enumerate(joint.coordinates):
                first = k == 0
                last = k == len(joint.coordinates) - 1
                links.append(_Link(len(links), parent, np.asarray(joint.location) if first else np.zeros(3),
                                   np.asarray(c.axis), joint.child if last else None))
                parent = len(links) - 1
            last_link_of_body[joint.child] = parent
        self.link_of_body = last_link_of_body
        return links

    def _body_poses(self, q):
        """Rotation (body -> thorax) and origin of every link, by walking the chain."""
        R, p = [], []
        for link in self.links:
            Rl = rotation(link.axis, q[link.coordinate])
            if link.parent < 0:
                R.append(Rl)
                p.append(ca.SX(ca.DM(link.offset)))
            else:
                R.append(R[link.parent] @ Rl)
                p.append(p[link.parent] + R[link.parent] @ ca.DM(link.offset))
        return R, p

    def body_pose(self, body: str):
        """Symbolic (R, p) of a body in the thorax frame."""
        i = self.link_of_body[body]
        if i < 0:
            return ca.SX.eye(3), ca.SX.zeros(3)
        return self._R[i], self._p[i]

    def point(self, body: str, local) -> ca.SX:
        R, p = self.body_pose(body)
        return p + R @ ca.DM(np.asarray(local, float))

    def chain(self, body: str) -> list[str]:
        """Bodies from the thorax to `body`, inclusive."""
        parents = {j.child: j.parent for j in self.model.joints}
        out = [body]
        while out[-1] != "thorax":
            out.append(parents[out[-1]])
        return out[::-1]

    def relative_pose(self, frame: str, body: str):
        """(R, p) of `body` in the frame of its ancestor `frame`, built only from the joints between them,
        so that expressions of relative geometry (muscle paths) depend on exactly the coordinates they cross."""
        path = self.chain(body)
        if frame not in path:
            raise ValueError(f"{frame} is not an ancestor of {body}")
        R, p = ca.SX.eye(3), ca.SX.zeros(3)
        for child in path[path.index(frame) + 1:]:
            joint = next(j for j in self.model.joints if j.child == child)
            p = p + R @ ca.DM(joint.location)
            for c in joint.coordinates:
                R = R @ rotation(c.axis, self.q[self.model.coordinate_index(c.name)])
        return R, p

    def relative_point(self, frame: str, body: str, local) -> ca.SX:
        R, p = self.relative_pose(frame, body)
        return p + R @ ca.DM(np.asarray(local, float))

    # --- functions -------------------------------------------------------------------------------------
    @cached_property
    def markers(self) -> ca.Function:
        """q -> (3, M) marker positions, in the order of `model.marker_names`."""
        cols = [self.point(m.body, m.position) for m in self.model.markers.values()]
        return ca.Function("markers", [self.q], [ca.horzcat(*cols)], ["q"], ["markers"])

    @cached_property
    def markers_jacobian(self) -> ca.Function:
        """q -> (3M, n_q) Jacobian of the stacked marker coordinates (x1,y1,z1,x2,...)."""
        stacked = ca.vec(self.markers(self.q))
        return ca.Function("markers_jac", [self.q], [ca.jacobian(stacked, self.q)], ["q"], ["J"])

    @cached_property
    def joint_centres(self) -> ca.Function:
        """q -> (3, J) joint centres (origin of each joint) in the thorax frame, in joint order."""
        cols = [self.point(j.parent, j.location) for j in self.model.joints]
        return ca.Function("joint_centres", [self.q], [ca.horzcat(*cols)], ["q"], ["centres"])

    def body_frame(self, body: str) -> ca.Function:
        R, p = self.body_pose(body)
        return ca.Function(f"pose_{body}", [self.q], [R, p], ["q"], ["R", "p"])

    def point_function(self, body: str, local, name: str = "point") -> ca.Function:
        return ca.Function(name, [self.q], [self.point(body, local)], ["q"], [name])

    @cached_property
    def inverse_dynamics(self) -> ca.Function:
        """(q, qd, qdd, g) -> joint torques tau (n_q), g the gravity vector in the thorax frame."""
        qd = ca.SX.sym("qd", self.model.n_q)
        qdd = ca.SX.sym("qdd", self.model.n_q)
        g = ca.SX.sym("g", 3)
        tau = self._rnea(self.q, qd, qdd, g)
        return ca.Function("inverse_dynamics", [self.q, qd, qdd, g], [tau], ["q", "qd", "qdd", "g"], ["tau"])

    @cached_property
    def mass_matrix(self) -> ca.Function:
        qd = ca.SX.sym("qd", self.model.n_q)
        qdd = ca.SX.sym("qdd", self.model.n_q)
        tau = self._rnea(self.q, qd * 0, qdd, ca.SX.zeros(3))
        return ca.Function("mass_matrix", [self.q], [ca.jacobian(tau, qdd)], ["q"], ["M"])

    @cached_property
    def forward_dynamics(self) -> ca.Function:
        """(q, qd, tau, g) -> qdd, solving M qdd = tau - h (used to test inverse dynamics)."""
        qd = ca.SX.sym("qd", self.model.n_q)
        tau = ca.SX.sym("tau", self.model.n_q)
        g = ca.SX.sym("g", 3)
        h = self._rnea(self.q, qd, ca.SX.zeros(self.model.n_q), g)
        M = self.mass_matrix(self.q)
        return ca.Function("forward_dynamics", [self.q, qd, tau, g], [ca.solve(M, tau - h)],
                           ["q", "qd", "tau", "g"], ["qdd"])

    def _rnea(self, q, qd, qdd, g):
        """Recursive Newton-Euler in link frames; the base accelerates at -g to carry gravity."""
        n = len(self.links)
        w, dw, a = [None] * n, [None] * n, [None] * n
        Rl = [rotation(link.axis, q[link.coordinate]) for link in self.links]
        for i, link in enumerate(self.links):
            ax = ca.DM(link.axis)
            off = ca.DM(link.offset)
            if link.parent < 0:
                wp, dwp, ap = ca.SX.zeros(3), ca.SX.zeros(3), -g
            else:
                wp, dwp, ap = w[link.parent], dw[link.parent], a[link.parent]
            a_origin = ap + ca.cross(dwp, off) + ca.cross(wp, ca.cross(wp, off))
            RT = Rl[i].T
            w[i] = RT @ wp + ax * qd[link.coordinate]
            dw[i] = RT @ dwp + ax * qdd[link.coordinate] + ca.cross(RT @ wp, ax * qd[link.coordinate])
            a[i] = RT @ a_origin
        f, nmom = [ca.SX.zeros(3) for _ in range(n)], [ca.SX.zeros(3) for _ in range(n)]
        for i in reversed(range(n)):
            link = self.links[i]
            if link.body is not None:
                inert = self.model.inertia[link.body]
                m, c, I = inert.mass, ca.DM(inert.com), ca.DM(np.asarray(inert.inertia))
                ac = a[i] + ca.cross(dw[i], c) + ca.cross(w[i], ca.cross(w[i], c))
                fi = m * ac
                f[i] = f[i] + fi
                nmom[i] = nmom[i] + I @ dw[i] + ca.cross(w[i], I @ w[i]) + ca.cross(c, fi)
            if link.parent >= 0:  # transmit to the parent: rotate into its frame, shift by the offset
                Rf = Rl[i] @ f[i]
                f[link.parent] = f[link.parent] + Rf
                nmom[link.parent] = nmom[link.parent] + Rl[i] @ nmom[i] + ca.cross(ca.DM(link.offset), Rf)
        return ca.vertcat(*[ca.dot(ca.DM(link.axis), nmom[i]) for i, link in enumerate(self.links)])


def evaluate_markers(sym: SymbolicModel, q_traj: np.ndarray) -> np.ndarray:
    """Marker positions (N, M, 3) along a trajectory q (N, n_q), vectorised with `map`."""
    fmap = sym.markers.map(q_traj.shape[0])
    out = np.asarray(fmap(q_traj.T))  # (3, M*N)
    M = len(sym.model.markers)
    return out.reshape(3, q_traj.shape[0], M).transpose(1, 2, 0)


def bodies() -> tuple[str, ...]:
    return BODIES
