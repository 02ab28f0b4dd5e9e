"""The upper-limb model as plain data: joints, coordinates, inertia and markers, scaled to one subject.

Kept free of CasADi so that it can be written to JSON between pipeline jobs and read back exactly
(jobs exchange files, never pickled symbolic objects).
"""
from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import yaml

from exomuscle.core.io import write_text_atomic
from exomuscle.core.resources import resource

BODIES = ("thorax", "clavicle", "scapula", "humerus", "ulna", "radius", "hand")
SKELETON_FILE = resource("model", "upper_limb.yaml")


@dataclass(frozen=True)
class Coordinate:
    """One rotational degree of freedom about a unit axis of its joint's child frame."""

    name: str
    axis: tuple[float, float, float]
    lower: float
    upper: float
    neutral: float


@dataclass(frozen=True)
class Joint:
    """Rotations applied in order (body-fixed) at `location`, given in the parent's frame."""

    name: str
    parent: str
    child: str
    location: tuple[float, float, float]
    coordinates: tuple[Coordinate, ...]


@dataclass(frozen=True)
class BodyInertia:
    mass: float
    com: tuple[float, float, float]
    inertia: tuple[tuple[float, float, float], ...]  # 3x3 about the COM, body frame


@dataclass(frozen=True)
class Marker:
    name: str
    body: str
    position: tuple[float, float, float]
    required: bool = True
    weight: float = 1.0
    landmark: bool = True  # a palpated bony landmark (defines the bone frame) rather than a technical marker


@dataclass
class Model:
    """A skeleton scaled to a subject; `scales` records the factor applied to each body's geometry."""

    joints: tuple[Joint, ...]
    inertia: dict[str, BodyInertia]
    markers: dict[str, Marker]
    scales: dict[str, float]
    info: dict = field(default_factory=dict)

    @property
    def coordinates(self) -> tuple[Coordinate, ...]:
        return tuple(c for j in self.joints for c in j.coordinates)

    @property
    def coordinate_names(self) -> list[str]:
        return [c.name for c in self.coordinates]

    @property
    def n_q(self) -> int:
        return len(self.coordinates)

    @property
    def lower(self) -> np.ndarray:
        return np.array([c.lower for c in self.coordinates])

    @property
    def upper(self) -> np.ndarray:
        return np.array([c.upper for c in self.coordinates])

    @property
    def neutral(self) -> np.ndarray:
        return np.array([c.neutral for c in self.coordinates])

    @property
    def marker_names(self) -> list[str]:
        return list(self.markers)

    def joint(self, name: str) -> Joint:
        for j in self.joints:
            if j.name == name:
                return j
        raise KeyError(f"no joint named {name!r}; joints are {[j.name for j in self.joints]}")

    def coordinate_index(self, name: str) -> int:
        try:
            return self.coordinate_names.index(name)
        except ValueError:
            raise KeyError(f"no coordinate named {name!r}; coordinates are {self.coordinate_names}") from None

    def replace_marker_positions(self, positions: dict[str, np.ndarray]) -> "Model":
        """The same model with some markers moved (positions in their bone frames)."""
        moved = {n: (Marker(n, m.body, tuple(map(float, positions[n])), m.required, m.weight, m.landmark)
                     if n in positions else m) for n, m in self.markers.items()}
        return self.with_markers(moved)

    def with_markers(self, markers: dict[str, Marker]) -> "Model":
        return Model(self.joints, self.inertia, markers, self.scales, dict(self.info))

    def with_joint(self, joint: Joint) -> "Model":
        joints = tuple(joint if j.name == joint.name else j for j in self.joints)
        return Model(joints, self.inertia, self.markers, self.scales, dict(self.info))

    def to_json(self, path: str | Path) -> None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        write_text_atomic(path, json.dumps(asdict(self), indent=1))

    @classmethod
    def from_json(cls, path: str | Path) -> "Model":
        d = json.loads(Path(path).read_text())
        joints = tuple(
            Joint(j["name"], j["parent"], j["child"], tuple(j["location"]),
                  tuple(Coordinate(c["name"], tuple(c["axis"]), c["lower"], c["upper"], c["neutral"])
                        for c in j["coordinates"]))
            for j in d["joints"]
        )
        inertia = {b: BodyInertia(v["mass"], tuple(v["com"]), tuple(tuple(r) for r in v["inertia"]))
                   for b, v in d["inertia"].items()}
        markers = {m: Marker(**{**v, "position": tuple(v["position"])}) for m, v in d["markers"].items()}
        return cls(joints, inertia, markers, d["scales"], d.get("info", {}))


def load_skeleton(path: str | Path = SKELETON_FILE) -> dict:
    """The skeleton definition file, checked for the fields the model builder relies on."""
    path = Path(path)
    data = yaml.safe_load(path.read_text())
    for key in ("joints", "segments", "reference_inertia", "forearm_ulna_fraction", "provenance"):
        if key not in data:
            raise ValueError(f"{path}: missing top-level key {key!r}")
    for j in data["joints"]:
        if j["parent"] not in BODIES or j["child"] not in BODIES:
            raise ValueError(f"{path}: joint {j['name']!r} links unknown bodies {j['parent']!r}->{j['child']!r}")
    return data


def unit(v) -> tuple[float, float, float]:
    v = np.asarray(v, dtype=float)
    n = np.linalg.norm(v)
    if n == 0:
        raise ValueError("a joint axis has zero length")
    return tuple((v / n).tolist())


def joints_from_skeleton(skeleton: dict, scales: dict[str, float]) -> tuple[Joint, ...]:
    """Joints with their locations scaled by the parent body's factor and unit axes."""
    joints = []
    for j in skeleton["joints"]:
        coords = tuple(
            Coordinate(c["name"], unit(c["axis"]), float(np.deg2rad(c["range_deg"][0])),
                       float(np.deg2rad(c["range_deg"][1])), float(np.deg2rad(c.get("neutral_deg", 0.0))))
            for c in j["coordinates"]
        )
        loc = tuple((np.asarray(j["location"], float) * scales[j["parent"]]).tolist())
        joints.append(Joint(j["name"], j["parent"], j["child"], loc, coords))
    return tuple(joints)
