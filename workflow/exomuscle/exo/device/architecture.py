"""The study's exoskeleton (Figure 5.1) built on a subject: its joints, braces, four-bar, motors and springs.

Kinematic chain (q_E numbers of Figure 5.1; every link frame parallel to the thorax at q_E = 0, the reference
assembly on the user's neutral pose):

  back brace (fixed to the thorax)
  └ q1  prismatic, vertical: shoulder elevation-depression                       shoulder_slider
    └ q2, q3, q4  revolute about vertical axes at P2, P3, P4: a planar 3R behind the shoulder that lets the
      device follow the glenohumeral centre (protraction-retraction, scapular motion) and yaw with the arm
                                                                                 yaw_link_1, yaw_link_2, aa_bracket
      └ q5  motor, shoulder abduction-adduction, about the anatomical abduction axis    aa_link
        ├ q6  motor, front crank of the flexion four-bar, about the flexion axis         upper_arm_link
        │ └ q9  motor, elbow flexion-extension (with a torsion spring)                   forearm_link
        │   └ q10, q11  prismatic: along the forearm and along the elbow axis
        │     └ q12  revolute about the anterior axis; q13  revolute parallel to the elbow axis
        │       └ q14  motor, pronation-supination, about the forearm's pro-sup axis      pro_sup_ring
        └ q7  motor, rear crank of the four-bar; q8  passive, coupler                    fe_crank, fe_coupler
  cuts: upper-arm brace (upper_arm_link–humerus, 6), forearm brace (pro_sup_ring–radius, 6),
        four-bar ball cut at B (fe_coupler–upper_arm_link, its 2 in-plane equations).

Mobility: 14 coordinates, 6 + 6 + 2 = 14 loop equations, 0 added degrees of freedom: q_E follows from the user's
12 coordinates. Per loop: back brace → upper-arm brace, 8 coordinates less the four-bar's 2 equations = 6 against
the brace's 6; upper-arm → forearm brace, 6 coordinates (q9–q14) against 6. Each square system closes wherever
its Jacobian is regular and its joints in range, so an offset motor axis is absorbed by the passive joints.

The direct flexion drive (`flexion_drive="direct"`, a documented option) replaces the four-bar by one motorised
revolute q6 with the gas spring across it: 12 coordinates, 12 equations.

Why this geometry: the yaw joints' vertical axes with the abduction and flexion axes make a y-x-z rotation set
that is singular only at 90° of device abduction (beyond the tasks); the parallelogram flattens when its cranks
line up with A-D, placed at `ground_link_angle` (130°) of flexion and 180° away, outside the tasks' −20…100°.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from exomuscle.exo.device.definition import (
    BALL_CUT,
    BODY_CUT,
    PRISMATIC,
    REVOLUTE,
    ROOT,
    Cut,
    Device,
    DeviceJoint,
    Motor,
    TensionSpring,
    TorsionSpring,
    mat3,
    vec3,
)
from exomuscle.exo.device.dimensions import Alignment, AxisOffset, Dimension, dimension_values, initial_dimensions
from exomuscle.model.definition import Model
from exomuscle.model.numeric import body_poses

FOUR_BAR, DIRECT = "four_bar", "direct"
X, Y, Z = np.eye(3)
DEG = np.pi / 180.0
# The study's trial A7 motor set (Table 5.1): XH540-W270 at S.AA, two at S.FE and at E.FE, XM430-W350 at F.PS.
STUDY_MOTORS = {"shoulder_abduction": "XH540-W270", "shoulder_flexion_front": "XH540-W270",
                "shoulder_flexion_rear": "XH540-W270", "elbow_flexion": "XH540-W270", "pro_sup": "XM430-W350"}


def _sqrt(x):
    return ca.sqrt(x) if isinstance(x, ca.SX) else np.sqrt(x)


def _cos(x):
    return ca.cos(x) if isinstance(x, ca.SX) else np.cos(x)


def _sin(x):
    return ca.sin(x) if isinstance(x, ca.SX) else np.sin(x)


def _dot(a, b):
    return ca.dot(a, ca.DM(b)) if isinstance(a, ca.SX) else float(np.dot(a, b))


def unit(v) -> np.ndarray:
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


@dataclass(frozen=True)
class Landmarks:
    """The user's anatomy at the reference pose, in the thorax frame: what the device is aligned with."""

    gh: np.ndarray                 # glenohumeral centre
    humerus_rotation: np.ndarray   # humerus frame orientation
    elbow: np.ndarray              # elbow centre
    elbow_axis: np.ndarray         # anatomical elbow flexion axis (positive: flexion)
    forearm_direction: np.ndarray  # elbow centre to wrist centre, unit
    pro_sup_point: np.ndarray      # a point on the pro-sup axis
    pro_sup_axis: np.ndarray       # pro-sup axis direction (positive: the model's pro_sup)
    forearm_segment: str           # the segment the forearm brace holds
    forearm_rotation: np.ndarray
    forearm_origin: np.ndarray
    upper_arm_segment: str = "humerus"

    @classmethod
    def of(cls, model: Model, q_user: np.ndarray | None = None) -> "Landmarks":
        q = model.neutral if q_user is None else np.asarray(q_user, float)
        poses = body_poses(model, q)
        R_h, gh = poses["humerus"]
        R_u, elbow = poses["ulna"]
        R_r, p_r = poses["radius"]
        wrist = p_r + R_r @ np.asarray(model.joint("radiocarpal").location)
        elbow_axis = R_h @ np.asarray(model.joint("elbow").coordinates[0].axis)
        pro_sup_axis = R_u @ np.asarray(model.joint("radioulnar").coordinates[0].axis)
        return cls(gh, R_h, elbow, elbow_axis, unit(wrist - elbow), p_r, pro_sup_axis, "radius", R_r, p_r)


