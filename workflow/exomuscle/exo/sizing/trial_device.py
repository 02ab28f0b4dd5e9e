"""The customised device as one sizing trial mounts it: its motors (catalogue models), its springs, and the link
masses that follow (each motor's mass from the catalogue, an absent motor or spring taken out of the breakdown).

The geometry is the customised device's (its dimensions and alignment are in device.json's `info`), rebuilt with
architecture.study_device so the link inertias are recomputed from the trial's breakdown rather than edited.
A catalogue motor keeps the breakdown's box (the XH540's size): only its mass changes.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

import numpy as np
import pandas as pd

from exomuscle.exo.device.architecture import study_device
from exomuscle.exo.device.definition import Device, Motor
from exomuscle.exo.device.dimensions import Alignment, AxisOffset, initial_dimensions
from exomuscle.exo.device.masses import load_breakdown
from exomuscle.exo.device.motors import MotorSpec
from exomuscle.model.definition import Model

# Which spring each spring row of the breakdown is, by its placement.
SPRING_PLACEMENTS = {"gas_spring": "flexion_gas_spring", "motor:shoulder_abduction": "shoulder_abduction_spring",
                     "motor:elbow_flexion": "elbow_spring"}


def trial_breakdown(table: pd.DataFrame, motors: Mapping[str, MotorSpec], springs) -> pd.DataFrame:
    """The breakdown with the trial's motors (slot -> spec: the motor row's mass is the catalogue's; an absent
    motor's rows, with its horn, removed) and springs (names; the others removed)."""
    keep, mass = [], table["mass_kg"].astype(float).copy()
    for i, row in table.iterrows():
        if row["category"] == "motor":
            slot = str(row["placement"]).removeprefix("motor:")
            if slot in motors:  # the motor itself takes the catalogue's mass, its horn stays as it is
                if row["shape"] == "catalogue":
                    mass[i] = motors[slot].mass
                keep.append(i)
        elif row["category"] == "spring":
            if row["placement"] not in SPRING_PLACEMENTS:
                raise ValueError(f"mass breakdown: spring row {row['component']!r} has placement "
                                 f"{row['placement']!r}, which names none of {sorted(SPRING_PLACEMENTS)}")
            if SPRING_PLACEMENTS[row["placement"]] in springs:
                keep.append(i)
        else:
            keep.append(i)
    out = table.assign(mass_kg=mass).loc[keep].reset_index(drop=True)
    return out


def alignment_of(device: Device) -> Alignment:
    """The alignment device.json records (radians)."""
    return Alignment({role: AxisOffset(tuple(map(float, o["translation"])), tuple(map(float, o["rotation"])))
                      for role, o in device.info.get("alignment", {}).items()})


def trial_device(base: Device, model: Model, motors: Mapping[str, str], catalogue: Mapping[str, MotorSpec],
                 springs: Mapping[str, tuple] | None = None) -> Device:
    """`base` (the customised device) with the motors {slot: model} and the springs {name: values} of a trial:
    (stiffness, rest_angle) for a torsion spring, (force,) for a gas spring; their values are the OCP's initial
    guess when the sizing frees them."""
    springs = dict(springs or {})
    if "dimensions" not in base.info:
        raise ValueError(f"device {base.name}: its info has no dimensions (not a study_device's device.json)")
    unknown = set(motors) - {m.name for m in base.motors}
    if unknown:
        raise KeyError(f"no motor slots {sorted(unknown)} on the device; slots: {[m.name for m in base.motors]}")
    names = {s.name for s in base.torsion_springs + base.tension_springs}
    if set(springs) - names:
        raise KeyError(f"no springs {sorted(set(springs) - names)} on the device; springs: {sorted(names)}")
    specs = {slot: catalogue[model_name] for slot, model_name in motors.items()}
    dims = initial_dimensions(model, base.info["dimensions"])
    rebuilt = study_device(model, dims, alignment_of(base), base.info.get("flexion_drive", "four_bar"),
                           breakdown=trial_breakdown(load_breakdown(), specs, set(springs)))
    for a, b in zip(rebuilt.joints, base.joints):
        if a.name != b.name or not np.allclose(a.origin, b.origin) or not np.allclose(a.axis_point, b.axis_point):
            raise ValueError(f"the trial's device differs from {base.name} at joint {b.name}: device.json was not "
                             "built from its recorded dimensions and alignment")
    torsion = tuple(replace(s, stiffness=float(springs[s.name][0]), rest_angle=float(springs[s.name][1]))
                    for s in rebuilt.torsion_springs if s.name in springs)
    tension = tuple(replace(s, force=float(springs[s.name][0])) for s in rebuilt.tension_springs if s.name in springs)
    mounted = tuple(Motor(m.name, m.joint, motors[m.name]) for m in rebuilt.motors if m.name in motors)
    return replace(rebuilt, motors=mounted, torsion_springs=torsion, tension_springs=tension)
