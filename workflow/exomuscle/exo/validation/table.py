"""results/exo/<study>/validation.csv: Tables 5.2 and 5.3 of the study, ours beside its values, one row per
(task, cost), with what the study did not tabulate (rRMS_FM per muscle with and without the device, co-contraction,
the elbow motor's torque and its spurious torques, the brace interaction forces)."""
from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from exomuscle.core.io import write_table_csv
from exomuscle.core.resources import resource
from exomuscle.exo.validation.solve import ELBOW, rms, user_torque_ratio_pct
from exomuscle.muscles.cocontraction import antagonist_share_pct
from exomuscle.muscles.definition import MUSCLES

THESIS = resource("thesis", "thesis_table_5_2_5_3.csv")
THESIS_COLUMNS = ("rms_qh_elbow_without_nm", "rms_qh_elbow_with_nm", "variation_pct", "c_pct")


def _stats(folder) -> dict:
    return json.loads((Path(folder) / "stats.json").read_text())


def inverse_dynamics_row(table: pd.DataFrame, coordinate: str = ELBOW) -> dict:
    """Table 5.2's numbers of one task from inverse_dynamics_with_device's series."""
    without, with_ = rms(table[f"{coordinate}_without_nm"]), rms(table[f"{coordinate}_with_nm"])
    return {"rms_qh_elbow_without_nm": without, "rms_qh_elbow_with_nm": with_,
            "variation_pct": 100.0 * (with_ - without) / without}


#: what must be the same in a solve with the device and its reference for C to compare like with like: the study's
#: weights (p_A, the motors' own term, exists with the device only), the smoothing constants, the pricing of the
#: generalised forces, the muscle model and cost, and the grid.
LIKE_WITH_LIKE = ("weights", "constants", "pricing", "generalised_forces", "cost", "muscle_variant", "n_intervals",
                  "degree", "controls")
DEVICE_ONLY_WEIGHTS = ("p_A",)


def pricing_differences(with_device: dict, without: dict) -> list[str]:
    """The LIKE_WITH_LIKE entries in which two solves' stats.json differ (the device's own weights aside)."""
    out = []
    for key in LIKE_WITH_LIKE:
        a, b = with_device.get(key), without.get(key)
        if key == "weights":
            a = {k: v for k, v in (a or {}).items() if k not in DEVICE_ONLY_WEIGHTS and v}
            b = {k: v for k, v in (b or {}).items() if v}
        if a != b:
            out.append(key)
    return out


def device_effect(solve: str, reference: str) -> dict:
    """What the device does to the muscles in one (task, cost): a solve's folder with the device against the
    functional-task solve's without it. The validation table and the misalignment sweep both tabulate these."""
    s, r = _stats(solve), _stats(reference)
    moments_with = pd.read_csv(Path(solve) / "elbow_moments.csv")
    moments_without = pd.read_csv(Path(reference) / "elbow_moments.csv")
    m_with, m_without = moments_with["net"], moments_without["net"]
    design = s.get("motor_design") or {}
    # a solve that played a design which did not converge is no result either (its own status stays IPOPT's)
    row = {"status": s["status"], "success": bool(s["success"] and design.get("success", True)), "iter": s["iter"],
           "wall_s": s["wall_s"],
           "reference_status": r["status"], "reference_success": r["success"],
           # C compares two solves: empty when they share weights, pricing, muscles and grid (LIKE_WITH_LIKE)
           "differs_from_reference": " ".join(pricing_differences(s, r)),
           "rms_qm_elbow_without_nm": rms(m_without), "rms_qm_elbow_with_nm": rms(m_with),
           "c_pct": user_torque_ratio_pct(m_with, m_without),
           "elbow_motor_torque_rms_nm": s["elbow_motor_torque_rms_nm"],
           "spurious_torque_rms_nm": s["spurious_torque_rms_nm"],
           "rmse_traj_mm": s["rmse_traj_mm"], "rrmse_q_pct": s["rrmse_q_pct"],
           "device_kinematics": s.get("device_kinematics", "coupled"),
           # designed: the motors played their task's design (exo.validation.design), whose status is beside it, and
           # the largest torque-speed usage of any motor on this device (above 1: more than its line gives)
           "motor_torques": s.get("motor_torques", "optimised"),
           "motor_design_status": design.get("status", ""),
           "motor_torque_speed_usage_max": max((s.get("motor_torque_speed_usage_max") or {}).values(),
                                               default=float("nan")),
           # the prescribed kinematics' check (exo.device.prescribed): NaN when the device was coupled
           "device_load_error_max_pct": (s.get("prescription_error") or {}).get("device_load_error_max_pct",
                                                                                 float("nan")),
           # both from the elbow moments each solve wrote, measured alike
           "antagonist_share_without_pct": antagonist_share_pct(moments_without),
           "antagonist_share_with_pct": antagonist_share_pct(moments_with)}
    for m in MUSCLES:
        row[f"rrms_fm_{m}_without_pct"] = r["rrms_fm_pct"][m]
        row[f"rrms_fm_{m}_with_pct"] = s["rrms_fm_pct"][m]
    row["sum_rrms_fm_without_pct"] = sum(r["rrms_fm_pct"][m] for m in MUSCLES)
    row["sum_rrms_fm_with_pct"] = sum(s["rrms_fm_pct"][m] for m in MUSCLES)
    for brace, v in sorted(s["brace_force_rms_n"].items()):
        row[f"{brace}_force_rms_n"] = v
        row[f"{brace}_moment_rms_nm"] = s["brace_moment_rms_nm"][brace]
    return row


def validation_row(task: str, cost: str, solve: str, reference: str, id_csv: str) -> dict:
    """One (task, cost): the validation solve's folder, the functional-task solve's (no device) and Table 5.2's
    series of the task."""
    return {"task": task, "cost": cost, **inverse_dynamics_row(pd.read_csv(id_csv)), **device_effect(solve, reference)}


def validation_table(cases: list[dict], out_csv: str) -> pd.DataFrame:
    """cases: {task, cost, solve, reference, id_csv[, device]}; the study's values beside ours (thesis_<column>);
    `device` names the device.json the user wore (the customised one, or its refit to another subject)."""
    thesis = pd.read_csv(THESIS, comment="#").set_index(["task", "cost"])
    rows = []
    for c in cases:
        row = validation_row(c["task"], c["cost"], c["solve"], c["reference"], c["id_csv"])
        if "device" in c:
            row["device"] = c["device"]
        key = (c["task"], c["cost"])
        for col in THESIS_COLUMNS:
            row[f"thesis_{col}"] = thesis.loc[key, col] if key in thesis.index else float("nan")
        rows.append(row)
    df = pd.DataFrame(rows)
    ordered = ["task", "cost"] + [x for col in THESIS_COLUMNS[:3] for x in (col, f"thesis_{col}")]
    ordered += ["rms_qm_elbow_without_nm", "rms_qm_elbow_with_nm", "c_pct", "thesis_c_pct"]
    df = df[ordered + [c for c in df.columns if c not in ordered]]
    write_table_csv(out_csv, df)
    return df
