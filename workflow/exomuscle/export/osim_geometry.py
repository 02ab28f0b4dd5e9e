"""Stick-figure bones for the OpenSim GUI: a thin cylinder from each body's origin to each of its child joints.

The Holzbaur/MoBL bone meshes are not ours to ship, so the exported model draws each bone as OpenSim analytic
geometry (a `Cylinder` on a `PhysicalOffsetFrame` of its body, whose y axis runs along the bone), and the hand
to the centroid of its markers. Display only: no mass, no contact, no effect on any computation.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np

from exomuscle.export.xmltext import number, sub, vec
from exomuscle.model.definition import Model

BONE_RADIUS = 0.006  # m
BONE_COLOR = "0.9 0.88 0.8"


def y_onto(direction) -> tuple[float, float, float]:
    """xyz body-fixed angles of a rotation taking y onto `direction`: R = Rx(a) Rz(c), R y = d."""
    dx, dy, dz = np.asarray(direction, float) / np.linalg.norm(direction)
    return math.atan2(dz, dy), 0.0, math.asin(max(-1.0, min(1.0, -dx)))


def bone_ends(model: Model) -> dict[str, list[tuple[str, np.ndarray]]]:
    """Per body, (name, far end in the body frame) of each bone drawn from its origin."""
    ends: dict[str, list[tuple[str, np.ndarray]]] = {}
    for j in model.joints:
        if j.parent != "thorax":
            ends.setdefault(j.parent, []).append((f"{j.parent}_to_{j.name}", np.asarray(j.location, float)))
    hand = [np.asarray(m.position, float) for m in model.markers.values() if m.body == "hand"]
    if hand:
        ends.setdefault("hand", []).append(("hand_to_markers", np.mean(hand, axis=0)))
    return {b: [(n, e) for n, e in v if np.linalg.norm(e) > 1e-3] for b, v in ends.items()}


def bone_components(body: str, ends: list[tuple[str, np.ndarray]]) -> ET.Element | None:
    """The <components> of one body: an offset frame at each bone's midpoint carrying its cylinder."""
    if not ends:
        return None
    components = ET.Element("components")
    for name, end in ends:
        frame = sub(components, "PhysicalOffsetFrame", name=name)
        geometry = sub(frame, "attached_geometry")
        cyl = sub(geometry, "Cylinder", name="bone")
        sub(cyl, "socket_frame", "..")
        appearance = sub(cyl, "Appearance")
        sub(appearance, "color", BONE_COLOR)
        sub(cyl, "radius", number(BONE_RADIUS))
        sub(cyl, "half_height", number(np.linalg.norm(end) / 2))
        sub(frame, "socket_parent", f"/bodyset/{body}")
        sub(frame, "translation", vec(end / 2))
        sub(frame, "orientation", vec(y_onto(end)))
    return components
