"""The functional-task stage: one solve per (task, variant) at the chosen weights, then the study's tables.

Each solve folder results/tasks/<study>/<task>/<variant>/ holds what the OCP stage writes for a solve
(stats.json, states.csv/.sto, controls.csv/.sto with one column per muscle force in N), the weights' source in
stats.json, and for OpenSim (with the exported model.osim) the motion (motion.mot, degrees) and, for the muscle
models, the forces acting at the same times (muscle_forces.sto, the muscles' names as columns); and for the muscle
models the muscles' elbow moments (elbow_moments.csv), the triceps' force while the elbow flexes and the share of
the shoulder's flexion torque (inverse dynamics) the muscles carry (stats.json "cocontraction":
exomuscle.muscles.cocontraction, exomuscle.tasks.metrics), beside the sharing responses every solve with muscles has
(muscles.sharing).
"""
from __future__ import annotations

import logging
from pathlib import Path

import pandas as pd

from exomuscle.core.io import write_table_csv
from exomuscle.core.vocabulary import ARM_ONLY
from exomuscle.export.motion import write_motion, write_muscle_forces
from exomuscle.model.definition import Model
from exomuscle.muscles.cocontraction import triceps_in_flexion
from exomuscle.muscles.definition import MUSCLES
from exomuscle.muscles.moments import moments_about
from exomuscle.ocp.results import acting_controls, control_table, state_table, write_solve
from exomuscle.ocp.study_models import build
from exomuscle.tasks.metrics import SHOULDER, shoulder_flexion_by_muscles_pct

log = logging.getLogger(__name__)


def solve_task(inputs: dict, task: str, variant: str, solver_cfg: dict, muscles_cfg: dict, lab_up_axis: str,
               gravity_m_s2: float, weights: dict[str, float], weights_source: str, out_dir: str,
               extra: dict | None = None) -> dict:
    """Solve one task with one variant at `weights`; a solve that does not converge keeps every output, flagged
    (success false, IPOPT's status). `extra` goes into stats.json as it is. Returns its stats."""
    ocp = build(inputs, variant, solver_cfg, muscles_cfg, lab_up_axis, gravity_m_s2)
    sol = ocp.solve(weights)
    extra = {"variant": variant, "weights_source": weights_source, **(extra or {})}
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    model = Model.from_json(inputs["model"])
    states = state_table(ocp, sol)
    write_motion(out / "motion.mot", states["time"], states[model.coordinate_names].to_numpy(), model,
                 name=f"{task}_{variant}")
    if variant != ARM_ONLY:
        controls = control_table(ocp, sol)
        forces = acting_controls(states, controls, list(MUSCLES))
        moments = moments_about(model, muscles_cfg, states, forces)
        write_table_csv(out / "elbow_moments.csv", moments)
        write_muscle_forces(out / "muscle_forces.sto", forces["time"], forces[list(MUSCLES)].to_numpy(),
                            name=f"{task}_{variant}_forces")
        shoulder = moments_about(model, muscles_cfg, states, forces, coordinate=SHOULDER)
        extra["cocontraction"] = {**triceps_in_flexion(moments, forces), "shoulder_flexion_by_muscles_pct":
                                  shoulder_flexion_by_muscles_pct(shoulder, pd.read_csv(inputs["torques"]))}
    record = write_solve(ocp, sol, out, task, extra)
    log.info("%s %s at %s: %s, %d iterations, %.2f s, RMSE_traj %.3f mm", task, variant, weights, record["status"],
             record["iter"], record["wall_s"], record["rmse_traj_mm"])
    if not record["success"]:
        log.warning("%s %s did not converge (%s): kept and flagged", task, variant, record["status"])
    return record
