"""Figures 4.10-4.14 of the study for every task, one layout for all: (A) the muscles' elbow torque per cost
against inverse dynamics, (B-D) the seven forces over F_max per cost; and the wrist path (Figure 4.11)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from exomuscle.model.definition import Model
from exomuscle.model.symbolic import SymbolicModel
from exomuscle.muscles.definition import MUSCLES, load_parameters
from exomuscle.ocp import figures as ocp_figures

ELBOW = "elbow_flexion"


def wrist_positions(model: Model, table: pd.DataFrame) -> pd.DataFrame:
    """time, x, y, z of the wrist (radiocarpal) centre in the thorax frame (m) along a table of coordinates."""
    names = model.coordinate_names
    wrist = SymbolicModel(model).point_function("radius", model.joint("radiocarpal").location, "wrist")
    q = table[names].to_numpy()
    xyz = np.asarray(wrist.map(q.shape[0])(q.T)).T
    return pd.DataFrame({"time": table["time"].to_numpy(), "x": xyz[:, 0], "y": xyz[:, 1], "z": xyz[:, 2]})


def task_figures(model_json: str, kinematics_csv: str, torques_csv: str, solves: dict[str, str], out_forces: str,
                 out_wrist: str, dpi: int) -> None:
    """solves: variant -> solve folder (states.csv, controls.csv, and elbow_moments.csv for the muscle models)."""
    model = Model.from_json(model_json)
    paths, torques, forces = {}, {}, {}
    for variant, folder in solves.items():
        folder = Path(folder)
        paths[variant] = wrist_positions(model, pd.read_csv(folder / "states.csv"))
        moments = folder / "elbow_moments.csv"
        if moments.exists():
            m = pd.read_csv(moments)
            torques[variant] = pd.DataFrame({"time": m["time"], "tau": m["net"]})
            forces[variant] = pd.read_csv(folder / "controls.csv")
    reference = wrist_positions(model, pd.read_csv(kinematics_csv))
    id_torque = pd.read_csv(torques_csv)
    fmax = np.array([load_parameters()[m].peak_force for m in MUSCLES])
    ocp_figures.wrist_path(paths, reference, out_wrist, dpi)
    ocp_figures.elbow_torque_and_forces(torques, pd.DataFrame({"time": id_torque["time"], "tau": id_torque[ELBOW]}),
                                        forces, fmax, out_forces, dpi)