@dataclass
class _Builder:
    """Joints from global reference-assembly geometry: each link's origin is a global point; locations are
    converted into the parent's frame (parallel to the thorax) by subtracting the parent's origin.

    `symbolic`: the dimensions are CasADi symbols (the geometric customisation), so every location stays a
    CasADi expression of them instead of a float triple; axes never depend on the dimensions."""

    joints: list
    origins: dict
    anchors: dict  # link -> {name: global point or (start, end) segment}, for the mass model
    symbolic: bool = False

    def vec(self, v):
        return v if self.symbolic else vec3(v)

    def add(self, name, parent, child, kind, origin, axis, axis_point=None, lower=-np.pi, upper=np.pi,
            role="passive", study_index=None):
        base = self.origins[parent]
        axis_point = origin if axis_point is None else axis_point
        self.joints.append(DeviceJoint(name, parent, child, kind, self.vec(origin - base), vec3(unit(axis)),
                                       self.vec(axis_point - base), float(lower), float(upper), role, study_index))
        self.origins[child] = origin if self.symbolic else np.asarray(origin, float)

    def local(self, link, point) -> tuple:
        return self.vec(point - self.origins[link])

    def anchor(self, link, name, value):
        self.anchors.setdefault(link, {})[name] = value


def study_device(model: Model, dims: dict[str, Dimension] | None = None, alignment: Alignment | None = None,
                 flexion_drive: str = FOUR_BAR, inertia: dict | None = None, breakdown=None) -> Device:
    """The study's device on a subject: `dims` default to the ratios of dimensions.initial_dimensions,
    `alignment` to an ideally aligned device, `inertia` (link -> BodyInertia) to that of `breakdown` (a mass
    breakdown table, default resources/exo/mass_breakdown.csv; the sizing's trials swap its motors and springs)."""
    dims = dims or initial_dimensions(model)
    alignment = alignment or Alignment()
    b, cuts, motors, springs, gas = _assemble(model, dimension_values(dims), alignment, flexion_drive, False)
    if inertia is None:
        from exomuscle.exo.device.masses import link_inertias, load_breakdown
        table = load_breakdown() if breakdown is None else breakdown
        inertia = link_inertias(table, b.anchors, b.origins, b.joints, flexion_drive)
    info = {"architecture": "study (Figure 5.1)", "flexion_drive": flexion_drive,
            "dimensions": dimension_values(dims),
            "alignment": {r: {"translation": list(o.translation), "rotation": list(o.rotation)}
                          for r, o in alignment.offsets.items()},
            "anchors": _jsonable_anchors(b.anchors)}
    return Device("study_exoskeleton", tuple(b.joints), inertia, cuts, motors, springs, (gas,),
                  tuple(map(float, model.neutral)), info)


