"""The motor catalogue (resources/exo/motors.csv): the maker's stall torque and no-load speed at the rated voltage.

ROBOTIS publishes no continuous (rated) torque for the Dynamixel X series, only stall torque and no-load speed;
`nominal_torque_nm` is half the stall torque: the maximum-power point of the linear torque-speed line the two
figures define, where the winding dissipates a quarter of its stall loss (resources/exo/README.md says why this
stands in for a rated torque and what it does not claim). The torque-speed limit is that line,
|τ| ≤ τ_stall (1 − |ω| / ω_0), what the sizing's third success condition checks.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from exomuscle.core.resources import resource

CATALOGUE_FILE = resource("exo", "motors.csv")
COLUMNS = ("model", "stall_torque_nm", "no_load_speed_rpm", "voltage_v", "mass_kg", "gear_ratio",
           "nominal_torque_nm", "source")
NOMINAL_FRACTION_OF_STALL = 0.5


@dataclass(frozen=True)
class MotorSpec:
    model: str
    stall_torque: float   # N·m
    no_load_speed: float  # rad/s
    voltage: float        # V
    mass: float           # kg
    gear_ratio: float
    nominal_torque: float  # N·m (see the module docstring)

    def torque_limit(self, speed) -> np.ndarray:
        """The largest |torque| (N·m) at a joint speed (rad/s): the linear torque-speed line, zero beyond ω_0."""
        return self.stall_torque * np.clip(1.0 - np.abs(np.asarray(speed, float)) / self.no_load_speed, 0.0, 1.0)


def load_catalogue(path: str | Path = CATALOGUE_FILE) -> dict[str, MotorSpec]:
    table = pd.read_csv(path)
    missing = [c for c in COLUMNS if c not in table]
    if missing:
        raise ValueError(f"{path}: missing columns {missing}")
    if table["model"].duplicated().any():
        raise ValueError(f"{path}: duplicated models {sorted(table.loc[table['model'].duplicated(), 'model'])}")
    if table["source"].isna().any() or (table["source"].str.strip() == "").any():
        raise ValueError(f"{path}: every motor needs its source")
    return {r.model: MotorSpec(r.model, float(r.stall_torque_nm), float(r.no_load_speed_rpm) * 2 * np.pi / 60,
                               float(r.voltage_v), float(r.mass_kg), float(r.gear_ratio), float(r.nominal_torque_nm))
            for r in table.itertuples()}


def catalogue_model(name: str) -> str:
    """The catalogue's name of a model as the study prints it (XM430-W350-R3 -> XM430-W350: -R/-T is the
    interface, not the actuator)."""
    base = name.upper()
    for suffix in ("-R3", "-T3", "-R", "-T"):
        if base.endswith(suffix):
            return base[: -len(suffix)]
    return base
