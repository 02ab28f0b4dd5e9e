"""The device's dimensions l_E and the alignment offsets of its motorised joints, as parameters.

Each dimension starts as a proportional ratio of one of the subject's measurements taken on the scaled model at
its reference pose (the study's l_E,ini, chapter 5.1.2): the humerus length L_h (glenohumeral to elbow centre),
the forearm length L_f (elbow centre to wrist centre) and the shoulder half-width W_s (lateral distance of the
glenohumeral centre from the incisura jugularis). The geometric customisation (Eq. 5.1–5.3) will move them.
This is our set of 15 lengths and one angle, the ones this model's kinematics need; the study's 17 (Figure 5.2)
are not given numerically in its text.

Top view of the shoulder module (x anterior up the page, z lateral to the right)::

    x (anterior)
    ^       GH ---- shoulder_lateral_offset ----> A  (four-bar pivot, on the flexion axis)
    |       ^
    |       | aa_bearing_offset (back along the abduction axis)
    |       P4   abduction bearing: the yaw q4 and the abduction motor q5
    |      /
    |    P3      yaw links P2-P3 and P3-P4, each yaw_link_length, bent medially at P3
    |      \
    |       P2   back-brace rail, rail_to_bearing_depth straight behind P4: the yaw of the arm swings P4
    |            sideways, across the P2-P4 line, where the two links' reach barely changes
    +-----------------------------------------> z (lateral)
    q1 slides vertically on the rail at P2; q2, q3, q4 turn about vertical axes at P2, P3, P4

Sagittal view of the four-bar (a parallelogram in the FE plane, A and D on the AA link)::

            D ---- ground_link_length, at ground_link_angle from the crank's rest direction (anterior-superior)
           / \\
          /   \\ gas spring G1-G2 (G1 on the AA link, gas_spring_ground_arm above D; G2 on the rear crank,
         A     C                                                   gas_spring_crank_arm from D)
         |     |   crank_length: A-B (the upper-arm link, motor q6) and D-C (the rear crank, motor q7)
         B-----+   coupler C-B (q8), closed at B by the ball cut (two equations in the FE plane)
         |
         U  upper-arm brace, upper_arm_brace_distance from GH along the humerus
         |
         E  elbow motor q9 on the elbow axis, elbow_lateral_offset lateral of the elbow centre
          \\ forearm link: sliders q10 (along the forearm) and q11 (along the elbow axis) at
           \\ forearm_slider_distance, roll q12 (anterior axis) at forearm_roll_distance, hinge q13 (parallel to
            \\ the elbow axis) at forearm_hinge_distance, pro-sup motor q14 on the pro-sup axis,
             F forearm brace, forearm_brace_distance from the elbow along the forearm
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from exomuscle.model.definition import Model
from exomuscle.model.numeric import body_poses

# name: (ratio, measurement, unit, what it is)
DIMENSIONS: dict[str, tuple[float, str, str, str]] = {
    "aa_bearing_offset": (0.15, "humerus_length", "m",
                          "glenohumeral centre to the abduction bearing P4, back along the abduction axis"),
    "yaw_link_length": (0.60, "shoulder_half_width", "m", "each of the two yaw links P2-P3 and P3-P4"),
    "rail_to_bearing_depth": (0.60, "shoulder_half_width", "m",
                              "the back-brace rail P2 to the abduction bearing P4, straight back (posterior)"),
    "shoulder_lateral_offset": (0.30, "shoulder_half_width", "m",
                                "glenohumeral centre to the four-bar pivot A, laterally along the flexion axis"),
    "crank_length": (0.40, "humerus_length", "m", "four-bar cranks A-B (upper-arm link) and D-C (rear crank)"),
    "ground_link_length": (0.25, "humerus_length", "m", "four-bar ground link A-D on the abduction link"),
    "ground_link_angle": (np.deg2rad(130.0), "none", "rad",
                          "angle from the cranks' rest direction to A-D in the flexion plane: the parallelogram "
                          "flattens at this flexion and 180 degrees away, so both lie outside the tasks' range"),
    "gas_spring_ground_arm": (0.15, "humerus_length", "m",
                              "D to the gas spring's anchor G1 on the abduction link, opposite the cranks' rest direction"),
    "gas_spring_crank_arm": (0.30, "humerus_length", "m", "D to the gas spring's anchor G2 along the rear crank"),
    "upper_arm_brace_distance": (0.55, "humerus_length", "m",
                                 "glenohumeral centre to the upper-arm brace centre, along the humerus"),
    "forearm_brace_distance": (0.70, "forearm_length", "m", "elbow centre to the forearm brace centre, along the forearm"),
    "elbow_lateral_offset": (0.20, "forearm_length", "m", "elbow centre to the elbow motor, along the elbow axis"),
    "forearm_slider_distance": (0.30, "forearm_length", "m",
                                "elbow centre to the forearm sliders q10-q11, along the forearm"),
    "forearm_roll_distance": (0.45, "forearm_length", "m", "elbow centre to the roll joint q12, along the forearm"),
    "forearm_hinge_distance": (0.60, "forearm_length", "m", "elbow centre to the hinge q13, along the forearm"),
}

# The motorised joints' anatomical axes (the motion each assists); an offset moves the device's axis off it.
ALIGNED_ROLES = ("shoulder_abduction", "shoulder_flexion", "elbow_flexion", "pro_sup")


def anthropometry(model: Model) -> dict[str, float]:
    """The subject's measurements the ratios apply to, on the scaled model at its neutral pose (m)."""
    poses = body_poses(model, model.neutral)
    gh = poses["humerus"][1]
    elbow = poses["ulna"][1]
    R_r, p_r = poses["radius"]
    wrist = p_r + R_r @ np.asarray(model.joint("radiocarpal").location)
    return {"humerus_length": float(np.linalg.norm(elbow - gh)), "forearm_length": float(np.linalg.norm(wrist - elbow)),
            "shoulder_half_width": float(gh[2]), "none": 1.0}


