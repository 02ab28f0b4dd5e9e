"""The sizing by selection (Table 5.1, S1 and S2): one spring set for every task, then catalogue motors.

Springs (S1). A trial that frees the springs solves each task on its own, so it has one optimum per task. One set
must serve every task; the selection is conservative: each spring's stiffness (and each gas spring's force) is the
smallest of the tasks' optima, so on no task does the spring push harder than that task's optimum asks, rounded
down to the step a maker sells (`steps`); its rest angle is that of the task whose optimum gave the stiffness,
rounded to the nearest step.

Motors (S2). For each motor slot, over every task of the basis trial: the largest per-task RMS torque and the
path (|ω|, |τ|) at every collocation point. A catalogue model fits when its nominal torque exceeds that RMS by the
margin and its torque-speed line τ_s (1 − |ω|/ω_0) lies above every point of the path by the margin; the lightest
fitting model is chosen (the catalogue has no prices: the maker's lighter X-series models are the cheaper ones),
ties broken by the lower stall torque. A slot no model fits keeps its basis model and is reported.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from exomuscle.exo.device.motors import MotorSpec

SUFFIXES = {"_stiffness": "stiffness", "_rest_angle": "rest_angle", "_force": "force"}


@dataclass(frozen=True)
class SelectionSteps:
    stiffness: float = 0.05   # N·m/rad
    rest_angle: float = np.deg2rad(1.0)  # rad
    force: float = 5.0        # N
    motor_margin: float = 0.0  # fraction: nominal > (1 + margin) RMS, limit ≥ (1 + margin) |τ|

    @classmethod
    def from_config(cls, cfg: Mapping) -> "SelectionSteps":
        known = {"stiffness_step_nm_per_rad", "rest_angle_step_deg", "force_step_n", "motor_margin"}
        if set(cfg) - known:
            raise KeyError(f"exo.sizing.selection: unknown keys {sorted(set(cfg) - known)}; known: {sorted(known)}")
        steps = cls(float(cfg.get("stiffness_step_nm_per_rad", 0.05)),
                    float(np.deg2rad(cfg.get("rest_angle_step_deg", 1.0))), float(cfg.get("force_step_n", 5.0)),
                    float(cfg.get("motor_margin", 0.0)))
        if min(steps.stiffness, steps.rest_angle, steps.force) <= 0 or steps.motor_margin < 0:
            raise ValueError(f"exo.sizing.selection: steps must be positive and the margin non-negative, got {cfg}")
        return steps


def springs_by_name(labels: Mapping[str, float]) -> dict[str, dict[str, float]]:
    """{'elbow_spring_stiffness': k, ...} -> {'elbow_spring': {'stiffness': k, ...}}."""
    out: dict[str, dict[str, float]] = {}
    for label, value in labels.items():
        for suffix, what in SUFFIXES.items():
            if label.endswith(suffix):
                out.setdefault(label[: -len(suffix)], {})[what] = float(value)
                break
        else:
            raise ValueError(f"spring value {label!r} ends in none of {sorted(SUFFIXES)}")
    return out


def select_springs(per_task: Mapping[str, Mapping[str, float]], steps: SelectionSteps) -> dict[str, dict[str, float]]:
    """One spring set from each task's optimal springs ({task: {label: value}}), as the module docstring says."""
    if not per_task:
        raise ValueError("no task results to select springs from")
    named = {task: springs_by_name(v) for task, v in sorted(per_task.items())}
    springs = sorted({s for v in named.values() for s in v})
    out = {}
    for s in springs:
        values = {task: v[s] for task, v in named.items() if s in v}
        if "stiffness" in next(iter(values.values())):
            task = min(values, key=lambda t: (values[t]["stiffness"], t))
            k = np.floor(values[task]["stiffness"] / steps.stiffness + 1e-9) * steps.stiffness
            q0 = np.round(values[task]["rest_angle"] / steps.rest_angle) * steps.rest_angle
            out[s] = {"stiffness": float(max(k, 0.0)), "rest_angle": float(q0), "from_task": task}
        else:
            task = min(values, key=lambda t: (values[t]["force"], t))
            f = np.floor(values[task]["force"] / steps.force + 1e-9) * steps.force
            out[s] = {"force": float(max(f, 0.0)), "from_task": task}
    return out


def motor_demand(tasks: Mapping[str, Mapping]) -> dict[str, dict]:
    """Per motor slot over the tasks of one trial record: the largest RMS torque and the whole |ω|, |τ| path."""
    out: dict[str, dict] = {}
    for task in sorted(tasks):
        for slot, m in tasks[task]["motors"].items():
            d = out.setdefault(slot, {"rms_nm": 0.0, "speed": [], "torque": [], "model": m["model"]})
            d["rms_nm"] = max(d["rms_nm"], float(m["rms_nm"]))
            d["speed"] += list(m["path_speed_rad_s"])
            d["torque"] += list(m["path_torque_nm"])
    return out


def fits(spec: MotorSpec, rms: float, speed, torque, margin: float = 0.0) -> bool:
    """Nominal above the RMS and the torque-speed line above the whole path, both by `margin`."""
    speed, torque = np.asarray(speed, float), np.asarray(torque, float)
    inside = bool(np.all(spec.torque_limit(speed) >= (1 + margin) * torque)) if torque.size else True
    return spec.nominal_torque > (1 + margin) * rms and inside


def select_motors(demand: Mapping[str, Mapping], catalogue: Mapping[str, MotorSpec], margin: float = 0.0
                  ) -> dict[str, dict]:
    """{slot: {model, fits, candidates}}: the lightest fitting model per slot (the basis model if none fits)."""
    out = {}
    for slot, d in sorted(demand.items()):
        fitting = sorted((s for s in catalogue.values() if fits(s, d["rms_nm"], d["speed"], d["torque"], margin)),
                         key=lambda s: (s.mass, s.stall_torque, s.model))
        out[slot] = {"model": fitting[0].model if fitting else d["model"], "fits": bool(fitting),
                     "candidates": [s.model for s in fitting], "demand_rms_nm": d["rms_nm"],
                     "demand_peak_nm": float(max(d["torque"], default=0.0))}
    return out
