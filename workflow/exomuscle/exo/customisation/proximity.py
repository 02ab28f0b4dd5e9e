"""How close the device sits to its user, and whether it collides: the distances d_1–8 (Eq. 5.3, Figure 5.3) and
the collision gaps of the geometric customisation, as CasADi expressions of (q_u, q_v, l_E).

The user's volumes (ratios of the subject's measurements, `BodyVolumes`): the torso as a vertical elliptic
cylinder between the incisura jugularis (the thorax origin) and C7, the shoulder as a sphere about the
glenohumeral centre, the upper arm and the forearm as cylinders about the GH–elbow and elbow–wrist lines, the
elbow as a sphere about its centre. The device's links are tubes (`link_radius`) through their anchor points and
its motors cylinders of radius `motor_radius` about their points; a gap is the distance between a device point and
a volume's surface less the device part's radius, ≥ 0 when they do not collide. Points sample each link's axis
(its ends and middle); the abduction link is the L-shaped bracket P4 → K → A round the shoulder
(K = P4 + (A − GH)), not the straight P4–A line of the mass model, which would cut through the shoulder.

The distances, our mapping of the study's d_1–8 onto this device (the study's Figure 5.3 is not in its text):
  d1 rail P2 (yaw joint q2) – C7          d5 flexion pivot A (motor q6) – GH centre
  d2 yaw joint q3 at P3 – scapula's TS    d6 GH centre – the abduction motor's axis line (q5)      α = 5
  d3 abduction bearing P4 – TS            d7 GH centre – the flexion motor's axis line (q6)        α = 5
  d4 P4 – GH centre                       d8 elbow motor (q9) – elbow centre
d6 and d7 are the shoulder's misalignment: both axes pass through GH at the reference assembly and, the loop
closed, stay there (the upper-arm link moves with the humerus, GH is a fixed point of its flexion joint), so they
are zero on the exact closure and measure how far the penalised closure lets the shoulder axes stray.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from exomuscle.exo.device.architecture import Landmarks
from exomuscle.exo.device.dimensions import anthropometry
from exomuscle.exo.device.symbolic import SymbolicDevice
from exomuscle.model.definition import Model
from exomuscle.model.symbolic import SymbolicModel

DISTANCES = ("d1", "d2", "d3", "d4", "d5", "d6", "d7", "d8")
DISTANCE_TEXT = {"d1": "rail P2 (q2) to C7", "d2": "yaw joint P3 (q3) to the scapula's TS",
                 "d3": "abduction bearing P4 (q4, q5) to TS", "d4": "P4 to the GH centre",
                 "d5": "flexion pivot A (q6) to the GH centre", "d6": "GH centre to the abduction axis (q5)",
                 "d7": "GH centre to the flexion axis (q6)", "d8": "elbow motor (q9) to the elbow centre"}


@dataclass(frozen=True)
class BodyVolumes:
    """The user's collision volumes as ratios (radius / measurement of dimensions.anthropometry) and the
    device's part radii (m)."""

    torso_half_width_ratio: float = 0.80     # of the shoulder half-width
    shoulder_radius_ratio: float = 0.17      # of the humerus length
    upper_arm_radius_ratio: float = 0.13     # of the humerus length
    elbow_radius_ratio: float = 0.15         # of the forearm length
    forearm_radius_ratio: float = 0.14       # of the forearm length
    link_radius: float = 0.012
    motor_radius: float = 0.025

    def radii(self, model: Model) -> dict[str, float]:
        m = anthropometry(model)
        return {"torso_half_width": self.torso_half_width_ratio * m["shoulder_half_width"],
                "shoulder": self.shoulder_radius_ratio * m["humerus_length"],
                "upper_arm": self.upper_arm_radius_ratio * m["humerus_length"],
                "elbow": self.elbow_radius_ratio * m["forearm_length"],
                "forearm": self.forearm_radius_ratio * m["forearm_length"]}


def smooth_norm(v, eps: float):
    """sqrt(|v|² + ε²): differentiable at zero, within ε of the norm."""
    return ca.sqrt(ca.sumsqr(v) + eps**2)


