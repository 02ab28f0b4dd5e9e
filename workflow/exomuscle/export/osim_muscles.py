"""The seven elbow muscles as OpenSim muscles: Table 3.1's parameters on the paths of one muscle variant.

Path objects, ours -> OpenSim's:
- a via point -> `PathPoint` on its body, scaled with the body;
- a conditional point (BRA-2, BRA-3 of the `corrected` variant) -> `ConditionalPathPoint` on `elbow_flexion`. Ours
  is blended in over a logistic a few degrees wide (so that the OCP stays smooth); OpenSim's switches at the
  threshold. Away from it they agree as closely as the blend weight is to 0 or 1: with the default 2 deg width,
  measured on the default subject, BRA's length differs by up to 7e-6 m (moment arm 1.3e-4 m) within a few
  degrees of 46.6 deg, 5e-9 m (1.2e-7 m) 25 deg away, and 2e-12 m (5e-11 m) at 0 and 90 deg;
- a moving point (the `wrapped` variant's biceps point on the radius) -> `MovingPathPoint` whose x, y and z are
  `PolynomialFunction`s of `pro_sup` (ours are polynomials, coefficients highest first as in OpenSim), scaled;
- a wrap cylinder (the `wrapped` variant's TRI cylinder on the humerus) -> `WrapCylinder`, quadrant `all`, applied
  to the one path segment ours wraps (`PathWrap` range). Ours is infinite; OpenSim's has a length, set to
  `WRAP_LENGTH_FACTOR` radii (0.16 m unscaled, 1.6 times MoBL's), longer than the stretch of any of these paths
  along its axis (a length of 100 radii changes nothing). Both engage the cylinder at the same poses; where it is
  off the path they agree exactly, where it is on OpenSim's path is longer than ours, which is the exact geodesic
  (a brute-force minimisation over the tangent points gives our length): by up to 2.5e-5 m for BRA at full
  extension, its deepest wrap, and 3e-6 m for the triceps, with moment arms 2.3e-4 m and 3e-5 m apart
  (elbow swept -5..150 deg on the default subject; `tests/export` holds the tolerances).

The muscle class: `Millard2012EquilibriumMuscle` by default, OpenSim's recommended Hill-type muscle for new work
(rigid or elastic tendon, robust at zero activation with its fibre damping, supported by static optimisation,
CMC, forward simulation and, through `ModOpReplaceMusclesWithDeGrooteFregly2016`, by Moco). The study's OCP uses
forces and no activation dynamics, so only the four Table 3.1 parameters are set; every other property keeps
OpenSim's default. `Thelen2003Muscle` (the class of arm26/MoBL) and `DeGrooteFregly2016Muscle` (Moco's) take the
same four properties and can be chosen instead.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np

from exomuscle.export.xmltext import number, sub, vec
from exomuscle.model.definition import Model
from exomuscle.muscles.definition import MUSCLES, MusclePath, PathPoint, WrapCylinder, load_parameters

MUSCLE_CLASSES = ("Millard2012EquilibriumMuscle", "Thelen2003Muscle", "DeGrooteFregly2016Muscle")
WRAP_LENGTH_FACTOR = 10.0  # cylinder length / radius
OPEN_BOUND = 2 * math.pi   # a conditional point's open end: a full turn beyond any joint angle
COLORS = {"BIC": "0.8 0.1 0.1", "BRA": "0.8 0.4 0.1", "BRD": "0.7 0.6 0.1", "TRI": "0.1 0.3 0.8"}


def cylinder_rotation(axis) -> tuple[float, float, float]:
    """An OpenSim xyz body-fixed rotation taking the cylinder's z axis onto `axis` (the cylinder is symmetric
    about its axis, so any such rotation gives the same surface): R = Rx(a) Ry(b), R z = axis."""
    ax, ay, az = np.asarray(axis, float) / np.linalg.norm(axis)
    return math.atan2(-ay, az), math.asin(max(-1.0, min(1.0, ax))), 0.0


def _cylinder(w: WrapCylinder, scale: float) -> ET.Element:
    el = ET.Element("WrapCylinder", name=w.name)
    sub(el, "active", "true")
    sub(el, "xyz_body_rotation", vec(cylinder_rotation(w.axis)))
    sub(el, "translation", vec(np.asarray(w.origin, float) * scale))
    sub(el, "quadrant", "all")
    sub(el, "radius", number(w.radius * scale))
    sub(el, "length", number(WRAP_LENGTH_FACTOR * w.radius * scale))
    return el


def wrap_objects(model: Model, paths: dict[str, MusclePath]) -> dict[str, list[ET.Element]]:
    """One WrapCylinder per distinct surface, on its body; the same name must mean the same cylinder."""
    seen: dict[str, WrapCylinder] = {}
    out: dict[str, list[ET.Element]] = {}
    for path in paths.values():
        for w in path.wraps:
            key = (w.body, w.origin, w.axis, w.radius)
            if w.name in seen:
                s = seen[w.name]
                if (s.body, s.origin, s.axis, s.radius) != key:
                    raise ValueError(f"wrap surface {w.name!r} is defined twice with different geometry")
                continue
            seen[w.name] = w
            out.setdefault(w.body, []).append(_cylinder(w, model.scales[w.body]))
    return out


def _point(parent: ET.Element, point: PathPoint, model: Model, condition, coordinate_paths: dict[str, str]) -> None:
    scale = model.scales[point.body]
    frame = f"/bodyset/{point.body}"
    if point.moving is not None:
        el = sub(parent, "MovingPathPoint", name=point.label)
        sub(el, "socket_parent_frame", frame)
        for axis in "xyz":
            sub(el, f"socket_{axis}_coordinate", coordinate_paths[point.moving.coordinate])
        for axis, poly in zip("xyz", point.moving.polynomials):
            loc = sub(el, f"{axis}_location")
            fn = sub(loc, "PolynomialFunction", name="function")
            sub(fn, "coefficients", vec(np.asarray(poly, float) * scale))
        return
    if condition is not None:
        el = sub(parent, "ConditionalPathPoint", name=point.label)
        sub(el, "socket_parent_frame", frame)
        sub(el, "location", vec(np.asarray(point.local, float) * scale))
        sub(el, "socket_coordinate", coordinate_paths[condition.coordinate])
        lo = condition.lower if math.isfinite(condition.lower) else -OPEN_BOUND
        hi = condition.upper if math.isfinite(condition.upper) else OPEN_BOUND
        sub(el, "range", vec((lo, hi)))
        return
    el = sub(parent, "PathPoint", name=point.label)
    sub(el, "socket_parent_frame", frame)
    sub(el, "location", vec(np.asarray(point.local, float) * scale))


def _muscle(parent: ET.Element, path: MusclePath, model: Model, muscle_class: str, params,
            coordinate_paths: dict[str, str]) -> None:
    el = sub(parent, muscle_class, name=path.name)
    if path.conditional:
        el.append(ET.Comment(" exomuscle blends its conditional points in over a logistic of the coordinate (a few "
                             "degrees wide); OpenSim's ConditionalPathPoint switches at the range's end. They agree "
                             "away from the threshold. "))
    sub(el, "appliesForce", "true")
    gp = sub(el, "GeometryPath", name="path")
    pps = sub(gp, "PathPointSet")
    objects = sub(pps, "objects")
    for i, point in enumerate(path.points):
        _point(objects, point, model, path.conditional.get(i), coordinate_paths)
    sub(pps, "groups")
    if path.wraps:
        gp.append(ET.Comment(" exomuscle wraps on an infinite cylinder (closed-form geodesic, either side); here the "
                             "same cylinder, finite and long enough for these paths, quadrant all. "))
        pws = sub(gp, "PathWrapSet")
        wraps = sub(pws, "objects")
        for w in path.wraps:
            pw = sub(wraps, "PathWrap", name=f"{path.name}-wrap-{w.name}")
            sub(pw, "wrap_object", w.name)
            sub(pw, "method", "hybrid")
            sub(pw, "range", f"{w.segment + 1} {w.segment + 2}")  # 1-based: the segment from point w.segment
        sub(pws, "groups")
    appearance = sub(gp, "Appearance")
    sub(appearance, "color", COLORS.get(params.group, "0.8 0.1 0.1"))
    sub(el, "max_isometric_force", number(params.peak_force))
    sub(el, "optimal_fiber_length", number(params.optimal_fiber_length))
    sub(el, "tendon_slack_length", number(params.tendon_slack_length))
    sub(el, "pennation_angle_at_optimal", number(params.pennation))


def forceset(objects: ET.Element, model: Model, paths: dict[str, MusclePath], muscle_class: str,
             coordinate_paths: dict[str, str]) -> None:
    """Append the seven muscles, in MUSCLES order, to a ForceSet's <objects>."""
    params = load_parameters()
    for name in MUSCLES:
        path = paths[name]
        for i, c in path.conditional.items():
            if c.coordinate not in coordinate_paths:
                raise ValueError(f"{name}: point {path.points[i].label} depends on unknown coordinate {c.coordinate}")
        _muscle(objects, path, model, muscle_class, params[name], coordinate_paths)
