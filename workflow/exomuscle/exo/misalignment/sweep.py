"""The study's misalignment hypothesis, tested (beyond chapter 5.4): the same customised device with one group of
its motorised axes (the elbow's, or the shoulder module's) moved off the anatomical axes it assists, a sweep of
offsets each solved like the validation (exo.validation), and what the muscles do as the offset grows.

- A sweep point is (axis group, translation in mm, rotation in degrees), applied to every role of the group
  (exo.device.dimensions.ALIGNED_ROLES) along the group's configured translation direction and rotation axis, on top of
  exo.alignment. Zero offset is the validation's own device: its solves are the sweep's first point.
- "lines" sweeps the translation at zero rotation and the rotation at zero translation; "grid" every pair.
- Each point can be solved with rigid braces and with compliant ones (exo.device.compliant; `braces` in the table).
- misalignment.csv: one row per (brace model, axis group, offset, task, cost) with C (Eq. 5.7), Σ rRMS_FM, the antagonist
  share, the forearm motors' spurious torques and the braces' RMS force (brace_force_rms_n: the root sum of
  squares of each brace's RMS force, which are beside it); misalignment_vs_thesis.csv: along each
  line, the offset at which C reaches the study's value (linear interpolation between swept points), if it does.
"""
from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from exomuscle.core.io import write_table_csv
from exomuscle.exo.device.architecture import study_device
from exomuscle.exo.device.compliant import BUSHING, RIGID
from exomuscle.exo.device.definition import Device
from exomuscle.exo.device.dimensions import ALIGNED_ROLES, Alignment, AxisOffset, initial_dimensions
from exomuscle.model.definition import Model

ZERO = "aligned"
LINES, GRID = "lines", "grid"


def _label(x: float) -> str:
    """10 -> '10', 2.5 -> '2p5': a number in a path."""
    return f"{x:g}".replace(".", "p").replace("-", "m")


@dataclass(frozen=True)
class SweepPoint:
    axis: str            # the axis group (exo.misalignment.axes key), ZERO for the aligned device
    translation_mm: float
    rotation_deg: float

    @property
    def name(self) -> str:
        """The offset's folder name: `aligned`, or t<mm>_r<deg> (t10_r0, t0_r2p5)."""
        if self.axis == ZERO:
            return ZERO
        return f"t{_label(self.translation_mm)}_r{_label(self.rotation_deg)}"

    @property
    def line(self) -> str:
        """Which line of the sweep the point lies on: translation, rotation, both (grid) or aligned."""
        if self.axis == ZERO:
            return ZERO
        if self.rotation_deg == 0:
            return "translation"
        return "rotation" if self.translation_mm == 0 else "both"


def sweep_points(cfg: dict) -> list[SweepPoint]:
    """The aligned point, then per axis group its offsets (exo.misalignment: groups, axes, translation_mm,
    rotation_deg, grid); zero offsets fold into the aligned point, so each device is solved once."""
    if cfg["grid"] not in (LINES, GRID):
        raise ValueError(f"exo.misalignment.grid: {cfg['grid']!r} is not {LINES!r} or {GRID!r}")
    t_values, r_values = [float(x) for x in cfg["translation_mm"]], [float(x) for x in cfg["rotation_deg"]]
    if cfg["grid"] == LINES:
        pairs = [(t, 0.0) for t in t_values] + [(0.0, r) for r in r_values]
    else:
        pairs = [(t, r) for t in t_values for r in r_values]
    unknown = [g for g in cfg["groups"] if g not in cfg["axes"]]
    if unknown:
        raise ValueError(f"exo.misalignment.groups: {', '.join(unknown)} not defined in exo.misalignment.axes "
                         f"({', '.join(cfg['axes'])})")
    points = [SweepPoint(ZERO, 0.0, 0.0)]
    for axis in cfg["groups"]:
        for t, r in dict.fromkeys(pairs):
            if t != 0 or r != 0:
                points.append(SweepPoint(axis, t, r))
    return points


def axis_offset(point: SweepPoint, axis_cfg: dict) -> AxisOffset:
    """The point's offset along the group's translation_direction and about its rotation_axis (thorax frame at the
    reference assembly, normalised here)."""
    d, k = (np.asarray(axis_cfg[key], float) for key in ("translation_direction", "rotation_axis"))
    for key, v in (("translation_direction", d), ("rotation_axis", k)):
        if v.shape != (3,) or not np.linalg.norm(v) > 0:
            raise ValueError(f"exo.misalignment.axes: {key} must be a non-zero 3-vector, got {v.tolist()}")
    return AxisOffset(tuple(1e-3 * point.translation_mm * d / np.linalg.norm(d)),
                      tuple(np.deg2rad(point.rotation_deg) * k / np.linalg.norm(k)))


