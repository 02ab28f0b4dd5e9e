"""The customisation stage's entry points (workflow/rules/exo_customisation.smk): the geometric customisation over
the tasks' identified kinematics and its checks on every frame, the brace wrenches along each task, the figure.

Artifacts (results/exo/<study>/): dimensions.csv, loop_closure.csv, distances.csv, assembly.csv, device.json,
customisation.json (the NLP's record), braces.csv, device_on_arm.png.
"""
from __future__ import annotations

import json
import logging

import numpy as np
import pandas as pd

from exomuscle.core.io import write_table_csv, write_text_atomic
from exomuscle.exo.customisation.problem import Customisation, CustomisationSettings, cut_errors
from exomuscle.exo.customisation.proximity import DISTANCES
from exomuscle.exo.device.architecture import study_device
from exomuscle.exo.device.assembly import check_assembly
from exomuscle.exo.device.definition import Device
from exomuscle.exo.device.dimensions import Alignment, Dimension, dimension_values, initial_dimensions
from exomuscle.exo.device.loop import Loop, brace_wrenches
from exomuscle.exo.device.symbolic import SymbolicDevice
from exomuscle.exo.inputs import load_tasks
from exomuscle.model.symbolic import SymbolicModel

log = logging.getLogger(__name__)
BRACES = ("upper_arm_brace", "forearm_brace", "four_bar")


def subsample(n: int, count: int) -> np.ndarray:
    """`count` frame indices spread evenly over 0..n−1, both ends included (all frames if count ≥ n)."""
    return np.unique(np.linspace(0, n - 1, min(count, n)).round().astype(int))


def customised_dimensions(dims: dict[str, Dimension], values) -> dict[str, Dimension]:
    return {n: Dimension(n, float(v), d.ratio, d.measurement, d.unit, d.description)
            for (n, d), v in zip(dims.items(), values)}


def worst_of_runs(error: np.ndarray, cap: float, picked: np.ndarray) -> np.ndarray:
    """Frames to add to the NLP: in each run of consecutive frames whose error exceeds `cap`, the worst one not
    already picked (a run's frames share one cause, the stretch of the task between two sampled frames)."""
    over = np.flatnonzero(error > cap)
    runs = np.split(over, np.flatnonzero(np.diff(over) > 1) + 1) if over.size else []
    add = []
    for run in runs:
        run = run[~np.isin(run, picked)]
        if run.size:
            add.append(int(run[np.argmax(error[run])]))
    return np.array(add, int)


def penalised_check(custom: Customisation, frame_nlp, loop: Loop, q: np.ndarray, l: np.ndarray) -> dict:
    """Every frame of a task at dimensions l: Newton's exact closure (the assembly report), then Eq. 5.1's
    penalised closure warm-started from it, its terms and each brace's error, and the worst brace error per frame."""
    report = check_assembly(loop, q, keep_going=True)
    q_pen, statuses = np.empty_like(report.q_v), []
    for k in range(len(q)):
        q_pen[k], status = frame_nlp(q[k], l, report.q_v[k], q_pen[k - 1] if k else None)
        statuses.append(status)
    ev = custom.evaluate(q, q_pen, l)
    errors = cut_errors(custom.device, ev["h"])
    worst = np.max([errors[b]["position"] for b in BRACES], axis=0)
    return {"report": report, "q_v": q_pen, "statuses": statuses, "terms": ev, "errors": errors, "worst": worst}


