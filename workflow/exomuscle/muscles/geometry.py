"""Musculotendon lengths and moment arms as CasADi functions of q, for use inside the optimal control problem.

Length is the sum of the path's segment lengths; the moment arm about every coordinate is -dL/dq by algorithmic
differentiation (positive for a flexor, as OpenSim's computeMomentArm). Two refinements keep the functions
smooth enough for a Newton-type solver:
- a conditional point is blended in with a logistic weight of the coordinate a few degrees wide, instead of
  appearing and vanishing at a threshold;
- a cylinder wrap is solved in closed form (tangent-arc-tangent in the plane normal to the axis, unrolled with
  the axial offset); the length is C¹ where the path starts or stops touching the cylinder.
"""
from __future__ import annotations

from functools import cached_property

import casadi as ca
import numpy as np

from exomuscle.model.symbolic import SymbolicModel
from exomuscle.muscles.definition import MUSCLES, MusclePath, WrapCylinder, muscle_paths


def straight_length(a, b):
    d = b - a
    return ca.sqrt(ca.dot(d, d))


def cylinder_wrap_length(p, s, origin, axis, radius):
    """Shortest length from p to s around an infinite cylinder (either side), or straight if it clears it."""
    rp, rs = p - origin, s - origin
    zp, zs = ca.dot(rp, axis), ca.dot(rs, axis)
    pp, ps = rp - zp * axis, rs - zs * axis
    dp, ds = ca.sqrt(ca.dot(pp, pp)), ca.sqrt(ca.dot(ps, ps))
    cross = ca.cross(pp, ps)
    phi = ca.atan2(ca.sqrt(ca.dot(cross, cross) + 1e-30), ca.dot(pp, ps))
    alpha_p = ca.acos(ca.fmin(radius / dp, 1.0))
    alpha_s = ca.acos(ca.fmin(radius / ds, 1.0))
    theta = phi - alpha_p - alpha_s  # > 0: the straight line would cut the cylinder
    tangents = ca.sqrt(ca.fmax(dp**2 - radius**2, 0.0)) + ca.sqrt(ca.fmax(ds**2 - radius**2, 0.0))
    planar = ca.if_else(theta > 0, tangents + radius * theta, ca.sqrt(ca.dot(pp - ps, pp - ps)))
    return ca.sqrt(planar**2 + (zs - zp) ** 2)


def logistic(x):
    return 0.5 * (1 + ca.tanh(0.5 * x))


class MuscleGeometry:
    """Lengths and moment arms of the seven muscles on a scaled model."""

    def __init__(self, sym: SymbolicModel, variant: str = "corrected", switch_width_deg: float = 2.0,
                 paths: dict[str, MusclePath] | None = None):
        self.sym = sym
        self.variant = variant
        self.paths = paths or muscle_paths(variant)
        self.switch_width = np.deg2rad(switch_width_deg)
        self.names = list(MUSCLES)

    def _in_frame(self, frame: str, point) -> ca.SX:
        """A path point expressed in the frame of an ancestor body (lengths are frame-invariant)."""
        scale = self.sym.model.scales[point.body]
        if point.moving is None:
            return self.sym.relative_point(frame, point.body, np.asarray(point.local) * scale)
        q = self.sym.q[self.sym.model.coordinate_index(point.moving.coordinate)]
        R, p = self.sym.relative_pose(frame, point.body)
        return p + R @ (scale * ca.vertcat(*point.moving.at(q)))

    def _proximal(self, a: str, b: str) -> str:
        return a if a in self.sym.chain(b) else b

    def _cylinder(self, frame: str, w: WrapCylinder):
        R, p = self.sym.relative_pose(frame, w.body)
        s = self.sym.model.scales[w.body]
        return p + R @ ca.DM(np.asarray(w.origin) * s), R @ ca.DM(w.axis), w.radius * s

    def _chain_length(self, path: MusclePath, keep: list[int]) -> ca.SX:
        wraps = {w.segment: w for w in path.wraps}
        total = 0
        for i, j in zip(keep[:-1], keep[1:]):
            a, b = path.points[i], path.points[j]
            frame = self._proximal(a.body, b.body)
            if i in wraps:
                frame = self._proximal(frame, wraps[i].body)
            pa, pb = self._in_frame(frame, a), self._in_frame(frame, b)
            if i in wraps:
                origin, axis, radius = self._cylinder(frame, wraps[i])
                total = total + cylinder_wrap_length(pa, pb, origin, axis, radius)
            else:
                total = total + straight_length(pa, pb)
        return total

    def path_length(self, path: MusclePath) -> ca.SX:
        everything = list(range(len(path.points)))
        if not path.conditional:
            return self._chain_length(path, everything)
        # All conditional points of these muscles share one condition (BRA-P2 and P3), so one blend suffices.
        conditions = set(path.conditional.values())
        if len(conditions) != 1:
            raise ValueError(f"{path.name}: conditional points with different conditions are not supported")
        c = conditions.pop()
        q = self.sym.q[self.sym.model.coordinate_index(c.coordinate)]
        w = 1
        if np.isfinite(c.lower):
            w = w * logistic((q - c.lower) / self.switch_width)
        if np.isfinite(c.upper):
            w = w * logistic((c.upper - q) / self.switch_width)
        with_points = self._chain_length(path, everything)
        without = self._chain_length(path, [i for i in everything if i not in path.conditional])
        return without + w * (with_points - without)

    @cached_property
    def lengths_expr(self) -> ca.SX:
        return ca.vertcat(*[self.path_length(self.paths[m]) for m in self.names])

    @cached_property
    def lengths(self) -> ca.Function:
        """q -> (7,) musculotendon lengths (m), in MUSCLES order."""
        return ca.Function("muscle_lengths", [self.sym.q], [self.lengths_expr], ["q"], ["L"])

    @cached_property
    def moment_arms(self) -> ca.Function:
        """q -> (7, n_q) moment arms (m) about every coordinate: -dL/dq."""
        return ca.Function("moment_arms", [self.sym.q], [-ca.jacobian(self.lengths_expr, self.sym.q)], ["q"], ["d"])

    def crossed_coordinates(self, muscle: str) -> list[str]:
        """Coordinates whose moment arm is structurally non-zero for the muscle (it crosses them)."""
        k = self.names.index(muscle)
        J = ca.jacobian(self.lengths_expr[k], self.sym.q)
        return [n for i, n in enumerate(self.sym.model.coordinate_names) if J.sparsity().has_nz(0, i)]