def swept_alignment(base: Alignment, point: SweepPoint, axes_cfg: dict) -> Alignment:
    """`base` (exo.alignment) with the point's offset added to each role of its group."""
    if point.axis == ZERO:
        return base
    if point.axis not in axes_cfg:
        raise KeyError(f"exo.misalignment.axes has no group {point.axis!r} (groups: {', '.join(axes_cfg)})")
    group = axes_cfg[point.axis]
    unknown = set(group["roles"]) - set(ALIGNED_ROLES)
    if unknown:
        raise ValueError(f"exo.misalignment.axes.{point.axis}.roles: {sorted(unknown)} are not motorised axes "
                         f"({', '.join(ALIGNED_ROLES)})")
    off = axis_offset(point, group)
    out = base
    for role in group["roles"]:
        old = base.of(role)
        out = out.with_offset(role, AxisOffset(tuple(np.add(old.translation, off.translation)),
                                               tuple(np.add(old.rotation, off.rotation))))
    return out


def misaligned_device(device: Device, model: Model, point: SweepPoint, axes_cfg: dict) -> Device:
    """The customised device rebuilt with the point's alignment: its dimensions, drive and mass breakdown kept."""
    info = device.info
    base = Alignment({r: AxisOffset(tuple(o["translation"]), tuple(o["rotation"]))
                      for r, o in info.get("alignment", {}).items()})
    dims = initial_dimensions(model, info["dimensions"])
    return study_device(model, dims, swept_alignment(base, point, axes_cfg), info["flexion_drive"])


def _number(label: str) -> float:
    return float(label.replace("m", "-").replace("p", "."))


def point_named(axis: str, name: str) -> SweepPoint:
    """The sweep point of a folder's {axis}/{offset} (SweepPoint.name read back)."""
    if axis == ZERO or name == ZERO:
        return SweepPoint(ZERO, 0.0, 0.0)
    match = re.fullmatch(r"t([0-9pm]+)_r([0-9pm]+)", name)
    if not match:
        raise ValueError(f"exo.misalignment: {name!r} is not an offset name (t<mm>_r<deg>, e.g. t10_r0, t0_r2p5)")
    return SweepPoint(axis, _number(match[1]), _number(match[2]))


def write_misaligned_device(device_json: str, tasks: dict, point: SweepPoint, axis_cfg: dict, out_device: str,
                            out_assembly: str) -> pd.DataFrame:
    """The misaligned device (device.json) and its check along every task (tasks: name -> (model, TaskData)):
    Newton's closure, h_v's rank and condition, the device joints out of range (assembly.csv). An offset the
    passive joints cannot take up is recorded, not refused: its solves say what the OCP makes of it."""
    from exomuscle.exo.device.assembly import check_assembly
    from exomuscle.exo.device.loop import Loop
    from exomuscle.exo.device.symbolic import SymbolicDevice
    from exomuscle.model.symbolic import SymbolicModel

    model = next(iter(tasks.values()))[0]
    device = misaligned_device(Device.from_json(device_json), model, point, {point.axis: axis_cfg})
    device.to_json(out_device)
    loop = Loop(SymbolicDevice(device, SymbolicModel(model)))
    rows = []
    for task, (_, data) in tasks.items():
        f = check_assembly(loop, data.q, keep_going=True).frames
        rows.append({"axis": point.axis, "offset": point.name, "offset_mm": point.translation_mm,
                     "offset_deg": point.rotation_deg, "task": task, "frames": len(f),
                     "max_residual": float(f["residual"].max()), "min_rank": int(f["rank"].min()),
                     "condition_max": float(f["condition"].max()),
                     "frames_out_of_range": int((~f["in_range"]).sum()),
                     "joints_out_of_range": " ".join(sorted({j for s in f["joints_out_of_range"] for j in s.split()}))})
    table = pd.DataFrame(rows)
    write_table_csv(out_assembly, table)
    return table


