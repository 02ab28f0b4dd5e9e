"""The calibrated subject model as an OpenSim 4.x model file (`.osim`).

Written as XML directly (xml.etree), not through the `opensim` API, by choice: OpenSim 4.6 ships its own
libcasadi, which cannot share a process with the casadi the rest of exomuscle imports (see
`exomuscle.muscles.reference`), so a writer built on the API could only run in a process of its own. As XML the
writer needs no OpenSim at all and can be called from any stage; that the file is valid, and reproduces our model,
is proven by loading it in OpenSim 4.6 in a separate process (`exomuscle.export.probe`, `tests/export`).

What maps to what (SI units throughout, angles in rad):
- the thorax is a body welded to ground (our thorax frame is the ground frame); the other six bodies carry their
  mass, centre of mass and inertia about the centre of mass in the body frame;
- each joint is a `CustomJoint`: a parent offset frame at the joint's location in the parent body, the child body's
  own frame, and a `SpatialTransform` whose rotation1..3 are our coordinates' axes in order. OpenSim composes them
  as R = R(a1, q1) R(a2, q2) R(a3, q3), each rotation about an axis of the frame the previous ones produced, which
  is our body-fixed sequence exactly (`exomuscle.model.numeric.body_poses`). Unused rotations get a constant 0 and
  an axis completing an independent set; the translations are constant 0;
- coordinates keep their names, ranges and neutral values (`default_value`), unclamped;
- markers sit on their bodies; muscles are written by `exomuscle.export.osim_muscles`, stick-figure bones for
  the GUI by `exomuscle.export.osim_geometry`.

The document is declared `Version="40000"` and uses only OpenSim 4.0 syntax, so every OpenSim 4.x (GUI 4.0 and
later) reads it; 4.6 upgrades it in memory without warnings.
"""
from __future__ import annotations

import argparse
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from exomuscle.core.io import write_text_atomic
from exomuscle.export.osim_geometry import bone_components, bone_ends
from exomuscle.export.osim_muscles import MUSCLE_CLASSES, forceset, wrap_objects
from exomuscle.export.xmltext import number, sub, vec
from exomuscle.model.definition import Joint, Model
from exomuscle.muscles.definition import VARIANTS, muscle_paths

DOCUMENT_VERSION = "40000"
DEFAULT_MUSCLE_CLASS = "Millard2012EquilibriumMuscle"
GRAVITY = (0.0, -9.81, 0.0)
THORAX_WELD = "ground_thorax"


def body_path(body: str) -> str:
    return f"/bodyset/{body}"


def coordinate_paths(model: Model) -> dict[str, str]:
    """Each coordinate's absolute component path in the exported model (for sockets and Moco-style labels)."""
    return {c.name: f"/jointset/{j.name}/{c.name}" for j in model.joints for c in j.coordinates}


def completed_axes(axes: list[np.ndarray]) -> list[np.ndarray]:
    """The given rotation axes followed by unit axes making three independent ones (for the unused rotations)."""
    out = [np.asarray(a, float) for a in axes]
    if len(out) > 3:
        raise ValueError(f"a CustomJoint has at most three rotations, got {len(out)}")
    if len(out) == 1:
        a = out[0]
        helper = np.eye(3)[int(np.argmin(np.abs(a)))]
        b = np.cross(a, helper)
        out.append(b / np.linalg.norm(b))
    if len(out) == 2:
        c = np.cross(out[0], out[1])
        if np.linalg.norm(c) < 1e-9:
            raise ValueError("two rotation axes of one joint are parallel")
        out.append(c / np.linalg.norm(c))
    return out


def _transform_axis(parent: ET.Element, name: str, axis, coordinate: str | None) -> None:
    ta = sub(parent, "TransformAxis", name=name)
    sub(ta, "coordinates", coordinate or "")
    sub(ta, "axis", vec(axis))
    if coordinate:
        fn = sub(ta, "LinearFunction", name="function")
        sub(fn, "coefficients", "1 0")
    else:
        fn = sub(ta, "Constant", name="function")
        sub(fn, "value", "0")


def custom_joint(parent: ET.Element, joint: Joint) -> ET.Element:
    el = sub(parent, "CustomJoint", name=joint.name)
    offset = f"{joint.parent}_offset"
    sub(el, "socket_parent_frame", offset)
    sub(el, "socket_child_frame", body_path(joint.child))
    coords = sub(el, "coordinates")
    for c in joint.coordinates:
        ce = sub(coords, "Coordinate", name=c.name)
        sub(ce, "default_value", number(c.neutral))
        sub(ce, "default_speed_value", "0")
        sub(ce, "range", vec((c.lower, c.upper)))
        sub(ce, "clamped", "false")
        sub(ce, "locked", "false")
    frames = sub(el, "frames")
    frame = sub(frames, "PhysicalOffsetFrame", name=offset)
    sub(frame, "socket_parent", body_path(joint.parent))
    sub(frame, "translation", vec(joint.location))
    sub(frame, "orientation", "0 0 0")
    st = sub(el, "SpatialTransform")
    axes = completed_axes([c.axis for c in joint.coordinates])
    for k in range(3):
        _transform_axis(st, f"rotation{k + 1}", axes[k], joint.coordinates[k].name if k < len(joint.coordinates)
                        else None)
    for k in range(3):
        _transform_axis(st, f"translation{k + 1}", np.eye(3)[k], None)
    return el


