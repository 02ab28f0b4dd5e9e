"""The Moco cross-check as two rule bodies: MocoInverse on a task's motion, then its comparison with our solve.

`run_inverse` writes the model Moco solves (the exported model, `exomuscle.export.osim.write_osim`, with the
gravity `moco.gravity` names), runs MocoInverse on the task's identified kinematics (q.mot, the filtered q our
OCP tracks) over the same window as our OCP (the kinematics' first to last time) and keeps its answer;
`write_comparison` builds results/tasks/<study>/moco_comparison.csv (exomuscle.moco.comparison).
"""
from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
import pandas as pd

from exomuscle.moco.comparison import comparison_table
from exomuscle.moco.inverse import MocoResult, MocoSettings, build_request, run
from exomuscle.moco.sides import gravity_rows, inverse_dynamics_at, moco_side, ours_side
from exomuscle.muscles.definition import MUSCLES, load_parameters

log = logging.getLogger(__name__)


def model_gravity(mode: str, thorax_csv: str | Path, lab_up_axis: str, gravity_m_s2: float) -> tuple[float, ...]:
    """-y of the thorax frame (upright), or the direction of the mean thorax-frame gravity over the task."""
    if mode == "upright":
        return (0.0, -gravity_m_s2, 0.0)
    if mode == "thorax_mean":
        from exomuscle.kinematics.identification import thorax_gravity

        g = thorax_gravity(thorax_csv, lab_up_axis, gravity_m_s2).mean(axis=0)
        return tuple(float(x) for x in g / np.linalg.norm(g) * gravity_m_s2)
    raise ValueError(f"moco.gravity {mode!r} is not upright or thorax_mean")


def run_inverse(inputs: dict, moco_cfg: dict, muscle_variant: str, lab_up_axis: str, gravity_m_s2: float,
                out: dict) -> MocoResult:
    """inputs: model (model.json), motion (q.mot), kinematics (kinematics.csv), thorax (thorax_pose.csv), and with
    moco.reserves.pricing ours, solve (our solve folder of moco.variant, whose pricing Moco's reserves take);
    out: model (.osim written), answer (.json), forces (.csv), solution (.sto), solver_log."""
    from exomuscle.export.osim import write_osim
    from exomuscle.model.definition import Model

    model = Model.from_json(inputs["model"])
    gravity = model_gravity(moco_cfg["gravity"], inputs["thorax"], lab_up_axis, gravity_m_s2)
    write_osim(model, out["model"], variant=muscle_variant, gravity=gravity)
    time = pd.read_csv(inputs["kinematics"], usecols=["time"])["time"].to_numpy()
    settings = MocoSettings.from_config(moco_cfg)
    reserves, pricing = ours_pricing(inputs["solve"]) if settings.reserve_pricing == "ours" else (
        None, {"pricing": "fixed"})
    request = build_request(out["model"], inputs["motion"], model.coordinate_names, (time[0], time[-1]), settings,
                            moment_arm_coordinates=moco_cfg["compare"], solution=out["solution"], reserves=reserves)
    log.info("MocoInverse on %s, %s, gravity %s, window %.3f-%.3f s: %d intervals, tol %g/%g, reserves %s",
             inputs["motion"], out["model"], gravity, time[0], time[-1], settings.mesh_intervals,
             settings.convergence_tolerance, settings.constraint_tolerance, request["reserves"])
    result = run(request, log_path=out["solver_log"])
    result.record["gravity"] = list(gravity)
    result.answer["gravity"] = list(gravity)
    result.answer["reserve_pricing"] = result.record["reserve_pricing"] = pricing
    result.save(out["answer"])
    result.forces_table().to_csv(out["forces"], index=False, float_format="%.10g")
    r = result.record
    log.info("MocoInverse: %s, %d iterations, %.2f s solve (%.2f s in the solver, %.2f s with the process), "
             "objective %.6g", r["status"], r["iterations"], r["solve_s"], r["solver_s"], r["process_s"],
             r["objective"])
    if not r["success"]:
        log.warning("MocoInverse did not converge (%s): kept and flagged", r["status"])
    return result


def ours_pricing(solve_folder: str | Path) -> tuple[dict[str, float], dict]:
    """Moco's reserves priced as our solve in `solve_folder` prices its generalised forces (exomuscle.moco.pricing)."""
    from exomuscle.moco.pricing import reserves_from_solve
    from exomuscle.ocp.results import acting_controls

    folder = Path(solve_folder)
    forces = acting_controls(pd.read_csv(folder / "states.csv"), pd.read_csv(folder / "controls.csv"), list(MUSCLES))
    stats = json.loads((folder / "stats.json").read_text())
    params = load_parameters()
    return reserves_from_solve(stats, forces, list(MUSCLES), [params[m].peak_force for m in MUSCLES],
                               [params[m].pcsa for m in MUSCLES])


def write_comparison(inputs: dict, moco_cfg: dict, muscles_cfg: dict, ipopt_tol: float, lab_up_axis: str,
                     gravity_m_s2: float, out_csv: str | Path) -> pd.DataFrame:
    """inputs: answer (Moco's), solve (our solve folder), model (model.json), torques, kinematics, thorax."""
    result = MocoResult.load(inputs["answer"])
    coordinates = list(moco_cfg["compare"])
    moco = moco_side(result, coordinates)
    moco.solver["gravity"] = " ".join(f"{g:.6g}" for g in result.answer.get("gravity", []))
    ours = ours_side(inputs["solve"], inputs["model"], muscles_cfg, result.time, coordinates, ipopt_tol)
    ours.solver["gravity"] = "thorax pose at every time"
    params = load_parameters()
    extra = gravity_rows(inputs["model"], inputs["kinematics"], inputs["thorax"], lab_up_axis, gravity_m_s2,
                         result.answer["gravity"])
    table = comparison_table(list(MUSCLES), inverse_dynamics_at(inputs["torques"], result.time, coordinates),
                             ours, moco, [params[m].peak_force for m in MUSCLES], [params[m].pcsa for m in MUSCLES],
                             extra)
    printable = table.copy()
    for column in ("ours", "moco"):  # mixed columns (numbers and the solver's strings): numbers as the others
        printable[column] = [("" if np.isnan(v) else f"{v:.6g}") if isinstance(v, float) else v
                             for v in printable[column]]
    printable.to_csv(out_csv, index=False, float_format="%.6g")
    return table