def misalignment_row(point: SweepPoint, task: str, cost: str, solve: str, reference: str, braces: str = RIGID) -> dict:
    """One (offset, task, cost, brace model): the validation's figures of its solve with the device against the
    functional-task solve without it (exo.validation.table.device_effect), under the names of the issue's table; with
    compliant braces, also their RMS deflection (mm, degrees) per brace."""
    from exomuscle.exo.validation.table import device_effect

    effect = device_effect(solve, reference)
    forces = [effect[k] for k in effect if k.endswith("_force_rms_n")]  # one per brace
    deflection = {}
    if braces == BUSHING:
        stats = json.loads((Path(solve) / "stats.json").read_text())
        for key, unit in (("brace_deflection_rms_mm", "mm"), ("brace_rotation_rms_deg", "deg")):
            for brace, value in stats[key].items():
                deflection[f"{brace}_deflection_rms_{unit}"] = value
    return {"braces": braces, "axis": point.axis, "line": point.line, "offset": point.name,
            "offset_mm": point.translation_mm, "offset_deg": point.rotation_deg, "task": task, "cost": cost,
            "sum_rrms_fm_pct": effect["sum_rrms_fm_with_pct"], "cocontraction": effect["antagonist_share_with_pct"],
            "cocontraction_without": effect["antagonist_share_without_pct"],
            "brace_force_rms_n": float(np.sqrt(np.sum(np.square(forces)))), **effect, **deflection}


def misalignment_table(cases: list[dict], out_csv: str) -> pd.DataFrame:
    """cases: {point, task, cost, solve, reference, braces (default rigid)}; one row each, in the given order."""
    df = pd.DataFrame([misalignment_row(c["point"], c["task"], c["cost"], c["solve"], c["reference"],
                                        c.get("braces", RIGID)) for c in cases])
    write_table_csv(out_csv, df)
    return df


def offset_reaching(offsets, values, target: float) -> float:
    """The smallest offset at which `values` (one per offset, ascending offsets) reach `target`, linearly
    interpolated between the swept points on either side; NaN if no two neighbouring points bracket it (an exact
    hit counts)."""
    x, y = np.asarray(offsets, float), np.asarray(values, float) - target
    for i in range(len(x)):
        if y[i] == 0:
            return float(x[i])
        if i and np.sign(y[i]) != np.sign(y[i - 1]):
            return float(x[i - 1] + (x[i] - x[i - 1]) * y[i - 1] / (y[i - 1] - y[i]))
    return float("nan")


def against_thesis(table: pd.DataFrame, thesis: pd.DataFrame, out_csv: str) -> pd.DataFrame:
    """Along each line (translation at zero rotation, rotation at zero translation) of each brace model, axis group,
    task and cost: C aligned, at the largest offset, the study's C and the offset that reaches it (NaN: not within
    the sweep). Failed solves are left out of the interpolation and counted."""
    thesis = thesis.set_index(["task", "cost"])
    if "braces" not in table:
        table = table.assign(braces=RIGID)
    aligned = table[table["axis"] == ZERO].set_index(["braces", "task", "cost"])
    rows = []
    for (braces, axis, task, cost), g in table[table["axis"] != ZERO].groupby(["braces", "axis", "task", "cost"],
                                                                               sort=False):
        for line, column, unit in (("translation", "offset_mm", "mm"), ("rotation", "offset_deg", "deg")):
            on = g[g["line"] == line]
            if on.empty or (braces, task, cost) not in aligned.index:
                continue
            a = aligned.loc[(braces, task, cost)]
            pts = pd.concat([pd.DataFrame({column: [0.0], "c_pct": [a["c_pct"]], "success": [a["success"]]}),
                             on[[column, "c_pct", "success"]]]).sort_values(column)
            ok = pts[pts["success"].astype(bool)]
            study_c = thesis.loc[(task, cost), "c_pct"] if (task, cost) in thesis.index else float("nan")
            rows.append({"braces": braces, "axis": axis, "line": line, "unit": unit, "task": task, "cost": cost,
                         "c_aligned_pct": float(a["c_pct"]), "largest_offset": float(pts[column].max()),
                         "c_at_largest_pct": float(pts["c_pct"].iloc[-1]), "thesis_c_pct": study_c,
                         "offset_reaching_thesis_c": offset_reaching(ok[column], ok["c_pct"], study_c)
                         if np.isfinite(study_c) else float("nan"),
                         "failed_solves": int((~pts["success"].astype(bool)).sum())})
    df = pd.DataFrame(rows)
    write_table_csv(out_csv, df)
    return df
