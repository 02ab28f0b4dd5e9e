"""Masses and inertias of the device's links from the documented breakdown (resources/exo/mass_breakdown.csv).

Each row is one component on one link: a motor or spring from its maker or its stated size, or a part whose
mass is its material's density times the volume of its stated shape (the README next to the table gives the
sources and the assumptions). A link's inertia sums its components, each a uniform solid of its shape placed
on the device's geometry at the reference assembly (`placement` names an anchor of the builder: `segment` spans
the link's main segment, `joint` is the link's own pivot, `box` its origin, or a named point such as
`motor:elbow_flexion`), moved to the link's centre of mass by the parallel-axis theorem:
- bar and tube: along their segment (bar: axial moment m(w² + t²)/12, transverse m(L² + (w² + t²)/2)/12);
- box, catalogue: axis-aligned box of its three sizes; disc, annulus, coil, shell: about the axis of the link's
  own joint (shell: the link's segment direction), thick ring or thin shell formulas.
A part spanning a segment (bar, tube or shell placed on `segment` or `ground_segment`; not a brace's cuff) follows the device's dimensions: its mass is the
table's scaled by the segment's length on this device over the table's length (size_3_m: density × cross-section ×
length), so a customised device's links weigh what their customised lengths make them; everything else (motors,
springs, braces, hardware, the balance row) keeps the table's mass. On the default subject's initial dimensions
the lengths are the table's, and the device weighs the study's 3.5 kg.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from exomuscle.core.resources import resource
from exomuscle.model.definition import BodyInertia

BREAKDOWN_FILE = resource("exo", "mass_breakdown.csv")
STUDY_DEVICE_MASS_KG = 3.5      # per side, the study (chapter 5.1)
STUDY_MOTOR_SHARE = 0.22        # motors' share of it, the study
SHAPES = ("bar", "box", "tube", "annulus", "shell", "disc", "coil", "catalogue")
FOUR_BAR_ONLY_LINKS = ("fe_crank", "fe_coupler")
LENGTH_SHAPES = ("bar", "tube", "shell")  # shapes whose size_3_m is their length along a segment
FOUR_BAR_ONLY_PLACEMENTS = ("motor:shoulder_flexion_rear", "ground_segment")


def shape_volume(shape: str, s1: float, s2: float, s3: float) -> float:
    """Volume (m³) of a shape from its three sizes (see the README for what each size is)."""
    if shape in ("bar", "box"):
        return s1 * s2 * s3
    if shape == "tube":
        return np.pi / 4 * (s1**2 - (s1 - 2 * s2) ** 2) * s3
    if shape == "annulus":
        return np.pi / 4 * (s1**2 - s2**2) * s3
    if shape == "shell":
        return 2 * np.pi * s1 * s2 * s3
    if shape == "disc":
        return np.pi / 4 * s1**2 * s2
    if shape == "coil":  # wire diameter, mean coil diameter, turns
        return np.pi / 4 * s1**2 * np.pi * s2 * s3
    if shape == "catalogue":
        return np.nan
    raise ValueError(f"unknown shape {shape!r}; shapes are {SHAPES}")


def load_breakdown(path: str | Path = BREAKDOWN_FILE) -> pd.DataFrame:
    """The breakdown, checked: every derived mass is density × volume of its shape (to the table's 0.1 g)."""
    table = pd.read_csv(path)
    for column in ("component", "link", "category", "shape", "size_1_m", "size_2_m", "size_3_m", "mass_kg", "placement"):
        if column not in table:
            raise ValueError(f"{path}: missing column {column!r}")
    if (table["mass_kg"] <= 0).any():
        raise ValueError(f"{path}: every component needs a positive mass")
    for row in table.itertuples():
        if row.shape == "catalogue":
            continue
        derived = float(row.density_kg_m3) * shape_volume(row.shape, row.size_1_m, row.size_2_m, row.size_3_m)
        if abs(derived - row.mass_kg) > 6e-5:
            raise ValueError(f"{path}: {row.component}: mass {row.mass_kg} kg is not density x volume ({derived:.5f})")
    return table


def _box(m, a, b, c):
    return m / 12 * np.diag([b**2 + c**2, a**2 + c**2, a**2 + b**2])


def _about_axis(axial: float, transverse: float, axis: np.ndarray) -> np.ndarray:
    u = axis / np.linalg.norm(axis)
    return transverse * np.eye(3) + (axial - transverse) * np.outer(u, u)


def component_inertia(row, start: np.ndarray, end: np.ndarray | None, axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(COM, inertia about it) of one component, thorax-frame directions; `end` for segment placements."""
    m, s1, s2, s3 = row.mass_kg, row.size_1_m, row.size_2_m, row.size_3_m
    if end is not None:
        direction, length = end - start, np.linalg.norm(end - start)
        com = (start + end) / 2
        if row.shape == "tube":
            r2 = (s1 / 2) ** 2 + (s1 / 2 - s2) ** 2
            return com, _about_axis(m * r2 / 2, m * (3 * r2 + length**2) / 12, direction)
        if row.shape == "shell":
            return com, _about_axis(m * s1**2, m * (6 * s1**2 + length**2) / 12, direction)
        return com, _about_axis(m * (s1**2 + s2**2) / 12, m * (length**2 + (s1**2 + s2**2) / 2) / 12, direction)
    if row.shape in ("box", "catalogue"):
        return start, _box(m, s1, s2, s3)
    if row.shape in ("annulus", "disc"):
        r2 = (s1 / 2) ** 2 + (s2 / 2 if row.shape == "annulus" else 0.0) ** 2
        width = s3 if row.shape == "annulus" else s2
        return start, _about_axis(m * r2 / 2, m * (3 * r2 + width**2) / 12, axis)
    if row.shape == "coil":
        r2 = (s2 / 2) ** 2
        return start, _about_axis(m * r2, m * r2 / 2, axis)
    if row.shape == "shell":
        return start, _about_axis(m * s1**2, m * (6 * s1**2 + s3**2) / 12, axis)
    if row.shape == "bar":  # a bar without a segment: along the axis
        return start, _about_axis(m * (s1**2 + s2**2) / 12, m * (s3**2 + (s1**2 + s2**2) / 2) / 12, axis)
    raise ValueError(f"{row.component}: shape {row.shape!r} needs a segment placement")


def link_inertias(table: pd.DataFrame, anchors: dict, origins: dict, joints, flexion_drive: str) -> dict[str, BodyInertia]:
    """BodyInertia of every link (link frame: origin at the link's origin, thorax directions at reference)."""
    axis_of = {j.child: np.asarray(j.axis) for j in joints}
    pivot_of = {j.child: origins[j.parent] + np.asarray(j.axis_point) for j in joints}
    everywhere = {k: v for named in anchors.values() for k, v in named.items()}
    parts: dict[str, list] = {}
    for row in table.itertuples():
        link = row.link
        if link not in origins:
            if flexion_drive != "four_bar" and link in FOUR_BAR_ONLY_LINKS:
                continue
            raise ValueError(f"mass breakdown: {row.component} is on unknown link {link!r}")
        if flexion_drive != "four_bar" and row.placement in FOUR_BAR_ONLY_PLACEMENTS:
            continue
        own = anchors.get(link, {})
        if row.placement == "joint":
            value = pivot_of[link]
        elif row.placement == "box" and "box" not in own:
            value = origins[link]
        else:
            value = own.get(row.placement, everywhere.get(row.placement))
            if value is None:
                raise ValueError(f"mass breakdown: {row.component}: no anchor {row.placement!r} on {link}")
        start, end = (np.asarray(value[0]), np.asarray(value[1])) if isinstance(value, tuple) else (np.asarray(value), None)
        axis = axis_of.get(link, np.array([0.0, 1.0, 0.0]))
        if row.shape == "shell" and "segment" in own and end is None:
            seg = own["segment"]
            axis = np.asarray(seg[1]) - np.asarray(seg[0])
        if end is not None and row.shape in LENGTH_SHAPES and row.placement.endswith("segment"):
            row = row._replace(mass_kg=row.mass_kg * float(np.linalg.norm(end - start)) / row.size_3_m)
        parts.setdefault(link, []).append((row.mass_kg, *component_inertia(row, start, end, axis)))
    out = {}
    for link, items in parts.items():
        mass = sum(m for m, _, _ in items)
        com = sum(m * c for m, c, _ in items) / mass
        inertia = np.zeros((3, 3))
        for m, c, I in items:
            r = c - com
            inertia += I + m * (np.dot(r, r) * np.eye(3) - np.outer(r, r))
        local = com - origins[link]
        out[link] = BodyInertia(float(mass), tuple(map(float, local)), tuple(tuple(map(float, r)) for r in inertia))
    return out


def summary(table: pd.DataFrame) -> dict:
    """Total mass and each category's share (what the tests check against the study's figures)."""
    total = float(table["mass_kg"].sum())
    by_category = table.groupby("category")["mass_kg"].sum()
    return {"total_kg": total, "categories_kg": {k: float(v) for k, v in by_category.items()},
            "motor_share": float(by_category.get("motor", 0.0) / total)}
