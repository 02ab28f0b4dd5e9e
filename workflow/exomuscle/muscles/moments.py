"""The muscles' moments about one coordinate along a motion: d_k(q)·F_k (moment arm = -dL/dq, positive for a
flexor at the elbow), for post-processing a solved motion or any other (q, F) series."""
from __future__ import annotations

import numpy as np
import pandas as pd

from exomuscle.model.definition import Model
from exomuscle.model.symbolic import SymbolicModel
from exomuscle.muscles.definition import MUSCLES
from exomuscle.muscles.geometry import MuscleGeometry

ELBOW = "elbow_flexion"


def moments_about(model: Model, muscles_cfg: dict, states: pd.DataFrame, forces: pd.DataFrame,
                  coordinate: str = ELBOW) -> pd.DataFrame:
    """time, each muscle's moment about `coordinate` (N·m) and their sum `net`; states: time and the model's
    coordinates (rad), forces: each muscle's force (N) at the same times."""
    names = model.coordinate_names
    q = states[names].to_numpy()
    geometry = MuscleGeometry(SymbolicModel(model), muscles_cfg["variant"], muscles_cfg["conditional_switch_deg"])
    D = np.asarray(geometry.moment_arms.map(q.shape[0])(q.T)).reshape(len(MUSCLES), q.shape[0], len(names))
    moments = D[:, :, model.coordinate_index(coordinate)].T * forces[list(MUSCLES)].to_numpy()
    out = pd.DataFrame(moments, columns=list(MUSCLES))
    out.insert(0, "time", states["time"].to_numpy())
    out["net"] = moments.sum(axis=1)
    return out
