"""The dynamic sizing's entry points (workflow/rules/exo_sizing.smk): one trial per job, then the table that decides
them.

Artifacts (results/exo/<study>/): sizing/<trial>.json (the trial's record: motors, springs, device mass, and per
task the solver's status and the figures of exo.sizing.task_figures), sizing.csv (one row per trial) and
sizing_tasks.csv (one row per trial and task).

Success (chapter 5.1.3), judged on every task: (1) the RMS torque of every assisted user joint (exo.sizing.
user_joints, the study's S.AA, S.FE, E.FE, F.PS) below the reference trial's (Control: the device worn, no
motor, no spring: "the upper limb not supported at all"); (2) every motor's RMS torque below its nominal torque;
(3) every motor's torque-speed path inside its line; and every solve converged. A solve that did not converge
is kept with its status and fails its trial.
"""
from __future__ import annotations

import json
import logging
from collections.abc import Mapping

import numpy as np
import pandas as pd

from exomuscle.core.io import write_table_csv, write_text_atomic
from exomuscle.exo.device.definition import Device
from exomuscle.exo.device.motors import catalogue_model, load_catalogue
from exomuscle.exo.inputs import load_tasks
from exomuscle.exo.sizing.design import trials_from_config
from exomuscle.exo.sizing.selection import (
    SelectionSteps,
    motor_demand,
    select_motors,
    select_springs,
)
from exomuscle.exo.sizing.solve import LIMIT_TOLERANCE, SizingSettings, solve_trial

log = logging.getLogger(__name__)


def design(device: Device, trials_cfg: Mapping, catalogue) -> dict:
    """The config's trials checked against the device and the catalogue (the study's -R3 names accepted)."""
    normalised = {name: {**t, "motors": {s: catalogue_model(m) for s, m in (t.get("motors") or {}).items()}}
                  for name, t in trials_cfg.items()}
    springs = tuple(s.name for s in device.torsion_springs + device.tension_springs)
    return trials_from_config(normalised, tuple(m.name for m in device.motors), springs, catalogue)


def run_trial(name: str, inputs: dict[str, dict], device_json: str, basis_json: str | None, sizing_cfg: Mapping,
              lab_up_axis: str, gravity_m_s2: float, out_json: str) -> dict:
    """Solve trial `name` of sizing_cfg["trials"] (which holds it and its bases) on every task; a derived trial
    reads its basis trial's record (`basis_json`)."""
    model, tasks = load_tasks(inputs, lab_up_axis, gravity_m_s2)
    catalogue = load_catalogue()
    base = Device.from_json(device_json)
    trials = design(base, sizing_cfg["trials"], catalogue)
    if name not in trials:
        raise KeyError(f"exo.sizing.trials has no trial {name!r}; trials: {list(trials)}")
    trial = trials[name]
    settings = SizingSettings.from_config(sizing_cfg)
    steps = SelectionSteps.from_config(sizing_cfg.get("selection", {}))
    motors, springs, selection = dict(trial.motors), None, {}
    if trial.derived:
        if basis_json is None:
            raise ValueError(f"trial {name} selects from {trial.basis}: its record is needed")
        with open(basis_json) as f:
            basis = json.load(f)
        if basis["trial"] != trial.basis:
            raise ValueError(f"{basis_json}: the record of trial {basis['trial']!r}, expected {trial.basis!r}")
        if basis["springs_free"]:
            springs = select_springs({t: r["springs"] for t, r in basis["tasks"].items()}, steps)
        else:
            springs = basis["selected_springs"] or None
        if trial.select == "motors":
            selection = select_motors(motor_demand(basis["tasks"]), catalogue, steps.motor_margin)
            motors = {slot: s["model"] for slot, s in selection.items()}
            unfit = [slot for slot, s in selection.items() if not s["fits"]]
            if unfit:
                log.warning("trial %s: no catalogue motor carries the demand of %s; kept %s", name, unfit,
                            {s: motors[s] for s in unfit})
    record = solve_trial(model, tasks, base, trial, motors, settings, catalogue,
                         {k: {q: v for q, v in s.items() if q != "from_task"} for k, s in springs.items()}
                         if springs else None)
    record["spring_selection"] = springs or {}
    record["motor_selection"] = selection
    for task, r in record["tasks"].items():
        log.info("trial %s, %s: %s in %d iterations, %.1f s", name, task, r["status"], r["iterations"], r["wall_s"])
    write_text_atomic(out_json, json.dumps(record, indent=1) + "\n")
    return record


def _combined_rms(record: dict, joint: str) -> float:
    t = record["tasks"]
    return float(np.sqrt(sum(r["user_sq_integral"][joint] for r in t.values()) / sum(r["duration_s"] for r in t.values())))


def _combined_motor_rms(record: dict, slot: str) -> float:
    t = record["tasks"]
    return float(np.sqrt(sum(r["motors"][slot]["sq_integral"] for r in t.values())
                         / sum(r["duration_s"] for r in t.values())))