def _body(parent: ET.Element, model: Model, name: str, wraps: list[ET.Element], bones) -> None:
    if name not in model.inertia:
        raise ValueError(f"body {name!r} has no mass properties; build the model with with_inertia=True")
    b = model.inertia[name]
    el = sub(parent, "Body", name=name)
    if bones is not None:
        el.append(bones)
    if wraps:
        ws = sub(el, "WrapObjectSet", name="wrapobjectset")
        objects = sub(ws, "objects")
        objects.extend(wraps)
        sub(ws, "groups")
    sub(el, "mass", number(b.mass))
    sub(el, "mass_center", vec(b.com))
    I = np.asarray(b.inertia, float)
    if not np.allclose(I, I.T, rtol=0, atol=1e-15):
        raise ValueError(f"body {name!r}: inertia tensor is not symmetric")
    sub(el, "inertia", vec((I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2])))


def _set(parent: ET.Element, tag: str, name: str) -> ET.Element:
    el = sub(parent, tag, name=name)
    objects = sub(el, "objects")
    sub(el, "groups")
    return objects


def bodies_in_order(model: Model) -> list[str]:
    """The thorax, then every joint's child in chain order."""
    return ["thorax"] + [j.child for j in model.joints]


def model_element(model: Model, variant: str = "corrected", muscle_class: str = DEFAULT_MUSCLE_CLASS,
                  gravity=GRAVITY, name: str | None = None) -> ET.Element:
    """The <OpenSimDocument> of `model` with the seven muscles of `variant`."""
    if variant not in VARIANTS:
        raise ValueError(f"muscle variant {variant!r} is not one of {VARIANTS}")
    if muscle_class not in MUSCLE_CLASSES:
        raise ValueError(f"muscle class {muscle_class!r} is not one of {MUSCLE_CLASSES}")
    paths = muscle_paths(variant)
    doc = ET.Element("OpenSimDocument", Version=DOCUMENT_VERSION)
    subject = model.info.get("subject", {})
    el = sub(doc, "Model", name=name or f"exomuscle_{subject.get('sex', 'subject')}_{variant}")
    ground = sub(el, "Ground", name="ground")
    del ground  # no geometry: the bone meshes are not ours to ship
    sub(el, "gravity", vec(gravity))
    sub(el, "credits", "exomuscle: a scaled Holzbaur-frame upper-limb model with the study's seven elbow muscles "
                       f"(Table 3.1, Appendix C; muscle variant {variant!r}). Subject: "
                       + ", ".join(f"{k}={v}" for k, v in subject.items())
                       + f"; segment scales: {model.info.get('group_scales', model.scales)}.")
    sub(el, "publications", "Holzbaur K.R.S., Murray W.M., Delp S.L. (2005) Ann Biomed Eng 33:829-840; "
                            "Saul et al. (2015) CMBBE 18:1445-58 (the MoBL-ARMS frames and wrap cylinder).")
    sub(el, "length_units", "meters")
    sub(el, "force_units", "N")
    wraps = wrap_objects(model, paths)
    bodies = _set(el, "BodySet", "bodyset")
    ends = bone_ends(model)
    for body in bodies_in_order(model):
        _body(bodies, model, body, wraps.get(body, []), bone_components(body, ends.get(body, [])))
    joints = _set(el, "JointSet", "jointset")
    weld = sub(joints, "WeldJoint", name=THORAX_WELD)
    sub(weld, "socket_parent_frame", "/ground")
    sub(weld, "socket_child_frame", body_path("thorax"))
    for joint in model.joints:
        custom_joint(joints, joint)
    forces = _set(el, "ForceSet", "forceset")
    forceset(forces, model, paths, muscle_class, coordinate_paths(model))
    markers = _set(el, "MarkerSet", "markerset")
    for m in model.markers.values():
        me = sub(markers, "Marker", name=m.name)
        sub(me, "socket_parent_frame", body_path(m.body))
        sub(me, "location", vec(m.position))
        sub(me, "fixed", "false")
    return doc


def write_osim(model: Model | str | Path, out: str | Path, variant: str = "corrected",
               muscle_class: str = DEFAULT_MUSCLE_CLASS, gravity=GRAVITY, name: str | None = None) -> Path:
    """Write `model` (a Model, or the path of a model.json the kinematics stage writes) to `out` (.osim)."""
    if not isinstance(model, Model):
        model = Model.from_json(model)
    return write_document(model_element(model, variant, muscle_class, gravity, name), out)


def write_document(doc: ET.Element, out: str | Path) -> Path:
    """An OpenSim document, indented as OpenSim writes it, to `out` (through a temporary name)."""
    ET.indent(doc, space="\t")
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    text = '<?xml version="1.0" encoding="UTF-8" ?>\n' + ET.tostring(doc, encoding="unicode") + "\n"
    return write_text_atomic(out, text)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description="Write a calibrated model.json as an OpenSim .osim model.")
    ap.add_argument("model_json", help="the calibration's model.json (results/kinematics/<study>/calibration/<s>/)")
    ap.add_argument("out", help="the .osim file to write")
    ap.add_argument("--variant", default="corrected", choices=VARIANTS, help="muscle path variant")
    ap.add_argument("--muscle-class", default=DEFAULT_MUSCLE_CLASS, choices=MUSCLE_CLASSES)
    ap.add_argument("--gravity", type=float, default=9.81, help="m/s², along -y of the thorax frame")
    args = ap.parse_args(argv)
    write_osim(args.model_json, args.out, args.variant, args.muscle_class, (0.0, -args.gravity, 0.0))


if __name__ == "__main__":
    main()
