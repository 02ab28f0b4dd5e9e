"""The MoBL-derived muscles as data: names, the coordinates they are validated about, path points and
parameters read from resources/shoulder, and the fitted wrap corrections.

Kept free of CasADi and OpenSim so that both the reference generator (OpenSim process) and the geometry
(CasADi process) can read it.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from exomuscle.core.resources import resource
from exomuscle.model.definition import Model
from exomuscle.model.scaling import GROUPS, Subject, build_model

GLENOHUMERAL = ("DELT1", "DELT2", "DELT3", "SUPSP", "INFSP", "SUBSC", "TMIN", "TMAJ", "PECM1", "PECM2", "PECM3",
                "LAT1", "LAT2", "LAT3", "CORB")
FOREARM_ROTATORS = ("PT", "PQ", "SUP")
MUSCLES = GLENOHUMERAL + FOREARM_ROTATORS
SHOULDER_COORDINATES = ("shoulder_flexion", "shoulder_abduction", "shoulder_rotation")
FOREARM_COORDINATES = ("elbow_flexion", "pro_sup")
MOMENT_COORDINATES = SHOULDER_COORDINATES + FOREARM_COORDINATES
GIRDLE_COORDINATES = ("sc_protraction", "sc_elevation", "ac_protraction", "ac_upward_rotation", "ac_tilt")
PATH_BODIES = ("thorax", "clavicle", "scapula", "humerus", "ulna", "radius")
ELBOW_CROSSING = ("PT",)  # PQ and SUP run from ulna to radius: they cross pro_sup only
RESOURCE_DIR = "shoulder"


def reference_model() -> Model:
    """The project's skeleton at the reference's own dimensions (every scale 1): the model MoBL is matched to
    and the validation runs on (the body mass and height only set inertia, which is left out)."""
    return build_model(Subject("male", 75.0, 1.75), {g: 1.0 for g in GROUPS}, {"markers": {}}, with_inertia=False)


def validated_coordinates(muscle: str) -> tuple[str, ...]:
    """The coordinates whose moment arms are validated for a muscle: the shoulder's three for the
    glenohumeral muscles, the forearm coordinates it crosses for a rotator."""
    if muscle in GLENOHUMERAL:
        return SHOULDER_COORDINATES
    return FOREARM_COORDINATES if muscle in ELBOW_CROSSING else ("pro_sup",)


@dataclass(frozen=True)
class ViaPoint:
    body: str
    local: tuple[float, float, float]  # unscaled bone frame, m
    label: str                          # MoBL's path point name


@dataclass(frozen=True)
class Correction:
    """Excess of the reference's wrapped path over the straight via-point path, as a polynomial of the
    coordinates (radians, about `centre`): sum_k coefficient_k * prod_i (q_i - centre_i)^exponents_k[i]."""

    coordinates: tuple[str, ...]
    centre: tuple[float, ...]
    exponents: tuple[tuple[int, ...], ...]
    coefficients: tuple[float, ...]
    scale_body: str  # the correction scales with this bone's factor


@dataclass(frozen=True)
class MuscleParameters:
    name: str
    peak_force: float            # N
    optimal_fiber_length: float  # m
    tendon_slack_length: float   # m
    pennation: float             # rad


def _read(name: str, directory: str | None = None) -> pd.DataFrame:
    path = resource(RESOURCE_DIR, name) if directory is None else Path(directory) / name
    try:
        return pd.read_csv(path)
    except FileNotFoundError:
        raise FileNotFoundError(f"shoulder muscle resource {path} is missing") from None


def via_points(directory: str | None = None) -> dict[str, tuple[ViaPoint, ...]]:
    table = _read("via_points.csv", directory)
    out = {}
    for muscle in MUSCLES:
        rows = table[table["muscle"] == muscle].sort_values("order")
        if rows.empty:
            raise ValueError(f"via_points.csv has no points for {muscle}")
        bad = set(rows["body"]) - set(PATH_BODIES)
        if bad:
            raise ValueError(f"via_points.csv: {muscle} names unknown bodies {sorted(bad)}")
        out[muscle] = tuple(ViaPoint(r.body, (float(r.x), float(r.y), float(r.z)), r.point) for r in rows.itertuples())
    return out


def load_parameters(directory: str | None = None) -> dict[str, MuscleParameters]:
    table = _read("parameters.csv", directory).set_index("muscle")
    missing = set(MUSCLES) - set(table.index)
    if missing:
        raise ValueError(f"parameters.csv: no rows for {sorted(missing)}")
    return {m: MuscleParameters(m, float(table.loc[m, "max_isometric_force_N"]),
                                float(table.loc[m, "optimal_fiber_length_m"]),
                                float(table.loc[m, "tendon_slack_length_m"]),
                                float(np.deg2rad(table.loc[m, "pennation_at_optimal_deg"]))) for m in MUSCLES}


def _split(cell, cast=float) -> tuple:
    return tuple(cast(v) for v in str(cell).split(";")) if isinstance(cell, str) and cell else ()


def corrections_from_table(table: pd.DataFrame) -> dict[str, Correction]:
    out = {}
    for muscle, rows in table.groupby("muscle", sort=False):
        first = rows.iloc[0]
        out[muscle] = Correction(_split(first["coordinates"], str), _split(first["centre_rad"]),
                                 tuple(_split(e, int) for e in rows["exponents"]),
                                 tuple(float(c) for c in rows["coefficient_m"]), str(first["scale_body"]))
    return out


def load_corrections(directory: str | None = None) -> dict[str, Correction]:
    """The committed wrap corrections (muscles without one follow their via points alone)."""
    return corrections_from_table(_read("corrections.csv", directory))


# OpenSim's MoBL paths break in two ways at some poses: a wrap flips to the far side of its surface (the path
# jumps to a branch several centimetres longer than its straight line), or a central difference straddles
# such a jump (a moment arm far beyond anatomy). Both bounds sit well above every regular value of these muscles.
MAX_WRAP_EXCESS_M = 0.03
MAX_PLAUSIBLE_ARM_M = 0.10


def broken_reference(reference: pd.DataFrame, muscle: str) -> np.ndarray:
    """Rows of a muscle's reference where OpenSim's path is not usable: no length, a flipped wrap, or a
    moment arm across a jump of the path."""
    arms = reference[[f"moment_arm_{c}_m" for c in validated_coordinates(muscle)]].to_numpy()
    length = reference["length_m"].to_numpy()
    excess = length - reference["straight_length_m"].to_numpy()
    return (~np.isfinite(length) | ~np.isfinite(arms).all(axis=1) | (excess > MAX_WRAP_EXCESS_M)
            | (np.abs(arms) > MAX_PLAUSIBLE_ARM_M).any(axis=1))
