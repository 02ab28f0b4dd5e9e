"""OCP stage: solve the points of a design table in batches (one NLP build per batch), gather responses."""
from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd

from exomuscle.core.io import write_table_csv
from exomuscle.core.resources import resource
from exomuscle.model.definition import Model
from exomuscle.model.symbolic import SymbolicModel
from exomuscle.muscles.definition import MUSCLES, load_parameters
from exomuscle.muscles.moments import moments_about
from exomuscle.ocp import figures
from exomuscle.ocp.records import (
    design_weights,
    read_design,
    read_responses,
    read_stats,
    response_columns,
    response_row,
    write_responses,
)
from exomuscle.ocp.results import acting_controls, write_solve
from exomuscle.ocp.study_models import build

log = logging.getLogger(__name__)


def batch_rows(design: pd.DataFrame, batch: int, points_per_job: int) -> pd.DataFrame:
    rows = design.iloc[batch * points_per_job:(batch + 1) * points_per_job]
    if rows.empty:
        raise ValueError(f"batch {batch} is empty: the design has {len(design)} points, {points_per_job} per job")
    return rows


def n_batches(n_points: int, points_per_job: int) -> int:
    return -(-n_points // points_per_job)


def point_dir(batch_dir: str | Path, point_id) -> Path:
    return Path(batch_dir) / f"point_{point_id}"


def solve_batch(design_csv: str, batch: int, points_per_job: int, inputs: dict, variant: str, solver_cfg: dict,
                muscles_cfg: dict, lab_up_axis: str, gravity_m_s2: float, task: str, out_dir: str) -> pd.DataFrame:
    """Solve every point of one batch with a single NLP build; failures are kept with their status."""
    rows = batch_rows(read_design(design_csv), batch, points_per_job)
    ocp = build(inputs, variant, solver_cfg, muscles_cfg, lab_up_axis, gravity_m_s2)
    records = []
    for k, row in enumerate(rows.to_dict("records")):
        weights = design_weights(row)
        sol = ocp.solve(weights)
        rec = write_solve(ocp, sol, point_dir(out_dir, row["point_id"]), task,
                          {"point_id": row["point_id"], "variant": variant})
        records.append(response_row(rec, row["point_id"], weights))
        log.info("%s %s point %s (%d/%d): %s, %d iterations, %.2f s, RMSE_traj %.3f mm", task, variant,
                 row["point_id"], k + 1, len(rows), rec["status"], rec["iter"], rec["wall_s"], rec["rmse_traj_mm"])
        if not rec["success"]:
            log.warning("point %s did not converge (%s): kept and flagged", row["point_id"], rec["status"])
    return write_responses(Path(out_dir) / "responses.csv", records, ocp.term_names)


def gather(batch_dirs: list[str], out_csv: str) -> pd.DataFrame:
    """One responses table from a design's batches (a table with no rows for a design with nothing to solve:
    every point of a ratio-search iteration can be one an earlier iteration solved)."""
    tables = [read_responses(Path(d) / "responses.csv") for d in batch_dirs]
    table = pd.concat(tables, ignore_index=True) if tables else pd.DataFrame(columns=response_columns())
    write_table_csv(out_csv, table)
    return table


def study_design(weights: dict, out_csv: str) -> None:
    write_table_csv(out_csv, pd.DataFrame([{"point_id": 0, **design_weights(weights)}]))


def compare_with_thesis(responses: dict[str, str], out_csv: str) -> pd.DataFrame:
    """Our responses at the study's weights beside its Tables 4.4 and 4.12."""
    thesis = pd.read_csv(resource("ocp", "thesis_responses.csv")).set_index("variant")
    rows = []
    for variant, path in responses.items():
        ours = read_responses(path).iloc[0]
        t = thesis.loc[variant]
        rows.append({"variant": variant, "status": ours["status"], "success": ours["success"],
                     "rmse_traj_mm": ours["rmse_traj_mm"], "thesis_rmse_traj_mm": t["rmse_traj_mm"],
                     "iter": ours["iter"], "thesis_iter": t["iter"], "rrmse_q_pct": ours["rrmse_q_pct"],
                     "thesis_rrmse_q_pct": t["rrmse_q_pct"], "wall_s": ours["wall_s"], "thesis_table": t["table"]})
    df = pd.DataFrame(rows)
    write_table_csv(out_csv, df)
    return df


def load_stats(batch_dir: str | Path, point_id) -> dict:
    return read_stats(point_dir(batch_dir, point_id) / "stats.json")


def wrist_positions(model: Model, table: pd.DataFrame) -> pd.DataFrame:
    """time, x, y, z of the wrist (radiocarpal) centre in the thorax frame (m) along a table of coordinates."""
    wrist = SymbolicModel(model).point_function("radius", model.joint("radiocarpal").location, "wrist")
    q = table[model.coordinate_names].to_numpy()
    xyz = np.asarray(wrist.map(q.shape[0])(q.T)).T
    return pd.DataFrame({"time": table["time"].to_numpy(), "x": xyz[:, 0], "y": xyz[:, 1], "z": xyz[:, 2]})


def solve_figures(model_json: str, kinematics_csv: str, torques_csv: str, solves: dict[str, str], muscles_cfg: dict,
                  out_wrist: str, out_forces: str, dpi: int) -> None:
    """The study's Figures 4.6/4.11 (wrist path) and 4.10-4.14 (A: the muscles' elbow torque per cost against
    inverse dynamics, B-D: the forces over F_max per cost) for solves of one task (solves: variant -> folder with
    states.csv and controls.csv), in one layout whatever the task. The torque is each state time's q with the force
    acting there (ocp.results.acting_control)."""
    model = Model.from_json(model_json)
    paths, torques, forces = {}, {}, {}
    for variant, folder in solves.items():
        states = pd.read_csv(Path(folder) / "states.csv")
        paths[variant] = wrist_positions(model, states)
        controls = pd.read_csv(Path(folder) / "controls.csv")
        if not set(MUSCLES) <= set(controls.columns):
            continue
        moments = moments_about(model, muscles_cfg, states, acting_controls(states, controls, list(MUSCLES)))
        torques[variant] = pd.DataFrame({"time": moments["time"], "tau": moments["net"]})
        forces[variant] = controls
    id_torque = pd.read_csv(torques_csv)
    fmax = np.array([load_parameters()[m].peak_force for m in MUSCLES])
    figures.wrist_path(paths, wrist_positions(model, pd.read_csv(kinematics_csv)), out_wrist, dpi)
    figures.elbow_torque_and_forces(torques, pd.DataFrame({"time": id_torque["time"],
                                                           "tau": id_torque["elbow_flexion"]}), forces, fmax,
                                    out_forces, dpi)
