"""The seven muscles' moments about the elbow along a solved motion, from the solve's own tables.

Each muscle's moment d_k(q)·F_k (moment arm = -dL/dq, positive for a flexor) at every state time of the solution
(the first node and the collocation points), with the control acting there: the collocation point's own, or, for
interval-constant controls, its interval's (the first node takes the first control). Computed from the tables the
OCP stage writes (states.csv, controls.csv), so that any solve folder can be post-processed the same way.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from exomuscle.model.definition import Model
from exomuscle.model.symbolic import SymbolicModel
from exomuscle.muscles.definition import MUSCLES
from exomuscle.muscles.geometry import MuscleGeometry

ELBOW = "elbow_flexion"


def acting_control(states: pd.DataFrame, controls: pd.DataFrame) -> np.ndarray:
    """Row of `controls` acting at each state time: the collocation point's own (the first node takes the first),
    or, for controls written with time_start/time_end, the interval's. A Radau interval's last point is its end
    node, so a node belongs to the interval it ends (a state time at most 1e-9 s past a control's time, CSV
    rounding, still belongs to it)."""
    acts_until = controls["time_end" if "time_end" in controls else "time"].to_numpy() + 1e-9
    return np.clip(np.searchsorted(acts_until, states["time"].to_numpy()), 0, len(controls) - 1)


def acting_forces(states: pd.DataFrame, controls: pd.DataFrame) -> pd.DataFrame:
    """time and each muscle's force (N) acting at each state time."""
    F = controls[list(MUSCLES)].iloc[acting_control(states, controls)].reset_index(drop=True)
    return pd.concat([states[["time"]].reset_index(drop=True), F], axis=1)


def elbow_moments(model: Model, muscles_cfg: dict, states: pd.DataFrame, controls: pd.DataFrame) -> pd.DataFrame:
    """time, each muscle's moment about elbow_flexion (N·m, positive = flexion) and their sum `net`."""
    names = model.coordinate_names
    q = states[names].to_numpy()
    geometry = MuscleGeometry(SymbolicModel(model), muscles_cfg["variant"], muscles_cfg["conditional_switch_deg"])
    D = np.asarray(geometry.moment_arms.map(q.shape[0])(q.T)).reshape(len(MUSCLES), q.shape[0], len(names))
    d_elbow = D[:, :, model.coordinate_index(ELBOW)].T  # (N, 7)
    moments = d_elbow * acting_forces(states, controls)[list(MUSCLES)].to_numpy()
    out = pd.DataFrame(moments, columns=list(MUSCLES))
    out.insert(0, "time", states["time"].to_numpy())
    out["net"] = moments.sum(axis=1)
    return out