def customise(inputs: dict[str, dict], exo_cfg: dict, lab_up_axis: str, gravity_m_s2: float, out: dict) -> dict:
    """Eq. 5.1 over the subsampled frames of every task together, then every frame checked with the customised
    device: Newton's exact closure (residual, condition, ranges), collisions and distances on it, and the
    penalised closure of Eq. 5.1 at the customised l_E (loop_closure.csv). Where that closure leaves a brace
    error above `brace_error_max_m` on frames the NLP did not see, the worst frame of each such stretch joins the
    NLP and it is solved again from its optimum, up to `refinement_rounds` times: the device is fitted where it
    fails, not only where it was sampled. Writes the outputs named in `out`."""
    model, tasks = load_tasks(inputs, lab_up_axis, gravity_m_s2)
    settings = CustomisationSettings.from_config(exo_cfg["customisation"])
    alignment = Alignment.from_config(exo_cfg.get("alignment"))
    drive = exo_cfg["flexion_drive"]
    user = SymbolicModel(model)
    dims0 = initial_dimensions(model, exo_cfg.get("initial_dimensions_m") or None)
    l0 = np.array(list(dimension_values(dims0).values()))
    custom = Customisation(model, user, settings, alignment, drive)
    frame_nlp = custom.frame_solver()
    loop0 = Loop(SymbolicDevice(study_device(model, dims0, alignment, drive, inertia={}), user))

    picked = {t: subsample(len(d.time), settings.frames_per_task) for t, d in tasks.items()}
    guess = {t: loop0.solve_path(d.q) for t, d in tasks.items()}  # q_v of every frame, where the NLP starts
    l_start, rounds = None, []
    for round_ in range(settings.refinement_rounds + 1):
        result = custom.solve(np.vstack([d.q[picked[t]] for t, d in tasks.items()]),
                              np.vstack([guess[t][picked[t]] for t in tasks]), l0, [len(picked[t]) for t in tasks],
                              l_start=l_start)
        log.info("customisation round %d over %d frames: %s, %d iterations, %.1f s, loop term %.3g, distance term "
                 "%.4g", round_, result["frames"], result["status"], result["iter_count"], result["wall_s"],
                 result["loop_term"], result["distance_term"])
        device = study_device(model, customised_dimensions(dims0, result["l"]), alignment, drive)
        loop = Loop(SymbolicDevice(device, user))
        checks = {t: penalised_check(custom, frame_nlp, loop, d.q, result["l"]) for t, d in tasks.items()}
        added = {t: worst_of_runs(checks[t]["worst"], settings.brace_error_max, picked[t]) for t in tasks}
        rounds.append({"round": round_, "frames": result["frames"], "status": result["status"],
                       "iter_count": result["iter_count"], "wall_s": result["wall_s"],
                       "brace_error_max_mm": 1e3 * max(float(c["worst"].max()) for c in checks.values()),
                       "frames_over_cap": int(sum((c["worst"] > settings.brace_error_max).sum()
                                                  for c in checks.values())),
                       "frames_added": {t: [int(k) for k in a] for t, a in added.items() if a.size}})
        if not any(a.size for a in added.values()) or round_ == settings.refinement_rounds:
            break
        # the NLP's own frames restart from its optimum, the added ones from the exact closure
        solved = np.split(result["q_v"], np.cumsum([len(picked[t]) for t in tasks])[:-1])
        for t, q_v in zip(tasks, solved):
            guess[t] = checks[t]["report"].q_v.copy()
            guess[t][picked[t]] = q_v
            picked[t] = np.union1d(picked[t], added[t])
        l_start = result["l"]
    if not result["success"]:
        log.warning("the customisation did not converge (%s): kept and flagged", result["status"])
    if rounds[-1]["frames_over_cap"]:
        log.warning("after %d rounds, %d frames keep a brace error above %.2f mm (worst %.2f mm): kept and flagged",
                    len(rounds), rounds[-1]["frames_over_cap"], 1e3 * settings.brace_error_max,
                    rounds[-1]["brace_error_max_mm"])
    dims = customised_dimensions(dims0, result["l"])
    device.to_json(out["device"])

    closure_rows, distance_rows, assembly_rows, statuses = [], [], [], []
    for task, data in tasks.items():
        check = checks[task]
        for label, d, report in (("initial", l0, check_assembly(loop0, data.q, keep_going=True)),
                                 ("customised", result["l"], check["report"])):
            ev = custom.evaluate(data.q, report.q_v, d)
            f = report.frames
            assembly_rows.append({"task": task, "dimensions": label, "frames": len(f),
                                  "max_residual": float(f["residual"].max()),
                                  "condition_min": float(f["condition"].min()),
                                  "condition_max": float(f["condition"].max()),
                                  "min_rank": int(f["rank"].min()),
                                  "frames_out_of_range": int((~f["in_range"]).sum()),
                                  "frames_not_closed": int((f["residual"] > 1e-9).sum()),
                                  "yaw_stretch_max": float(ev["stretch"].max()),
                                  "joints_out_of_range": " ".join(sorted({j for s in f["joints_out_of_range"]
                                                                          for j in s.split()})),
                                  "min_gap_mm": 1e3 * float(ev["gaps"].min()),
                                  "colliding_part": custom.gap_labels[int(np.argmin(ev["gaps"].min(axis=0)))]
                                  if ev["gaps"].min() < 0 else "",
                                  "spring_length_min_mm": 1e3 * float(ev["spring_length"].min()),
                                  "spring_length_max_mm": 1e3 * float(ev["spring_length"].max())})
            for k in range(len(data.time)):
                distance_rows.append({"task": task, "frame": k, "time": float(data.time[k]), "dimensions": label,
                                      "closure": "exact", **{f"{n}_mm": 1e3 * float(v)
                                                              for n, v in zip(DISTANCES, ev["d"][k])},
                                      "D_m": float(ev["D"][k])})
        # the penalised closure (Eq. 5.1's q_v) on every frame at the customised dimensions
        statuses += check["statuses"]
        ev, errors = check["terms"], check["errors"]
        in_nlp = np.isin(np.arange(len(data.time)), picked[task])
        for k in range(len(data.time)):
            for brace in BRACES:
                e = errors[brace]
                closure_rows.append({"task": task, "frame": k, "time": float(data.time[k]), "brace": brace,
                                     "error_mm": 1e3 * float(e["position"][k]),
                                     "error_deg": float(np.rad2deg(e["orientation"][k])),
                                     "in_customisation": bool(in_nlp[k])})
            distance_rows.append({"task": task, "frame": k, "time": float(data.time[k]), "dimensions": "customised",
                                  "closure": "penalised", **{f"{n}_mm": 1e3 * float(v)
                                                             for n, v in zip(DISTANCES, ev["d"][k])},
                                  "D_m": float(ev["D"][k])})

    write_table_csv(out["dimensions"], pd.DataFrame(
        [{"name": n, "unit": d.unit, "initial_m": d0.value if d.unit == "m" else np.nan,
          "customised_m": d.value if d.unit == "m" else np.nan,
          "initial_rad": d0.value if d.unit == "rad" else np.nan,
          "customised_rad": d.value if d.unit == "rad" else np.nan,
          "ratio": d0.ratio, "measurement": d0.measurement, "fixed": n in settings.fixed}
         for (n, d0), d in zip(dims0.items(), dims.values())]))
    write_table_csv(out["loop_closure"], pd.DataFrame(closure_rows))
    write_table_csv(out["distances"], pd.DataFrame(distance_rows))
    write_table_csv(out["assembly"], pd.DataFrame(assembly_rows))
    record = {k: v for k, v in result.items() if k not in ("l", "q_v")}
    record["frames_per_task"] = {t: [int(i) for i in idx] for t, idx in picked.items()}
    record["rounds"] = rounds
    record["brace_error_max_mm"] = rounds[-1]["brace_error_max_mm"]
    record["frames_over_cap"] = rounds[-1]["frames_over_cap"]
    record["frame_solves"] = {s: statuses.count(s) for s in sorted(set(statuses))}
    record["settings"] = {"p_loop": settings.p_loop, "p_dist": settings.p_dist, "alpha": list(settings.alpha),
                          "regularisation": settings.regularisation, "fixed": list(settings.fixed),
                          "continuity_joints": list(settings.continuity_joints),
                          "continuity_max_step_rad": settings.continuity_max_step,
                          "brace_error_max_m": settings.brace_error_max,
                          "refinement_rounds": settings.refinement_rounds}
    write_text_atomic(out["record"], json.dumps(record, indent=1) + "\n")
    return record


