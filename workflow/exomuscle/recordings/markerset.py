"""Marker-set definitions (committed in resources/markersets/*.yaml, or a lab's own file named by path): which
marker sits on which segment, where."""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import yaml

from exomuscle.core.resources import resource
from exomuscle.model.definition import BODIES
from exomuscle.recordings.markers import MarkerData, MarkerFileError


MARKER_FIELDS = ("segment", "position", "required", "landmark", "weight")  # segment and position are required
TOP_LEVEL_KEYS = ("name", "markers", "virtual", "ignored")
SUFFIXES = (".yaml", ".yml")


def markerset_path(name: str) -> Path:
    return resource("markersets", f"{name}.yaml")


def committed_markersets() -> list[str]:
    """The stems of the marker sets committed in resources/markersets/."""
    return sorted(p.stem for p in resource("markersets").glob("*.yaml"))


def is_markerset_path(ref: str | Path) -> bool:
    """A marker-set reference is a file path when it ends in .yaml or .yml; otherwise it is a committed stem."""
    return str(ref).lower().endswith(SUFFIXES)


def markerset_file(ref: str | Path, data_root: str | Path | None = None) -> Path:
    """The file a marker-set reference names: a stem is resources/markersets/<stem>.yaml; a path ending in .yaml or
    .yml is taken as it is when absolute, else relative to `data_root` (when given; the working directory if not)."""
    if not is_markerset_path(ref):
        return markerset_path(str(ref))
    path = Path(ref)
    return path if path.is_absolute() or data_root is None else Path(data_root) / path


def load_markerset(ref: str | Path, data_root: str | Path | None = None) -> dict:
    """A marker set by stem (a file in resources/markersets) or by path (markerset_file), checked: every marker a
    mapping with a segment of the model and a position (three numbers, m), `required`/`landmark` true or false,
    `weight` a number >= 0, no other field; the top level only name, markers, virtual and ignored; the virtual
    markers declared and well formed. Committed and own files go through the same checks; every error names the
    file."""
    path = markerset_file(ref, data_root)
    if not is_markerset_path(ref) and not path.exists():
        raise FileNotFoundError(f"marker set {str(ref)!r} is not a committed one (resources/markersets has "
                                f"{', '.join(committed_markersets())}); name a file of your own by its path, ending "
                                f"in .yaml or .yml")
    if not path.is_file():
        raise FileNotFoundError(f"marker set {path} does not exist")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise ValueError(f"{path}: not valid YAML ({exc})") from exc
    if not isinstance(data, dict):
        raise ValueError(f"{path}: a marker set is a mapping with a 'markers' mapping")
    unknown = sorted(set(data) - set(TOP_LEVEL_KEYS))
    if unknown:
        raise ValueError(f"{path}: unknown key(s) {unknown} (allowed: {', '.join(TOP_LEVEL_KEYS)})")
    markers = data.get("markers")
    if not isinstance(markers, dict) or not markers:
        raise ValueError(f"{path}: no 'markers' mapping")
    for name, m in markers.items():
        _check_marker(path, name, m)
    data.setdefault("name", path.stem)
    try:
        virtual_markers(data)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from exc
    return data


def _check_marker(path: Path, name: str, m) -> None:
    if not isinstance(m, dict):
        raise ValueError(f"{path}: marker {name}: must be a mapping with {', '.join(MARKER_FIELDS)}, got {m!r}")
    unknown = sorted(set(m) - set(MARKER_FIELDS))
    if unknown:
        raise ValueError(f"{path}: marker {name}: unknown field(s) {unknown} (allowed: {', '.join(MARKER_FIELDS)})")
    for field in ("segment", "position"):
        if field not in m:
            raise ValueError(f"{path}: marker {name}: missing field {field!r} (required: segment, position)")
    if m["segment"] not in BODIES:
        raise ValueError(f"{path}: marker {name}: segment {m['segment']!r} is not one of {BODIES}")
    pos = m["position"]
    if not (isinstance(pos, list) and len(pos) == 3 and all(_is_number(x) for x in pos)):
        raise ValueError(f"{path}: marker {name}: position must be three numbers in metres, got {pos!r}")
    for flag in ("required", "landmark"):
        if flag in m and not isinstance(m[flag], bool):
            raise ValueError(f"{path}: marker {name}: {flag} must be true or false, got {m[flag]!r}")
    if "weight" in m and not (_is_number(m["weight"]) and m["weight"] >= 0):
        raise ValueError(f"{path}: marker {name}: weight must be a number >= 0, got {m['weight']!r}")


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def markers_on(markerset: dict, segment: str) -> list[str]:
    return [n for n, m in markerset["markers"].items() if m["segment"] == segment]


def required_markers(markerset: dict) -> list[str]:
    return [n for n, m in markerset["markers"].items() if m.get("required", True)]


def virtual_markers(markerset: dict) -> dict[str, dict]:
    """The optional `virtual:` section, checked: name -> {mean_of: [markers], offset_m: [x, y, z]}.

    A virtual marker is a point the recordings do not carry but the marker set can construct from markers they
    do carry: the mean of `mean_of`, plus an optional fixed `offset_m` in the recording's laboratory frame (m).
    The offset encodes "this segment does not rotate in the laboratory" (e.g. a thorax frame from a single
    sternum marker when the trunk is held still). Each virtual marker must also be declared under `markers:`
    (segment, position, landmark, required), so the model, calibration and IK treat it like any other.
    """
    section = markerset.get("virtual") or {}
    name = markerset.get("name", "?")
    if not isinstance(section, dict):
        raise ValueError(f"marker set {name}: 'virtual' must map marker names to their construction")
    out = {}
    for v, spec in section.items():
        if v not in markerset["markers"]:
            raise ValueError(f"marker set {name}: virtual marker {v} is not declared under 'markers'")
        sources = (spec or {}).get("mean_of")
        if not isinstance(sources, list) or not sources or not all(isinstance(s, str) for s in sources):
            raise ValueError(f"marker set {name}: virtual marker {v}: mean_of must be a non-empty list of names")
        if set(sources) & set(section):
            raise ValueError(f"marker set {name}: virtual marker {v} is built from other virtual markers {sources}")
        offset = spec.get("offset_m", [0.0, 0.0, 0.0])
        if len(offset) != 3 or not all(isinstance(x, (int, float)) for x in offset):
            raise ValueError(f"marker set {name}: virtual marker {v}: offset_m must be three numbers in metres")
        out[v] = {"mean_of": list(sources), "offset_m": [float(x) for x in offset]}
    return out


def add_virtual_markers(data: MarkerData, markerset: dict) -> MarkerData:
    """The recording with the marker set's virtual markers appended (NaN where a source marker is missing)."""
    virtual = virtual_markers(markerset)
    if not virtual:
        return data
    clash = sorted(set(virtual) & set(data.names))
    if clash:
        raise MarkerFileError(f"{data.source}: records {clash}, which marker set {markerset.get('name')} "
                              "declares virtual; rename one or the other")
    new = []
    for v, spec in virtual.items():
        absent = [s for s in spec["mean_of"] if s not in data.names]
        if absent:
            raise MarkerFileError(f"{data.source}: virtual marker {v} of marker set {markerset.get('name')} "
                                  f"needs {absent}, absent from the recording")
        xyz = np.stack([data.marker(s) for s in spec["mean_of"]], axis=1).mean(axis=1)  # NaN if any is NaN
        new.append(xyz + np.asarray(spec["offset_m"]))
    return replace(data, names=data.names + list(virtual), xyz=np.concatenate([data.xyz, np.stack(new, 1)], 1))