def parametric_device(model: Model, values: dict, alignment: Alignment | None = None,
                      flexion_drive: str = FOUR_BAR) -> tuple[Device, dict]:
    """The same device with its dimensions as CasADi symbols (name -> SX scalar): every joint location, cut point
    and spring anchor is then an SX expression of them (axes, ranges and topology do not depend on them), so the
    geometric customisation differentiates the loop residual with respect to the dimensions too. No inertia.
    Returns the device and its anchor points (link -> name -> location in the link's frame, a (start, end) pair
    for a segment), the collision model's geometry, with the links' reference origins (global)."""
    b, cuts, motors, springs, gas = _assemble(model, values, alignment or Alignment(), flexion_drive, True)
    device = Device("study_exoskeleton_parametric", tuple(b.joints), {}, cuts, motors, springs, (gas,),
                    tuple(map(float, model.neutral)), {"flexion_drive": flexion_drive})
    local = {link: {name: (tuple(x - b.origins[link] for x in v) if isinstance(v, tuple) else v - b.origins[link])
                    for name, v in named.items()}
             for link, named in b.anchors.items() if not link.startswith("_")}
    return device, {"anchors": local, "origins": dict(b.origins)}


def _assemble(model: Model, d: dict, alignment: Alignment, flexion_drive: str, symbolic: bool):
    if flexion_drive not in (FOUR_BAR, DIRECT):
        raise ValueError(f"flexion_drive {flexion_drive!r} is not {FOUR_BAR!r} or {DIRECT!r}")
    lm = Landmarks.of(model)
    b = _Builder([], {ROOT: np.zeros(3)}, {}, symbolic)
    upper_arm_link = _shoulder_module(b, lm, d, alignment, flexion_drive)
    forearm = _elbow_module(b, lm, d, alignment, upper_arm_link)
    cuts = [_brace("upper_arm_brace", b, upper_arm_link, lm.gh + d["upper_arm_brace_distance"] * unit(lm.elbow - lm.gh),
                   lm.upper_arm_segment, lm.humerus_rotation, lm.gh)]
    cuts.append(_brace("forearm_brace", b, forearm["link"], forearm["brace_point"], lm.forearm_segment,
                       lm.forearm_rotation, lm.forearm_origin))
    cuts += b.anchors.pop("_cuts", {}).values()
    motors = [Motor("shoulder_abduction", "shoulder_abduction_motor", STUDY_MOTORS["shoulder_abduction"]),
              Motor("shoulder_flexion_front", "shoulder_flexion_crank", STUDY_MOTORS["shoulder_flexion_front"])]
    if flexion_drive == FOUR_BAR:
        motors.append(Motor("shoulder_flexion_rear", "shoulder_flexion_rear_crank", STUDY_MOTORS["shoulder_flexion_rear"]))
    motors += [Motor("elbow_flexion", "elbow_motor", STUDY_MOTORS["elbow_flexion"]),
               Motor("pro_sup", "pro_sup_motor", STUDY_MOTORS["pro_sup"])]
    springs = (TorsionSpring("shoulder_abduction_spring", "shoulder_abduction_motor"),
               TorsionSpring("elbow_spring", "elbow_motor"))
    gas = b.anchors.pop("_gas_spring")
    return b, tuple(cuts), tuple(motors), springs, gas


