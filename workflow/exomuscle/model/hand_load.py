"""A load held in the hand (a box, a tool) as a point mass merged into the hand body.

Why merged rather than a new body: the hand is the chain's last body and a grasped load moves rigidly with it, so
adding its mass to the hand's (mass, centre of mass, inertia about the centre of mass) is exact for a point mass,
and every consumer of the model (inverse dynamics, the OCP's implicit dynamics) carries the load with no other
change. The combined inertia about the new centre of mass is each part's by the parallel-axis theorem,
I = I_hand + m_h (|d_h|² E - d_h d_hᵀ) + m (|d_p|² E - d_p d_pᵀ), with d_h, d_p the hand's centre of mass and the
grip point relative to the combined centre of mass (a point mass has no inertia of its own).

The grip point is given in the hand's frame (m). `grip_point` finds it from named hand markers (their mean: e.g.
INDEX and LASTC, the second and fifth metacarpal heads, between which a box handle or side sits in the closed
hand) or, with no markers, takes the hand's own centre of mass.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from exomuscle.model.definition import BodyInertia, Model

HAND = "hand"


def grip_point(model: Model, markers: Sequence[str] = ()) -> np.ndarray:
    """The grip point in the hand frame (m): the mean of the named hand markers, or the hand's centre of mass."""
    if not markers:
        return np.asarray(model.inertia[HAND].com, dtype=float)
    missing = [m for m in markers if m not in model.markers]
    if missing:
        raise KeyError(f"grip marker(s) {missing} not in the model (markers: {', '.join(model.markers)})")
    elsewhere = [m for m in markers if model.markers[m].body != HAND]
    if elsewhere:
        raise ValueError(f"grip marker(s) {elsewhere} are not on the hand "
                         f"({', '.join(f'{m}: {model.markers[m].body}' for m in elsewhere)})")
    return np.mean([model.markers[m].position for m in markers], axis=0)


def combined_inertia(body: BodyInertia, mass_kg: float, point) -> BodyInertia:
    """A body with a point mass `mass_kg` at `point` (body frame, m) added: mass, centre of mass, inertia."""
    if not (np.isfinite(mass_kg) and mass_kg >= 0):
        raise ValueError(f"hand load must be a non-negative mass in kg, got {mass_kg!r}")
    if mass_kg == 0:
        return body
    m_h, c_h, I_h = body.mass, np.asarray(body.com, float), np.asarray(body.inertia, float)
    p = np.asarray(point, float)
    mass = m_h + mass_kg
    com = (m_h * c_h + mass_kg * p) / mass
    inertia = I_h + _shifted(m_h, c_h - com) + _shifted(mass_kg, p - com)
    return BodyInertia(float(mass), tuple(com.tolist()), tuple(tuple(r) for r in inertia.tolist()))


def with_hand_load(model: Model, mass_kg: float, grip_markers: Sequence[str] = ()) -> Model:
    """The same model holding `mass_kg` at the grip point (recorded in info["hand_load"])."""
    point = grip_point(model, grip_markers)
    inertia = dict(model.inertia, **{HAND: combined_inertia(model.inertia[HAND], mass_kg, point)})
    info = dict(model.info, hand_load={"mass_kg": float(mass_kg), "grip_point_m": point.tolist(),
                                       "grip_markers": list(grip_markers) or "hand centre of mass"})
    return Model(model.joints, inertia, model.markers, model.scales, info)


def _shifted(mass: float, d: np.ndarray) -> np.ndarray:
    """Inertia of a point mass at offset d about the origin of d: m (|d|² E - d dᵀ)."""
    return mass * (float(d @ d) * np.eye(3) - np.outer(d, d))
