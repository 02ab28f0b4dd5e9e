"""The two sides of the Moco comparison on Moco's times, built from the files the stages write.

- ours: a functional-task solve folder (states.csv, controls.csv, stats.json): the forces and Q_H acting at each
  state time (exomuscle.ocp.results.acting_control), the muscles' moments from our geometry at our own q, all
  interpolated linearly onto Moco's times (our first state time, 0, takes the first control, as the stage does);
- moco: a MocoResult, whose muscle moments come from OpenSim's computeMomentArm at the prescribed q;
- the inverse-dynamics torques (torques.csv, cubic splines as the OCP samples them), and the gravity check: how
  far the thorax's gravity turns from the exported model's fixed -y, and what that does to the elbow torque.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.interpolate import CubicSpline

from exomuscle.moco.comparison import Side, extra_row, rms
from exomuscle.moco.inverse import MocoResult
from exomuscle.muscles.definition import MUSCLES
from exomuscle.ocp.results import acting_control


def moco_side(result: MocoResult, coordinates: list[str], muscles=MUSCLES) -> Side:
    r, req = result.record, result.record.get("request", {})
    solver = {"status": r["status"], "success": r["success"], "iterations": r["iterations"],
              "solve_s": r["solve_s"], "solver_s": r["solver_s"], "process_s": r.get("process_s", np.nan),
              "objective": r["objective"], "convergence_tolerance": req.get("convergence_tolerance", np.nan),
              "constraint_tolerance": req.get("constraint_tolerance", np.nan),
              "grid": f"{r['mesh_intervals']} intervals Hermite-Simpson, {result.time.size} points",
              "rmse_traj_mm": 0.0, "opensim_version": r["opensim_version"]}
    return Side(result.forces[list(muscles)].to_numpy(),
                {c: result.muscle_moment(c) for c in coordinates},
                {c: result.forces[f"reserve_{c}"].to_numpy() for c in coordinates}, solver)


def _moment_arms(model_json: str | Path, muscles_cfg: dict, q: np.ndarray) -> np.ndarray:
    """(n_muscles, N, n_q) moment arms of our geometry at q (N, n_q)."""
    from exomuscle.model.definition import Model
    from exomuscle.model.symbolic import SymbolicModel
    from exomuscle.muscles.geometry import MuscleGeometry

    model = Model.from_json(model_json)
    geometry = MuscleGeometry(SymbolicModel(model), muscles_cfg["variant"], muscles_cfg["conditional_switch_deg"])
    return np.asarray(geometry.moment_arms.map(q.shape[0])(q.T)).reshape(len(MUSCLES), q.shape[0], model.n_q)


def ours_side(solve_dir: str | Path, model_json: str | Path, muscles_cfg: dict, times: np.ndarray,
              coordinates: list[str], ipopt_tol: float | None = None) -> Side:
    solve = Path(solve_dir)
    states, controls = pd.read_csv(solve / "states.csv"), pd.read_csv(solve / "controls.csv")
    stats = json.loads((solve / "stats.json").read_text())
    from exomuscle.model.definition import Model

    names = Model.from_json(model_json).coordinate_names
    t = states["time"].to_numpy()
    acting = controls.iloc[acting_control(states, controls)].reset_index(drop=True)
    F = acting[list(MUSCLES)].to_numpy()
    D = _moment_arms(model_json, muscles_cfg, states[names].to_numpy())

    def on(x):
        return np.interp(times, t, x)

    moments = {c: on(np.sum(D[:, :, names.index(c)].T * F, axis=1)) for c in coordinates}
    residual = {c: on(acting[f"{c}_torque"].to_numpy()) for c in coordinates}
    solver = {"status": stats["status"], "success": stats["success"], "iterations": stats["iter"],
              "solve_s": stats["wall_s"], "build_s": stats["build_s"], "objective": stats["objective"]["total"],
              "convergence_tolerance": ipopt_tol if ipopt_tol is not None else np.nan,
              "grid": f"{stats['n_intervals']} intervals Radau-{stats['degree']}, "
                      f"{stats['n_intervals'] * stats['degree']} points",
              "rmse_traj_mm": stats["rmse_traj_mm"], "weights": json.dumps(stats["weights"])}
    return Side(np.column_stack([on(F[:, k]) for k in range(len(MUSCLES))]), moments, residual, solver)


def inverse_dynamics_at(torques_csv: str | Path, times: np.ndarray, coordinates: list[str]) -> dict[str, np.ndarray]:
    tau = pd.read_csv(torques_csv)
    return {c: CubicSpline(tau["time"].to_numpy(), tau[c].to_numpy())(times) for c in coordinates}


def gravity_rows(model_json: str | Path, kinematics_csv: str | Path, thorax_csv: str | Path, lab_up_axis: str,
                 gravity_m_s2: float, model_gravity, coordinate: str = "elbow_flexion") -> list[dict]:
    """Ours turns gravity with the thorax pose at every frame; an OpenSim model holds one gravity vector. For
    the upright one (-y of the thorax frame, as rule export_osim writes it) and for `model_gravity` (the one Moco
    solved with), rows of the largest and RMS angle from the thorax's gravity over the recording, and of the RMS
    and largest difference they make to the inverse-dynamics torque about `coordinate` (ours recomputed with that
    gravity minus ours), also relative to the RMS torque."""
    from exomuscle.kinematics.identification import thorax_gravity
    from exomuscle.model.definition import Model
    from exomuscle.model.symbolic import SymbolicModel

    g = thorax_gravity(thorax_csv, lab_up_axis, gravity_m_s2)
    model = Model.from_json(model_json)
    names = model.coordinate_names
    kin = pd.read_csv(kinematics_csv)
    q, qd, qdd = (kin[[f"{n}{s}" for n in names]].to_numpy().T for s in ("", "_vel", "_acc"))
    inverse = SymbolicModel(model).inverse_dynamics.map(len(kin))
    k = names.index(coordinate)
    moving = np.asarray(inverse(q, qd, qdd, g.T))[k]
    rows = []
    for item, fixed in (("upright", np.array([0.0, -gravity_m_s2, 0.0])), ("moco_model", np.asarray(model_gravity))):
        cos = g @ fixed / (np.linalg.norm(g, axis=1) * np.linalg.norm(fixed))
        angle = np.degrees(np.arccos(np.clip(cos, -1, 1)))
        held = np.asarray(inverse(q, qd, qdd, np.tile(fixed, (len(kin), 1)).T))[k]
        rows += [extra_row("gravity", item, "angle_to_thorax_gravity_max", "deg", value=float(angle.max())),
                 extra_row("gravity", item, "angle_to_thorax_gravity_rms", "deg", value=rms(angle)),
                 extra_row("gravity", item, f"{coordinate}_torque_difference_rms", "N·m", value=rms(held - moving)),
                 extra_row("gravity", item, f"{coordinate}_torque_difference_max", "N·m",
                           value=float(np.abs(held - moving).max())),
                 extra_row("gravity", item, f"{coordinate}_torque_difference_rms_over_id_rms", "%",
                           value=100 * rms(held - moving) / rms(moving))]
    return rows
