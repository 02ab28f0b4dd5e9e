"""The exoskeleton as plain data: links, joints, loop cuts, motors and springs (JSON in, JSON out).

Like `model.definition`, nothing here is symbolic, so a device can be written between pipeline jobs and read
back exactly. Conventions are the human model's: the device's root link (the back brace) is fixed to the thorax,
whose frame is the ground (x anterior, y superior, z lateral for the right arm); every link frame is parallel
to the thorax frame when all device coordinates are zero (the reference assembly), so locations and axes are
given in thorax-frame directions.

A joint moves its child about (revolute) or along (prismatic) `axis`. A revolute joint rotates about the line
through `axis_point`; the child's frame origin is `origin` at q = 0. Keeping the two apart is what makes an
alignment offset a one-line change: moving the axis line (axis_point, axis) leaves the link geometry of the
reference assembly where it was and only changes how the joint moves.

Cuts close the loops (ROBOTRAN's cutting methods, the study's chapter 2.4.2.1):
- a body cut (a brace) makes a device link and a user segment share a point and an orientation: six equations,
  expressed in the segment's frame (three for position, three for orientation);
- a ball cut makes two device links share a point (three equations; a planar loop keeps the two in its plane).
`components` selects which equations a cut contributes, so the mobility count is explicit.
"""
from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from exomuscle.core.io import write_text_atomic
from exomuscle.model.definition import BodyInertia

REVOLUTE, PRISMATIC = "revolute", "prismatic"
BODY_CUT, BALL_CUT = "body", "ball"
PASSIVE = "passive"
ROOT = "back_brace"  # the device's root link, rigidly fixed to the thorax
CUT_EQUATIONS = ("x", "y", "z", "rx", "ry", "rz")  # the six equations of a body cut, in the cut's frame

Vec3 = tuple[float, float, float]
Mat3 = tuple[tuple[float, float, float], ...]


@dataclass(frozen=True)
class DeviceJoint:
    """One device coordinate q_E: `role` is PASSIVE or the anatomical motion it is aligned with and assists
    (a motorised joint, or the passive follower of one); `study_index` is its q_E number in Figure 5.1."""

    name: str
    parent: str
    child: str
    kind: str
    origin: Vec3
    axis: Vec3
    axis_point: Vec3
    lower: float
    upper: float
    role: str = PASSIVE
    study_index: int | None = None

    def __post_init__(self):
        if self.kind not in (REVOLUTE, PRISMATIC):
            raise ValueError(f"joint {self.name}: kind {self.kind!r} is not {REVOLUTE!r} or {PRISMATIC!r}")
        if not self.lower < self.upper:
            raise ValueError(f"joint {self.name}: lower bound {self.lower} is not below upper {self.upper}")
        if abs(np.linalg.norm(self.axis) - 1.0) > 1e-9:
            raise ValueError(f"joint {self.name}: axis {self.axis} is not a unit vector")


@dataclass(frozen=True)
class Cut:
    """A loop closure between a device link and either a user segment (`other_is_user`, a brace) or another
    device link. Position equations: Fᵀ R_otherᵀ (p_link − p_other) with F = `frame` (columns: the cut frame
    in the other side's frame); orientation equations (body cuts): vee of the skew part of
    Fᵀ R_otherᵀ R_link C, with C = `rotation` the orientation of the other side's frame in the link's frame at
    closure (R_link C = R_other). For a brace, its multipliers are the wrench on the device (force in N, moment
    in N·m, at the cut point, in the segment's frame): the user receives its opposite."""

    name: str
    kind: str
    link: str
    point_link: Vec3
    other: str
    point_other: Vec3
    other_is_user: bool
    rotation: Mat3 = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    frame: Mat3 = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    components: tuple[int, ...] = (0, 1, 2, 3, 4, 5)

    def __post_init__(self):
        if self.kind not in (BODY_CUT, BALL_CUT):
            raise ValueError(f"cut {self.name}: kind {self.kind!r} is not {BODY_CUT!r} or {BALL_CUT!r}")
        available = 6 if self.kind == BODY_CUT else 3
        if not self.components or any(not 0 <= c < available for c in self.components) \
                or len(set(self.components)) != len(self.components):
            raise ValueError(f"cut {self.name}: components {self.components} must be distinct, in 0..{available - 1}")

    @property
    def n_equations(self) -> int:
        return len(self.components)

    @property
    def equation_names(self) -> tuple[str, ...]:
        return tuple(f"{self.name}_{CUT_EQUATIONS[c]}" for c in self.components)


@dataclass(frozen=True)
class Motor:
    """A motor slot on a joint: `catalogue_model` names a row of resources/exo/motors.csv (None: unsized)."""

    name: str
    joint: str
    catalogue_model: str | None = None


@dataclass(frozen=True)
class TorsionSpring:
    """Q = −k (q − q0) on `joint`; k (N·m/rad) and q0 (rad) are the sizing's unknowns, given here as defaults."""

    name: str
    joint: str
    stiffness: float = 0.0
    rest_angle: float = 0.0


@dataclass(frozen=True)
class TensionSpring:
    """A gas spring between two link points that pulls them together with a force F ≥ 0 (N), independent of its
    length within its stroke (a tension gas spring's near-constant force)."""

    name: str
    link_a: str
    point_a: Vec3
    link_b: str
    point_b: Vec3
    force: float = 0.0
    stroke: tuple[float, float] = (0.0, np.inf)  # admissible length (m), for the customisation's constraint


