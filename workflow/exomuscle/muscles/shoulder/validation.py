"""Validation of the MoBL-derived muscles against OpenSim on MoBL-ARMS (like the elbow muscles', study
chapter 3): musculotendon length and moment arms about the coordinates each muscle actuates, at the tasks'
own frames (none used in the fit) and along one-coordinate sweeps.

Geometry only: both models at the reference's dimensions (every scale 1), matched pose by pose (pose_map).
rRMSE is the elbow validation's, RMSE over the RMS of our model's values (muscles.validation). Moment arms
on both sides are -dL/dq about the project's coordinates: ours by algorithmic differentiation of our length,
the reference's by central differences of OpenSim's length (reference.py). Poses where OpenSim's own path
is broken (definition.broken_reference: no length, a wrap flipped to the far side of its surface, a
difference across such a jump; judged on the reference alone) are counted as `n_broken`, and the table gives
the statistics over all poses and without them.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from exomuscle.muscles.shoulder.definition import MUSCLES, broken_reference, validated_coordinates
from exomuscle.muscles.shoulder.geometry import ShoulderGeometry
from exomuscle.muscles.validation import relative_rmse_pct, rmse

LENGTH_GOAL_PCT = 3.0
MOMENT_ARM_GOAL_PCT = 15.0


def our_curves(geometry: ShoulderGeometry, poses: pd.DataFrame, reference: pd.DataFrame) -> pd.DataFrame:
    """Ours beside the reference at every pose: length and the moment arms about the validated coordinates."""
    model = geometry.sym.model
    q = poses[model.coordinate_names].to_numpy()
    L, d = geometry.evaluate(q)
    ref = reference.set_index(["pose", "muscle"])
    parts = []
    for i, muscle in enumerate(geometry.names):
        r = ref.xs(muscle, level="muscle").loc[poses["pose"]]
        part = poses[["pose", "set", "source", "frame"]].assign(
            muscle=muscle, length_m=L[:, i], reference_length_m=r["length_m"].to_numpy(),
            reference_broken=broken_reference(r, muscle))
        for c in validated_coordinates(muscle):
            part[f"moment_arm_{c}_m"] = d[:, i, model.coordinate_index(c)]
            part[f"reference_moment_arm_{c}_m"] = r[f"moment_arm_{c}_m"].to_numpy()
        parts.append(part)
    return pd.concat(parts, ignore_index=True)


def _stats(c: pd.DataFrame, muscle: str, prefix: str) -> dict:
    out = {f"{prefix}length_rmse_cm": 100 * rmse(c["length_m"].to_numpy(), c["reference_length_m"].to_numpy()),
           f"{prefix}length_rrmse_pct": relative_rmse_pct(c["length_m"].to_numpy(), c["reference_length_m"].to_numpy())}
    for coord in validated_coordinates(muscle):
        ours, ref = c[f"moment_arm_{coord}_m"].to_numpy(), c[f"reference_moment_arm_{coord}_m"].to_numpy()
        out[f"{prefix}moment_arm_{coord}_rmse_cm"] = 100 * rmse(ours, ref)
        out[f"{prefix}moment_arm_{coord}_rrmse_pct"] = relative_rmse_pct(ours, ref)
        out[f"{prefix}moment_arm_{coord}_rms_cm"] = 100 * float(np.sqrt(np.mean(ref**2)))
    return out


def validation_table(curves: pd.DataFrame, choices: dict[str, str], pose_set: str = "task") -> pd.DataFrame:
    """One row per muscle: RMSE and rRMSE of length and of each validated moment arm on `pose_set`, over the
    poses with a reference (all) and over those where the reference's path is not broken (`usable_`)."""
    rows = []
    for muscle in MUSCLES:
        c = curves[(curves["muscle"] == muscle) & (curves["set"] == pose_set)]
        columns = ["reference_length_m"] + [f"reference_moment_arm_{k}_m" for k in validated_coordinates(muscle)]
        finite = np.isfinite(c[columns].to_numpy()).all(axis=1)
        c = c[finite]
        broken = c["reference_broken"].to_numpy()
        row = {"muscle": muscle, "path": choices.get(muscle, "via points"), "pose_set": pose_set,
               "n_poses": int(len(c)), "n_no_reference": int((~finite).sum()), "n_broken": int(broken.sum())}
        row.update(_stats(c, muscle, ""))
        row.update(_stats(c[~broken], muscle, "usable_"))
        worst_arm = max(row[f"usable_moment_arm_{k}_rrmse_pct"] for k in validated_coordinates(muscle))
        row["meets_goal_all_poses"] = bool(row["length_rrmse_pct"] <= LENGTH_GOAL_PCT and max(
            row[f"moment_arm_{k}_rrmse_pct"] for k in validated_coordinates(muscle)) <= MOMENT_ARM_GOAL_PCT)
        row["meets_goal_usable_poses"] = bool(row["usable_length_rrmse_pct"] <= LENGTH_GOAL_PCT
                                               and worst_arm <= MOMENT_ARM_GOAL_PCT)
        rows.append(row)
    return pd.DataFrame(rows)