def _line_distance(point, a, b, eps):
    """Distance from `point` to the infinite line through a and b."""
    u = (b - a) / ca.norm_2(b - a)
    return smooth_norm(ca.cross(point - a, u), eps)


class Proximity:
    """The distances and collision gaps of one parametric device (architecture.parametric_device) on its user."""

    def __init__(self, model: Model, user: SymbolicModel, sdev: SymbolicDevice, geometry: dict,
                 volumes: BodyVolumes, landmarks: dict[str, str | dict], eps: float = 1e-5):
        """`geometry`: what architecture.parametric_device returns beside the device (anchors, origins)."""
        self.model, self.user, self.sdev, self.volumes, self.eps = model, user, sdev, volumes, eps
        self.points, self.origins = geometry["anchors"], geometry["origins"]
        self.gh_reference = Landmarks.of(model).gh
        self.radii = volumes.radii(model)
        self.landmarks = {key: self._landmark(key, spec) for key, spec in landmarks.items()}
        R_h, self.gh = user.body_pose("humerus")
        _, self.elbow = user.body_pose("ulna")
        R_r, p_r = user.body_pose("radius")
        self.wrist = p_r + R_r @ ca.DM(np.asarray(model.joint("radiocarpal").location, float))
        c7 = np.asarray(ca.DM(self.landmarks["c7"])).ravel()  # on the thorax: a constant
        self.torso_centre_x, self.torso_half_depth = c7[0] / 2.0, abs(c7[0]) / 2.0

    def _landmark(self, key: str, spec: str | dict):
        """A landmark: a marker of the subject's model by name, or, for a marker set without it, a point
        {segment, position} given in the segment's unscaled bone frame (as the marker sets' priors are) and scaled
        with the segment, as calibration scaled the subject's bones."""
        if isinstance(spec, str):
            if spec not in self.model.markers:
                raise KeyError(f"landmark {key}: {spec!r} is not a marker of the subject's model "
                               f"(markers: {sorted(self.model.markers)}); give a point {{segment, position}} instead")
            mk = self.model.markers[spec]
            body, local = mk.body, np.asarray(mk.position, float)
        else:
            body = spec.get("segment")
            if body not in self.model.scales:
                raise KeyError(f"landmark {key}: segment {body!r} is not a body of the subject's model "
                               f"(bodies: {sorted(self.model.scales)})")
            local = np.asarray(spec.get("position"), float) * self.model.scales[body]
            if local.shape != (3,) or not np.all(np.isfinite(local)):
                raise ValueError(f"landmark {key}: position must be 3 finite numbers (m), got {spec.get('position')!r}")
        R, p = self.user.body_pose(body)
        return p + R @ ca.DM(local)

    # --- device points ------------------------------------------------------------------------------------
    def point(self, link: str, name: str, end: int | None = None):
        local = self.points[link][name]
        local = local if end is None else local[end]
        return self.sdev.link_point(link, local if isinstance(local, ca.SX) else np.asarray(local, float))

    def origin(self, link: str):
        return self.sdev.link_pose(link)[1]

    def _axis_line(self, joint: str):
        j = self.sdev.device.joints[self.sdev.device.joint_index(joint)]
        R, p = self.sdev.link_pose(j.parent)
        s = j.axis_point if isinstance(j.axis_point, ca.SX) else ca.DM(np.asarray(j.axis_point, float))
        return p + R @ s, R @ ca.DM(np.asarray(j.axis, float))

    # --- distances d1–8 ----------------------------------------------------------------------------------
    def distances(self, smooth: bool = True) -> ca.SX:
        """(8,) d1..d8 in m; `smooth` adds the ε that makes them differentiable at zero (the NLP's), else exact."""
        eps = self.eps if smooth else 0.0
        norm = (lambda v: smooth_norm(v, eps)) if smooth else ca.norm_2  # noqa: E731
        P2, P3, P4 = self.origin("shoulder_slider"), self.origin("yaw_link_2"), self.origin("aa_bracket")
        A, E_lat = self.origin("upper_arm_link"), self.origin("forearm_link")
        ts, c7 = self.landmarks["ts"], self.landmarks["c7"]
        out = [norm(P2 - c7), norm(P3 - ts), norm(P4 - ts), norm(P4 - self.gh), norm(A - self.gh)]
        for joint in ("shoulder_abduction_motor", "shoulder_flexion_crank"):
            s, a = self._axis_line(joint)
            out.append(norm(ca.cross(self.gh - s, a)))
        out.append(norm(E_lat - self.elbow))
        return ca.vertcat(*out)

    # --- collision gaps ----------------------------------------------------------------------------------
    def _segments(self) -> list[tuple[str, object, object, float]]:
        """(label, start, end, radius) of each device tube, and single points (start is end) for motors."""
        link, motor = self.volumes.link_radius, self.volumes.motor_radius
        P2, P3, P4 = self.origin("shoulder_slider"), self.origin("yaw_link_2"), self.origin("aa_bracket")
        A, E_lat = self.origin("upper_arm_link"), self.origin("forearm_link")
        # the L bracket's corner, carried by the abduction link: its reference location minus that link's origin
        A_local = self.points["aa_link"]["segment"][1]
        K = self.sdev.link_point("aa_link", A_local + self.origins["aa_link"] - self.gh_reference)
        segs = [("yaw_link_1", P2, P3, link), ("yaw_link_2", P3, P4, link), ("aa_bracket_motor", P4, P4, motor),
                ("aa_link_back", P4, K, link), ("aa_link_side", K, A, link), ("flexion_motor_front", A, A, motor),
                ("upper_arm_link", A, E_lat, link), ("elbow_motor", E_lat, E_lat, motor),
                ("forearm_link", self.point("forearm_link", "segment", 0), self.point("forearm_link", "segment", 1),
                 link)]
        if "fe_crank" in self.points:
            D = self.origin("fe_crank")
            C = self.origin("fe_coupler")
            B = self.point("fe_coupler", "segment", 1)
            segs += [("flexion_motor_rear", D, D, motor), ("rear_crank", D, C, link), ("coupler", C, B, link)]
        return segs

    # which user volumes each device part is kept out of
    PAIRS = {"yaw_link_1": ("torso",), "yaw_link_2": ("torso", "shoulder"), "aa_bracket_motor": ("torso", "shoulder"),
             "aa_link_back": ("shoulder",), "aa_link_side": ("shoulder",), "flexion_motor_front": ("shoulder",),
             "upper_arm_link": ("upper_arm",), "elbow_motor": ("elbow",), "forearm_link": ("forearm",),
             "flexion_motor_rear": ("shoulder",), "rear_crank": ("shoulder", "upper_arm"),
             "coupler": ("shoulder", "upper_arm")}

    def gaps(self) -> tuple[ca.SX, list[str]]:
        """Collision gaps (m, ≥ 0 without collision) and their labels `part@t:volume`."""
        rows, labels = [], []
        for label, a, b, radius in self._segments():
            ts = (0.0,) if a is b else (0.0, 0.5, 1.0)
            for t in ts:
                x = a + t * (b - a)
                for volume in self.PAIRS[label]:
                    rows.append(self._gap(x, volume) - radius)
                    labels.append(f"{label}@{t:g}:{volume}")
        return ca.vertcat(*rows), labels

    def _gap(self, x, volume: str):
        r = self.radii
        if volume == "torso":  # outside the ellipse grown by the part: a sufficient, smooth test
            ex = (x[0] - self.torso_centre_x) / self.torso_half_depth
            ez = x[2] / r["torso_half_width"]
            return (ca.sqrt(ex**2 + ez**2) - 1.0) * ca.fmin(self.torso_half_depth, r["torso_half_width"])
        if volume == "shoulder":
            return smooth_norm(x - self.gh, self.eps) - r["shoulder"]
        if volume == "elbow":
            return smooth_norm(x - self.elbow, self.eps) - r["elbow"]
        if volume == "upper_arm":
            return _line_distance(x, self.gh, self.elbow, self.eps) - r["upper_arm"]
        if volume == "forearm":
            return _line_distance(x, self.elbow, self.wrist, self.eps) - r["forearm"]
        raise KeyError(volume)