def _shoulder_module(b: _Builder, lm: Landmarks, d: dict, alignment: Alignment, drive: str) -> str:
    gh = lm.gh
    aa_axis = lm.humerus_rotation @ -X   # positive rotation abducts the arm
    fe_axis = lm.humerus_rotation @ Z    # positive rotation flexes it
    P4 = gh + d["aa_bearing_offset"] * aa_axis
    P2 = P4 - d["rail_to_bearing_depth"] * X
    half = d["rail_to_bearing_depth"] / 2
    if not isinstance(half, ca.SX) and d["yaw_link_length"] <= half:
        raise ValueError("yaw_link_length must exceed half of rail_to_bearing_depth (the links must reach P4)")
    P3 = (P2 + P4) / 2 - _sqrt(d["yaw_link_length"] ** 2 - half**2) * Z
    b.add("shoulder_elevation_slide", ROOT, "shoulder_slider", PRISMATIC, P2, Y, lower=-0.08, upper=0.08,
          study_index=1)
    b.add("girdle_yaw_1", "shoulder_slider", "yaw_link_1", REVOLUTE, P2, Y, lower=-150 * DEG, upper=150 * DEG,
          study_index=2)
    b.add("girdle_yaw_2", "yaw_link_1", "yaw_link_2", REVOLUTE, P3, Y, lower=-150 * DEG, upper=150 * DEG,
          study_index=3)
    b.add("girdle_yaw_3", "yaw_link_2", "aa_bracket", REVOLUTE, P4, Y, lower=-150 * DEG, upper=150 * DEG,
          study_index=4)
    off = alignment.of("shoulder_abduction")
    point, axis = off.apply(gh, P4, aa_axis)
    b.add("shoulder_abduction_motor", "aa_bracket", "aa_link", REVOLUTE, P4, axis, point, -30 * DEG, 120 * DEG,
          "shoulder_abduction", 5)
    for link, name, value in (("shoulder_slider", "box", P2), ("yaw_link_1", "segment", (P2, P3)),
                              ("yaw_link_2", "segment", (P3, P4)), ("aa_bracket", "motor:shoulder_abduction", P4)):
        b.anchor(link, name, value)

    A = gh + d["shoulder_lateral_offset"] * fe_axis
    c0 = unit((lm.elbow - gh) - np.dot(lm.elbow - gh, fe_axis) * fe_axis)  # cranks' rest direction, in-plane
    n0 = np.cross(fe_axis, c0)
    B = A + d["crank_length"] * c0
    fe = alignment.of("shoulder_flexion")
    G = lambda p: fe.apply(gh, p)  # noqa: E731 - the offset moves the four-bar rigidly about the anatomical axis
    axis = fe.rotation_matrix @ fe_axis
    b.add("shoulder_flexion_crank", "aa_link", "upper_arm_link", REVOLUTE, A, axis, G(A), -45 * DEG, 125 * DEG,
          "shoulder_flexion", 6)
    b.anchor("aa_link", "segment", (P4, A))
    if drive == FOUR_BAR:
        phi = d["ground_link_angle"]
        D = A + d["ground_link_length"] * (_cos(phi) * c0 + _sin(phi) * n0)
        C = D + (B - A)
        b.add("shoulder_flexion_rear_crank", "aa_link", "fe_crank", REVOLUTE, D, axis, G(D), -45 * DEG, 125 * DEG,
              "shoulder_flexion", 7)
        b.add("four_bar_coupler", "fe_crank", "fe_coupler", REVOLUTE, C, axis, G(C), -125 * DEG, 45 * DEG,
              study_index=8)
        frame = fe.rotation_matrix @ np.column_stack([c0, n0, fe_axis])
        b.anchor("_cuts", "four_bar", Cut("four_bar", BALL_CUT, "fe_coupler", b.local("fe_coupler", G(B)),
                                          "upper_arm_link", b.local("upper_arm_link", G(B)), False,
                                          frame=mat3(frame), components=(0, 1)))
        G1, G2 = G(D - d["gas_spring_ground_arm"] * c0), G(D + d["gas_spring_crank_arm"] * c0)
        spring_link = "fe_crank"
        b.anchor("aa_link", "motor:shoulder_flexion_rear", D)
        b.anchor("aa_link", "ground_segment", (A, D))
        b.anchor("fe_crank", "segment", (D, C))
        b.anchor("fe_coupler", "segment", (C, B))
    else:
        G1, G2 = G(A - d["gas_spring_ground_arm"] * c0), G(A + d["gas_spring_crank_arm"] * c0)
        spring_link = "upper_arm_link"
    b.anchor("aa_link", "motor:shoulder_flexion_front", A)
    b.anchor("aa_link", "gas_spring", (G1, G2))
    b.anchors["_gas_spring"] = TensionSpring("flexion_gas_spring", "aa_link", b.local("aa_link", G1), spring_link,
                                             b.local(spring_link, G2))
    return "upper_arm_link"


def _elbow_module(b: _Builder, lm: Landmarks, d: dict, alignment: Alignment, parent: str) -> dict:
    E, e, u = lm.elbow, unit(lm.elbow_axis), lm.forearm_direction
    n = unit(np.cross(e, u))
    E_lat = E + d["elbow_lateral_offset"] * e
    off = alignment.of("elbow_flexion")
    point, axis = off.apply(E, E_lat, e)
    b.add("elbow_motor", parent, "forearm_link", REVOLUTE, E_lat, axis, point, -10 * DEG, 155 * DEG,
          "elbow_flexion", 9)
    P10, P12, P13 = (E + d[k] * u for k in ("forearm_slider_distance", "forearm_roll_distance",
                                             "forearm_hinge_distance"))
    b.add("forearm_axial_slide", "forearm_link", "forearm_slider_axial", PRISMATIC, P10, u, lower=-0.05, upper=0.05,
          study_index=10)
    b.add("forearm_lateral_slide", "forearm_slider_axial", "forearm_slider_lateral", PRISMATIC, P10, e,
          lower=-0.03, upper=0.03, study_index=11)
    b.add("forearm_roll", "forearm_slider_lateral", "forearm_roll", REVOLUTE, P12, n, lower=-30 * DEG,
          upper=30 * DEG, study_index=12)
    b.add("forearm_hinge", "forearm_roll", "forearm_hinge", REVOLUTE, P13, e, lower=-30 * DEG, upper=30 * DEG,
          study_index=13)
    F = E + d["forearm_brace_distance"] * u
    p = unit(lm.pro_sup_axis)
    P14 = lm.pro_sup_point + _dot(F - lm.pro_sup_point, p) * p  # the ring's centre: on the axis, at the brace
    ps = alignment.of("pro_sup")
    point, axis = ps.apply(P14, P14, p)
    b.add("pro_sup_motor", "forearm_hinge", "pro_sup_ring", REVOLUTE, P14, axis, point, -100 * DEG, 100 * DEG,
          "pro_sup", 14)
    b.anchor(parent, "segment", (b.origins[parent], E_lat))
    b.anchor(parent, "motor:elbow_flexion", E_lat)
    b.anchor("forearm_link", "segment", (E_lat, P13 + d["elbow_lateral_offset"] * e))
    b.anchor("forearm_slider_axial", "box", P10)
    b.anchor("forearm_slider_lateral", "box", P10)
    b.anchor("forearm_roll", "box", P12)
    b.anchor("forearm_hinge", "box", P13)
    b.anchor("forearm_hinge", "motor:pro_sup", P14)
    b.anchor("pro_sup_ring", "brace:forearm", F)
    return {"link": "pro_sup_ring", "brace_point": F}