@dataclass
class Device:
    """The exoskeleton: a tree of links rooted on the back brace (fixed to the thorax), closed by cuts."""

    name: str
    joints: tuple[DeviceJoint, ...]
    inertia: dict[str, BodyInertia]
    cuts: tuple[Cut, ...]
    motors: tuple[Motor, ...] = ()
    torsion_springs: tuple[TorsionSpring, ...] = ()
    tension_springs: tuple[TensionSpring, ...] = ()
    reference_q_user: tuple[float, ...] = ()  # the user's pose at which q_E = 0 assembles an aligned device
    info: dict = field(default_factory=dict)

    def __post_init__(self):
        links = {ROOT}
        for j in self.joints:
            if j.parent not in links:
                raise ValueError(f"joint {j.name}: parent {j.parent!r} is not the root or an earlier joint's child")
            if j.child in links:
                raise ValueError(f"joint {j.name}: link {j.child!r} has two parents")
            links.add(j.child)
        names = [j.name for j in self.joints]
        if len(set(names)) != len(names):
            raise ValueError("device joint names must be unique")
        for c in self.cuts:
            if c.link not in links or (not c.other_is_user and c.other not in links):
                raise ValueError(f"cut {c.name}: unknown link")
        for m in self.motors:
            self.joint_index(m.joint)
        for s in self.torsion_springs:
            self.joint_index(s.joint)
        unknown = set(self.inertia) - links
        if unknown:
            raise ValueError(f"inertia given for unknown links {sorted(unknown)}")

    # --- counts and names ---------------------------------------------------------------------------------
    @property
    def links(self) -> tuple[str, ...]:
        return (ROOT,) + tuple(j.child for j in self.joints)

    @property
    def coordinate_names(self) -> list[str]:
        return [j.name for j in self.joints]

    @property
    def n_q(self) -> int:
        return len(self.joints)

    @property
    def n_equations(self) -> int:
        return sum(c.n_equations for c in self.cuts)

    @property
    def equation_names(self) -> list[str]:
        return [n for c in self.cuts for n in c.equation_names]

    @property
    def lower(self) -> np.ndarray:
        return np.array([j.lower for j in self.joints])

    @property
    def upper(self) -> np.ndarray:
        return np.array([j.upper for j in self.joints])

    @property
    def mass(self) -> float:
        return float(sum(b.mass for b in self.inertia.values()))

    def joint_index(self, name: str) -> int:
        try:
            return self.coordinate_names.index(name)
        except ValueError:
            raise KeyError(f"no device joint {name!r}; joints are {self.coordinate_names}") from None

    def mobility(self) -> dict:
        """The mobility count: coordinates, loop equations, and the degrees of freedom the device adds to the
        user's (coordinates − equations; 0 means q_E follows from the user's coordinates)."""
        per_cut = {c.name: c.n_equations for c in self.cuts}
        return {"coordinates": self.n_q, "loop_equations": self.n_equations,
                "added_degrees_of_freedom": self.n_q - self.n_equations, "equations_per_cut": per_cut,
                "motors": len(self.motors)}

    # --- JSON ---------------------------------------------------------------------------------------------
    def to_json(self, path: str | Path) -> None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        write_text_atomic(path, json.dumps(asdict(self), indent=1, default=_jsonable))

    @classmethod
    def from_json(cls, path: str | Path) -> "Device":
        d = json.loads(Path(path).read_text())
        t3 = lambda v: tuple(float(x) for x in v)  # noqa: E731
        m3 = lambda m: tuple(t3(r) for r in m)  # noqa: E731
        joints = tuple(DeviceJoint(**{**j, "origin": t3(j["origin"]), "axis": t3(j["axis"]),
                                      "axis_point": t3(j["axis_point"])}) for j in d["joints"])
        inertia = {k: BodyInertia(v["mass"], t3(v["com"]), m3(v["inertia"])) for k, v in d["inertia"].items()}
        cuts = tuple(Cut(**{**c, "point_link": t3(c["point_link"]), "point_other": t3(c["point_other"]),
                            "rotation": m3(c["rotation"]), "frame": m3(c["frame"]),
                            "components": tuple(c["components"])}) for c in d["cuts"])
        tension = tuple(TensionSpring(**{**s, "point_a": t3(s["point_a"]), "point_b": t3(s["point_b"]),
                                         "stroke": t3(s["stroke"])}) for s in d["tension_springs"])
        return cls(d["name"], joints, inertia, cuts, tuple(Motor(**m) for m in d["motors"]),
                   tuple(TorsionSpring(**s) for s in d["torsion_springs"]), tension,
                   tuple(d["reference_q_user"]), d.get("info", {}))


def _jsonable(x):
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    raise TypeError(f"{type(x)} is not JSON-serialisable")


def vec3(v) -> Vec3:
    v = np.asarray(v, float).reshape(3)
    return (float(v[0]), float(v[1]), float(v[2]))


def mat3(m) -> Mat3:
    m = np.asarray(m, float).reshape(3, 3)
    return tuple(vec3(r) for r in m)
