"""Marker-set definitions (resources/markersets/*.yaml): which marker sits on which segment, where."""
from __future__ import annotations

from pathlib import Path

import yaml

from exomuscle.model.definition import BODIES
from exomuscle.paths import resource


def markerset_path(name: str) -> Path:
    return resource("markersets", f"{name}.yaml")


def load_markerset(name_or_path: str | Path) -> dict:
    """A marker set by name (a file in resources/markersets) or path, checked for segment and position."""
    path = Path(name_or_path)
    if path.suffix not in (".yaml", ".yml"):
        path = markerset_path(str(name_or_path))
    if not path.exists():
        available = sorted(p.stem for p in resource("markersets").glob("*.yaml"))
        raise FileNotFoundError(f"marker set {name_or_path!r} not found ({path}); available: {available}")
    data = yaml.safe_load(path.read_text())
    markers = data.get("markers")
    if not isinstance(markers, dict) or not markers:
        raise ValueError(f"{path}: no 'markers' mapping")
    for name, m in markers.items():
        if m.get("segment") not in BODIES:
            raise ValueError(f"{path}: marker {name}: segment {m.get('segment')!r} is not one of {BODIES}")
        pos = m.get("position")
        if pos is not None and (len(pos) != 3 or not all(isinstance(x, (int, float)) for x in pos)):
            raise ValueError(f"{path}: marker {name}: position must be three numbers in metres, got {pos!r}")
    data.setdefault("name", path.stem)
    return data


def markers_on(markerset: dict, segment: str) -> list[str]:
    return [n for n, m in markerset["markers"].items() if m["segment"] == segment]


def required_markers(markerset: dict) -> list[str]:
    return [n for n, m in markerset["markers"].items() if m.get("required", True)]
