"""Joint angles (.mot) and muscle forces (.sto) named as the exported .osim names them, for the OpenSim GUI.

Both go through `exomuscle.core.io.write_mot` / `write_sto` (OpenSim's storage layout: name, version=1, nRows,
nColumns, inDegrees, endheader, then tab-separated `time` and the columns); this module only fixes the column
names and units:
- a motion has `time` and every coordinate of the model by its name, in degrees (`inDegrees=yes`): the GUI's
  File > Load Motion maps the columns to the coordinates by name and converts them to radians;
- muscle forces are named as OpenSim's ForceReporter names a muscle's force (its record label, the muscle's
  name; the OCP's controls.sto names them so too), or, with `labels="outputs"`, by the path of the muscle's
  `tendon_force` output (`/forceset/BIClong|tendon_force`), as `MocoStudy.analyze` and TableReporter label them.
"""
from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from exomuscle.core.io import write_mot, write_sto
from exomuscle.model.definition import Model
from exomuscle.muscles.definition import MUSCLES

FORCE_LABELS = ("reporter", "outputs")


def _matrix(values, names: list[str], what: str, n_rows: int) -> np.ndarray:
    """(n_rows, len(names)) from an array in `names` order or a mapping name -> column."""
    if isinstance(values, Mapping):
        missing = [n for n in names if n not in values]
        extra = [k for k in values if k not in names]
        if missing or extra:
            raise ValueError(f"{what}: missing columns {missing}, unknown columns {extra}; expected {names}")
        values = np.column_stack([np.asarray(values[n], float) for n in names])
    values = np.asarray(values, float)
    if values.shape != (n_rows, len(names)):
        raise ValueError(f"{what}: shape {values.shape}, expected ({n_rows}, {len(names)}) for columns {names}")
    return values


def write_motion(path: str | Path, time, q, model: Model, name: str = "exomuscle_motion") -> Path:
    """q in rad ((N, n_q) in the model's coordinate order, or a mapping coordinate -> (N,)) as a .mot in degrees."""
    time = np.asarray(time, float)
    names = model.coordinate_names
    q = _matrix(q, names, f"{path}: joint angles", time.size)
    write_mot(path, time, {n: np.rad2deg(q[:, k]) for k, n in enumerate(names)}, in_degrees=True, name=name)
    return Path(path)


def force_labels(muscles=MUSCLES, labels: str = "reporter") -> list[str]:
    if labels not in FORCE_LABELS:
        raise ValueError(f"force labels {labels!r} is not one of {FORCE_LABELS}")
    return list(muscles) if labels == "reporter" else [f"/forceset/{m}|tendon_force" for m in muscles]


def write_muscle_forces(path: str | Path, time, forces, muscles=MUSCLES, labels: str = "reporter",
                        name: str = "exomuscle_muscle_forces") -> Path:
    """Muscle forces in N ((N, len(muscles)) in `muscles` order, or a mapping muscle -> (N,)) as a .sto."""
    time = np.asarray(time, float)
    muscles = list(muscles)
    unknown = [m for m in muscles if m not in MUSCLES]
    if unknown:
        raise ValueError(f"{path}: unknown muscles {unknown}; the model's are {list(MUSCLES)}")
    forces = _matrix(forces, muscles, f"{path}: muscle forces", time.size)
    write_sto(path, time, dict(zip(force_labels(muscles, labels), forces.T)), in_degrees=False, name=name)
    return Path(path)