@dataclass(frozen=True)
class Dimension:
    name: str
    value: float
    ratio: float
    measurement: str
    unit: str
    description: str


def initial_dimensions(model: Model, overrides: dict[str, float] | None = None) -> dict[str, Dimension]:
    """l_E,ini: every dimension as its ratio times the subject's measurement; `overrides` sets values (SI)."""
    measured = anthropometry(model)
    overrides = overrides or {}
    unknown = set(overrides) - set(DIMENSIONS)
    if unknown:
        raise KeyError(f"unknown device dimensions {sorted(unknown)}; known: {sorted(DIMENSIONS)}")
    out = {}
    for name, (ratio, measurement, unit, text) in DIMENSIONS.items():
        value = float(overrides.get(name, ratio * measured[measurement]))
        if unit == "m" and value <= 0:
            raise ValueError(f"dimension {name} must be positive, got {value}")
        out[name] = Dimension(name, value, ratio, measurement, unit, text)
    return out


def dimension_values(dims: dict[str, Dimension]) -> dict[str, float]:
    return {k: d.value for k, d in dims.items()}


@dataclass(frozen=True)
class AxisOffset:
    """How far a motorised joint's axis sits from the anatomical axis it assists, at the reference assembly:
    `translation` (m) moves the axis line, `rotation` (rotation vector, rad) turns its direction about the
    anatomical axis point; both in thorax-frame directions. Zero is an ideally aligned joint."""

    translation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotation: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def is_zero(self) -> bool:
        return not (np.any(self.translation) or np.any(self.rotation))

    @property
    def rotation_matrix(self) -> np.ndarray:
        theta = np.asarray(self.rotation, float)
        angle = np.linalg.norm(theta)
        if angle == 0:
            return np.eye(3)
        k = theta / angle
        K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K

    def apply(self, pivot, point, direction=None):
        """The offset applied to a point of the joint's geometry (rigidly about `pivot`) and to an axis."""
        Rm = self.rotation_matrix
        # numbers become arrays; a CasADi expression of the dimensions (the customisation) stays one
        pivot, point = (x if hasattr(x, "nnz") else np.asarray(x, float) for x in (pivot, point))
        moved = pivot + np.asarray(self.translation) + Rm @ (point - pivot)
        return moved if direction is None else (moved, Rm @ np.asarray(direction))


@dataclass(frozen=True)
class Alignment:
    """The offsets of the four assisted axes (the two flexion motors of the four-bar share one: the four-bar
    moves as a whole)."""

    offsets: dict[str, AxisOffset] = field(default_factory=dict)

    def __post_init__(self):
        unknown = set(self.offsets) - set(ALIGNED_ROLES)
        if unknown:
            raise KeyError(f"alignment offsets for unknown axes {sorted(unknown)}; known: {ALIGNED_ROLES}")

    def of(self, role: str) -> AxisOffset:
        return self.offsets.get(role, AxisOffset())

    def with_offset(self, role: str, offset: AxisOffset) -> "Alignment":
        return replace(self, offsets={**self.offsets, role: offset})

    @classmethod
    def from_config(cls, cfg: dict | None) -> "Alignment":
        """{role: {translation_m: [..], rotation_deg: [..]}} -> Alignment (degrees only at this edge)."""
        cfg = cfg or {}
        return cls({role: AxisOffset(tuple(map(float, o.get("translation_m", (0, 0, 0)))),
                                     tuple(np.deg2rad(np.asarray(o.get("rotation_deg", (0, 0, 0)), float)).tolist()))
                    for role, o in cfg.items()})
