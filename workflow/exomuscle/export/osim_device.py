"""The exoskeleton attached to the subject model, as one OpenSim 4.x model file (`.osim`), written as XML.

The subject's model is exomuscle.export.osim's; the device adds (all names prefixed `exo_`, so none clashes with
the subject's):
- a body per device link, with the link's mass, centre of mass and inertia about it (exo.device.masses), in the link's
  frame (parallel to the thorax frame at q_E = 0); the back brace welded to the thorax (our device root is fixed
  to it, its frame the thorax frame);
- a CustomJoint per device joint: its coordinate (range, unclamped) drives rotation1 (revolute, about `axis`
  through `axis_point`) or translation1 (prismatic, along `axis`). Our kinematics put the child's origin at
  s + R(q)(o − s) in the parent's frame (s the axis point, o the origin at q = 0), so the parent offset frame sits
  at s and the child offset frame at s − o on the child, both unrotated; a prismatic joint's parent frame sits
  at o;
- the loop cuts as constraints: a brace (body cut) as a WeldConstraint between a frame on the device link at
  the cut point, turned by the cut's `rotation` C (R_link C = R_segment at closure), and a frame on the user's
  segment at its cut point; the four-bar's ball cut as a PointConstraint (OpenSim imposes all three components;
  the planar loop makes the third redundant, which its assembler accepts).
Frame orientations are X-Y-Z body-fixed Euler angles, as OpenSim reads them.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from exomuscle.exo.device.definition import BODY_CUT, PRISMATIC, ROOT, Device
from exomuscle.export.osim import (DEFAULT_MUSCLE_CLASS, GRAVITY, body_path, completed_axes, model_element,
                                   write_document)
from exomuscle.export.xmltext import number, sub, vec
from exomuscle.model.definition import Model

PREFIX = "exo_"


def device_name(name: str) -> str:
    return PREFIX + name


def euler_xyz(R) -> tuple[float, float, float]:
    """X-Y-Z body-fixed Euler angles (rad) of a rotation matrix: R = Rx(a) Ry(b) Rz(c)."""
    return tuple(float(x) for x in Rotation.from_matrix(np.asarray(R, float)).as_euler("XYZ"))


def _offset(parent: ET.Element, name: str, body: str, translation, rotation=np.eye(3)) -> None:
    frame = sub(parent, "PhysicalOffsetFrame", name=name)
    sub(frame, "socket_parent", body_path(body))
    sub(frame, "translation", vec(translation))
    sub(frame, "orientation", vec(euler_xyz(rotation)))


def _axis(parent: ET.Element, name: str, axis, coordinate: str | None) -> None:
    ta = sub(parent, "TransformAxis", name=name)
    sub(ta, "coordinates", coordinate or "")
    sub(ta, "axis", vec(axis))
    fn = sub(ta, "LinearFunction" if coordinate else "Constant", name="function")
    sub(fn, "coefficients" if coordinate else "value", "1 0" if coordinate else "0")


def device_joint(parent: ET.Element, joint) -> None:
    el = sub(parent, "CustomJoint", name=device_name(joint.name))
    parent_frame, child_frame = f"{device_name(joint.name)}_parent", f"{device_name(joint.name)}_child"
    sub(el, "socket_parent_frame", parent_frame)
    sub(el, "socket_child_frame", child_frame)
    coords = sub(el, "coordinates")
    c = sub(coords, "Coordinate", name=device_name(joint.name))
    sub(c, "default_value", "0")
    sub(c, "default_speed_value", "0")
    sub(c, "range", vec((joint.lower, joint.upper)))
    sub(c, "clamped", "false")
    sub(c, "locked", "false")
    frames = sub(el, "frames")
    origin, point = np.asarray(joint.origin, float), np.asarray(joint.axis_point, float)
    prismatic = joint.kind == PRISMATIC
    _offset(frames, parent_frame, device_name(joint.parent), origin if prismatic else point)
    _offset(frames, child_frame, device_name(joint.child), np.zeros(3) if prismatic else point - origin)
    st = sub(el, "SpatialTransform")
    rotations = np.eye(3) if prismatic else completed_axes([joint.axis])
    for k in range(3):
        _axis(st, f"rotation{k + 1}", rotations[k], None if prismatic or k else device_name(joint.name))
    translations = completed_axes([joint.axis]) if prismatic else np.eye(3)
    for k in range(3):
        _axis(st, f"translation{k + 1}", translations[k], device_name(joint.name) if prismatic and k == 0 else None)


def _device_body(parent: ET.Element, device: Device, link: str) -> None:
    if link not in device.inertia:
        raise ValueError(f"device link {link!r} has no mass properties (build the device with its breakdown)")
    b = device.inertia[link]
    el = sub(parent, "Body", name=device_name(link))
    sub(el, "mass", number(b.mass))
    sub(el, "mass_center", vec(b.com))
    I = np.asarray(b.inertia, float)
    sub(el, "inertia", vec((I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2])))


def _constraint(parent: ET.Element, cut) -> None:
    other = cut.other if cut.other_is_user else device_name(cut.other)
    on_link, on_other = f"{device_name(cut.name)}_on_link", f"{device_name(cut.name)}_on_other"
    if cut.kind == BODY_CUT:
        if tuple(cut.components) != (0, 1, 2, 3, 4, 5):
            raise ValueError(f"cut {cut.name}: a WeldConstraint imposes all six equations, the cut selects "
                             f"{cut.components}")
        el = sub(parent, "WeldConstraint", name=device_name(cut.name))
        sub(el, "socket_frame1", on_link)
        sub(el, "socket_frame2", on_other)
        frames = sub(el, "frames")
        _offset(frames, on_link, device_name(cut.link), cut.point_link, np.asarray(cut.rotation))
        _offset(frames, on_other, other, cut.point_other)
    else:
        el = sub(parent, "PointConstraint", name=device_name(cut.name))
        sub(el, "socket_body_1", body_path(device_name(cut.link)))
        sub(el, "socket_body_2", body_path(other))
        sub(el, "location_body_1", vec(cut.point_link))
        sub(el, "location_body_2", vec(cut.point_other))


def model_with_device(model: Model, device: Device, variant: str = "corrected",
                      muscle_class: str = DEFAULT_MUSCLE_CLASS, gravity=GRAVITY) -> ET.Element:
    """The subject's <OpenSimDocument> with the device's bodies, joints and cut constraints added."""
    doc = model_element(model, variant, muscle_class, gravity, name=f"exomuscle_with_{device.name}")
    root = doc.find("Model")
    bodies, joints = root.find("BodySet/objects"), root.find("JointSet/objects")
    for link in device.links:
        _device_body(bodies, device, link)
    weld = sub(joints, "WeldJoint", name=device_name("back_brace_thorax"))
    sub(weld, "socket_parent_frame", body_path("thorax"))
    sub(weld, "socket_child_frame", body_path(device_name(ROOT)))
    for j in device.joints:
        device_joint(joints, j)
    constraints = sub(sub(root, "ConstraintSet", name="constraintset"), "objects")
    for cut in device.cuts:
        _constraint(constraints, cut)
    return doc


def write_osim_with_device(model: Model, device: Device, out: str | Path, **kw) -> Path:
    return write_document(model_with_device(model, device, **kw), out)