def _brace(name: str, b: _Builder, link: str, point: np.ndarray, segment: str, R_segment, p_segment) -> Cut:
    """A body cut: the link and the segment share `point` and the segment's orientation (as at reference)."""
    b.anchor(link, f"brace:{name.removesuffix('_brace')}", point)
    return Cut(name, BODY_CUT, link, b.local(link, point), segment, b.vec(R_segment.T @ (point - p_segment)), True,
               rotation=mat3(R_segment))


def elbow_only_device(lm: Landmarks, dims: dict[str, float], alignment: Alignment | None = None,
                      single_joint: bool = False, inertia: dict | None = None,
                      reference_q_user: tuple[float, ...] = ()) -> Device:
    """The elbow module alone with its upper-arm link fixed to the back brace: for a user whose upper arm does
    not move relative to the thorax (the planar elbow-only check). `single_joint`: the elbow motor alone, closed
    by the forearm brace's rotation about the elbow axis only (h = q_v − q_u, the DESIGN sign check), which
    needs the elbow axis along the segment frame's z. `reference_q_user`: the user's pose `lm` was taken at."""
    alignment = alignment or Alignment()
    b = _Builder([], {ROOT: np.zeros(3)}, {})
    if single_joint:
        e = unit(lm.elbow_axis)
        E_lat = lm.elbow + dims["elbow_lateral_offset"] * e
        point, axis = alignment.of("elbow_flexion").apply(lm.elbow, E_lat, e)
        b.add("elbow_motor", ROOT, "forearm_link", REVOLUTE, E_lat, axis, point, -10 * DEG, 155 * DEG,
              "elbow_flexion", 9)
        F = lm.elbow + dims["forearm_brace_distance"] * lm.forearm_direction
        b.anchor("forearm_link", "segment", (E_lat, F))
        cut = _brace("forearm_brace", b, "forearm_link", F, lm.forearm_segment, lm.forearm_rotation, lm.forearm_origin)
        cuts = (Cut(cut.name, cut.kind, cut.link, cut.point_link, cut.other, cut.point_other, True, cut.rotation,
                    components=(5,)),)
        motors = (Motor("elbow_flexion", "elbow_motor"),)
    else:
        forearm = _elbow_module(b, lm, dims, alignment, ROOT)
        cuts = (_brace("forearm_brace", b, forearm["link"], forearm["brace_point"], lm.forearm_segment,
                       lm.forearm_rotation, lm.forearm_origin),)
        motors = (Motor("elbow_flexion", "elbow_motor"), Motor("pro_sup", "pro_sup_motor"))
    if inertia is None:
        inertia = {}
    return Device("elbow_only", tuple(b.joints), inertia, cuts, motors, (TorsionSpring("elbow_spring", "elbow_motor"),),
                  (), tuple(map(float, reference_q_user)), {"anchors": _jsonable_anchors(b.anchors)})


def _jsonable_anchors(anchors: dict) -> dict:
    out = {}
    for link, named in anchors.items():
        if link.startswith("_"):
            continue
        out[link] = {k: (np.asarray(v).tolist() if not isinstance(v, tuple) else [np.asarray(x).tolist() for x in v])
                     for k, v in named.items()}
    return out


__all__ = ["study_device", "parametric_device", "elbow_only_device", "Landmarks", "AxisOffset", "Alignment", "FOUR_BAR", "DIRECT"]