def decide(record: dict, reference: dict, user_joints: list[str]) -> dict:
    """The three success conditions of one trial against the reference trial, task by task, and its figures."""
    tasks = sorted(record["tasks"])
    if sorted(reference["tasks"]) != tasks:
        raise ValueError(f"trial {record['trial']} solved tasks {tasks}, the reference {reference['trial']} "
                         f"{sorted(reference['tasks'])}")
    unknown = [j for j in user_joints if j not in record["tasks"][tasks[0]]["user_rms_nm"]]
    if unknown:
        raise KeyError(f"exo.sizing.user_joints: {unknown} are not coordinates of the model")
    reductions = {t: {j: 100 * (1 - record["tasks"][t]["user_rms_nm"][j] / reference["tasks"][t]["user_rms_nm"][j])
                      for j in user_joints} for t in tasks}
    motors = sorted({s for r in record["tasks"].values() for s in r["motors"]})
    lowers = all(reductions[t][j] > 0 for t in tasks for j in user_joints) and record["trial"] != reference["trial"]
    below = all(r["motors"][s]["rms_nm"] < r["motors"][s]["nominal_nm"] for r in record["tasks"].values()
                for s in motors)
    inside = all(r["motors"][s]["peak_usage"] <= 1 + LIMIT_TOLERANCE for r in record["tasks"].values() for s in motors)
    converged = all(r["success"] for r in record["tasks"].values())
    row = {"trial": record["trial"], "select": record["select"], "basis": record["basis"] or "",
           "success": bool(converged and lowers and below and inside), "converged": converged,
           "lowers_user_torque": lowers, "motors_below_nominal": below, "motors_inside_limit": inside,
           "statuses": " ".join(f"{t}:{record['tasks'][t]['status']}" for t in tasks),
           "min_reduction_pct": min(reductions[t][j] for t in tasks for j in user_joints),
           "device_mass_kg": record["device_mass_kg"], "motor_mass_kg": record["motor_mass_kg"],
           "motors": " ".join(f"{s}={m}" for s, m in sorted(record["motors"].items())),
           "springs": " ".join(f"{s}:{q}={v:.4g}" for s, vals in sorted(_springs(record).items())
                               for q, v in sorted(vals.items()))}
    for j in user_joints:
        row[f"{j}_rms_nm"] = _combined_rms(record, j)
        row[f"{j}_reference_rms_nm"] = _combined_rms(reference, j)
        row[f"{j}_reduction_pct"] = 100 * (1 - row[f"{j}_rms_nm"] / row[f"{j}_reference_rms_nm"])
    for s in motors:
        first = record["tasks"][tasks[0]]["motors"][s]
        row[f"motor_{s}_model"] = first["model"]
        row[f"motor_{s}_rms_nm"] = _combined_motor_rms(record, s)
        row[f"motor_{s}_max_task_rms_nm"] = max(r["motors"][s]["rms_nm"] for r in record["tasks"].values())
        row[f"motor_{s}_nominal_nm"] = first["nominal_nm"]
        row[f"motor_{s}_peak_nm"] = max(r["motors"][s]["peak_nm"] for r in record["tasks"].values())
        row[f"motor_{s}_stall_nm"] = first["stall_nm"]
        row[f"motor_{s}_peak_usage"] = max(r["motors"][s]["peak_usage"] for r in record["tasks"].values())
    return row


def _springs(record: dict) -> dict:
    """The springs the trial used: the selected values, the shared optimum, or each task's (task-prefixed)."""
    if record["selected_springs"]:
        return record["selected_springs"]
    if not record["springs_free"]:
        return {}
    from exomuscle.exo.sizing.selection import springs_by_name

    if record.get("springs_shared"):  # one set for every task
        return springs_by_name(next(iter(record["tasks"].values()))["springs"])
    return {f"{t}:{s}": v for t, r in sorted(record["tasks"].items()) for s, v in springs_by_name(r["springs"]).items()}


def task_rows(record: dict, user_joints: list[str]) -> list[dict]:
    rows = []
    for task, r in sorted(record["tasks"].items()):
        row = {"trial": record["trial"], "task": task, "status": r["status"], "success": r["success"],
               "iterations": r["iterations"], "wall_s": r["wall_s"], **{f"{j}_rms_nm": r["user_rms_nm"][j]
                                                                           for j in r["user_rms_nm"]},
               **{f"{j}_unworn_rms_nm": r["unworn_rms_nm"][j] for j in user_joints}}
        for s, m in sorted(r["motors"].items()):
            row.update({f"motor_{s}_model": m["model"], f"motor_{s}_rms_nm": m["rms_nm"],
                        f"motor_{s}_peak_nm": m["peak_nm"], f"motor_{s}_peak_usage": m["peak_usage"]})
        row.update({f"spring_{k}": v for k, v in sorted(r["springs"].items())})
        rows.append(row)
    return rows


def sizing_table(record_paths: list[str], reference: str, user_joints: list[str], out_csv: str, out_tasks_csv: str
                 ) -> pd.DataFrame:
    """sizing.csv (one row per trial, in the design's order) and sizing_tasks.csv from the trials' records."""
    records = []
    for path in record_paths:
        with open(path) as f:
            records.append(json.load(f))
    by_name = {r["trial"]: r for r in records}
    if reference not in by_name:
        raise KeyError(f"exo.sizing.reference: {reference!r} is not among the trials {list(by_name)}")
    table = pd.DataFrame([decide(r, by_name[reference], list(user_joints)) for r in records])
    write_table_csv(out_csv, table)
    write_table_csv(out_tasks_csv, pd.DataFrame([row for r in records for row in task_rows(r, list(user_joints))]))
    return table
