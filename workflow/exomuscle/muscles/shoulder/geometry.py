"""Lengths and moment arms of the MoBL-derived muscles as CasADi functions of the project's q.

A path is its via points joined by straight segments, each segment computed in the frame of the more
proximal of its two bodies so that it depends on exactly the coordinates it crosses; where the reference
wraps over a surface the straight path is too short, and a fitted polynomial of the coordinates adds the
difference (see fit.py). Both parts are smooth, so the length is, and the moment arm about every
coordinate is -dL/dq by algorithmic differentiation (OpenSim's sign: positive when the muscle shortens as
the coordinate grows).
"""
from __future__ import annotations

from functools import cached_property

import casadi as ca
import numpy as np

from exomuscle.model.symbolic import SymbolicModel
from exomuscle.muscles.geometry import straight_length
from exomuscle.muscles.shoulder.definition import MUSCLES, Correction, ViaPoint, load_corrections, via_points


def polynomial(q: ca.SX, correction: Correction, index_of) -> ca.SX:
    """sum_k c_k prod_i (q_i - centre_i)^e_ki over the correction's coordinates."""
    x = [q[index_of(c)] - centre for c, centre in zip(correction.coordinates, correction.centre)]
    total = 0
    for exponents, coefficient in zip(correction.exponents, correction.coefficients):
        term = coefficient
        for xi, e in zip(x, exponents):
            if e:
                term = term * xi**e
        total = total + term
    return total


class ShoulderGeometry:
    """Musculotendon lengths and moment arms of `names` on a (scaled) model."""

    def __init__(self, sym: SymbolicModel, points: dict[str, tuple[ViaPoint, ...]] | None = None,
                 corrections: dict[str, Correction] | None = None, names: tuple[str, ...] = MUSCLES):
        self.sym = sym
        self.points = points if points is not None else via_points()
        self.corrections = corrections if corrections is not None else load_corrections()
        self.names = list(names)

    def _proximal(self, a: str, b: str) -> str:
        return a if a in self.sym.chain(b) else b

    def _local(self, frame: str, p: ViaPoint) -> ca.SX:
        return self.sym.relative_point(frame, p.body, np.asarray(p.local) * self.sym.model.scales[p.body])

    def via_length(self, muscle: str) -> ca.SX:
        pts = self.points[muscle]
        total = 0
        for a, b in zip(pts[:-1], pts[1:]):
            frame = self._proximal(a.body, b.body)
            total = total + straight_length(self._local(frame, a), self._local(frame, b))
        return total

    def correction(self, muscle: str) -> ca.SX:
        c = self.corrections.get(muscle)
        if c is None:
            return ca.SX(0)
        return self.sym.model.scales[c.scale_body] * polynomial(self.sym.q, c, self.sym.model.coordinate_index)

    @cached_property
    def lengths_expr(self) -> ca.SX:
        return ca.vertcat(*[self.via_length(m) + self.correction(m) for m in self.names])

    @cached_property
    def lengths(self) -> ca.Function:
        """q -> (n_muscles,) musculotendon lengths (m), in `names` order."""
        return ca.Function("shoulder_muscle_lengths", [self.sym.q], [self.lengths_expr], ["q"], ["L"])

    @cached_property
    def moment_arms(self) -> ca.Function:
        """q -> (n_muscles, n_q) moment arms (m): -dL/dq."""
        return ca.Function("shoulder_moment_arms", [self.sym.q], [-ca.jacobian(self.lengths_expr, self.sym.q)],
                           ["q"], ["d"])

    def evaluate(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lengths (N, n_muscles) and moment arms (N, n_muscles, n_q) along poses q (N, n_q)."""
        n = q.shape[0]
        L = np.asarray(self.lengths.map(n)(q.T)).T
        d = np.asarray(self.moment_arms.map(n)(q.T)).reshape(len(self.names), n, -1).transpose(1, 0, 2)
        return L, d