def braces(device_json: str, inputs: dict[str, dict], lab_up_axis: str, gravity_m_s2: float, out_csv: str) -> pd.DataFrame:
    """The wrench each brace applies to the user along each task (motors off, springs at their defaults: the
    device's weight and inertia only), in the segment's frame at the cut point: the multipliers of loop.py."""
    model, tasks = load_tasks(inputs, lab_up_axis, gravity_m_s2)
    device = Device.from_json(device_json)
    loop = Loop(SymbolicDevice(device, SymbolicModel(model)))
    rows = []
    for task, data in tasks.items():
        state = loop.kinematics(data.q, data.qd, data.qdd)
        forces = loop.device_forces(state, data.gravity)
        for brace, w in brace_wrenches(device, forces["lambda"]).items():
            for k in range(len(data.time)):
                rows.append({"task": task, "frame": k, "time": float(data.time[k]), "brace": brace,
                             "fx_n": w[k, 0], "fy_n": w[k, 1], "fz_n": w[k, 2],
                             "mx_nm": w[k, 3], "my_nm": w[k, 4], "mz_nm": w[k, 5],
                             "force_n": float(np.linalg.norm(w[k, :3])), "moment_nm": float(np.linalg.norm(w[k, 3:]))})
    df = pd.DataFrame(rows)
    write_table_csv(out_csv, df)
    return df


def figure(device_json: str, inputs: dict[str, dict], lab_up_axis: str, gravity_m_s2: float, frames_per_task: int,
           path: str) -> None:
    from exomuscle.exo.customisation.figure import device_on_arm

    model, tasks = load_tasks(inputs, lab_up_axis, gravity_m_s2)
    device_on_arm(model, Device.from_json(device_json), {t: d.q for t, d in tasks.items()}, frames_per_task, path)
