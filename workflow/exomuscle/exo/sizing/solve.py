"""The dynamic sizing (Eq. 5.4-5.6): one trial of Table 5.1 solved on each task, and the figures that decide it.

The OCP is the arm-only model (states q, q̇; implicit dynamics; residual joint torques Q_H) with the device part
(exo.device.part): its motor torques Q_A are controls within the catalogue's stall torques and torque-speed lines, and,
when the trial frees them, the springs' k, q0 and F_TGS are one parameter block (time-invariant decision
variables). The objective is p_T T + p_Q Q (Eq. 5.6) plus the device part's small p_A ∫|Q_A|², which only makes
the over-actuated motor torques unique.

A trial that frees the springs solves its tasks together (`shared_springs`, the default): one NLP over every
task's OCP sharing the springs block (ocp.shared), so one spring set serves ES, ZC and AR as in the study. With
`shared_springs: false` each task is solved on its own and has its own optimum; the spring selection
(selection.select_springs) then picks one set for all tasks, conservatively. Trials with fixed springs
solve task by task (nothing couples them).

The device enters either with its kinematics prescribed by the task (`device_kinematics: prescribed`, the default:
exo.device.prescribed, the loop closed once along the identified motion and the device as data channels, the free
springs included) or coupled to the user's in the NLP (`coupled`: exo.device.part, its coordinates, rates and the
loop's multipliers as variables at every point).

RMS values are time RMS over the collocation points (the Radau quadrature), sqrt(∫ x² dt / T), per task and over
the tasks together (Σ ∫ x² dt / Σ T).
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from exomuscle.exo.device.definition import Device
from exomuscle.exo.device.motors import MotorSpec
from exomuscle.exo.device.part import SpringBounds, device_part, spring_labels
from exomuscle.exo.device.prescribed import VELOCITY_CHANNEL, PrescribedDevice
from exomuscle.exo.device.symbolic import SymbolicDevice
from exomuscle.exo.sizing.design import Trial
from exomuscle.exo.sizing.trial_device import trial_device
from exomuscle.model.definition import Model
from exomuscle.model.symbolic import SymbolicModel
from exomuscle.ocp.engine import OCP, Solution
from exomuscle.ocp.shared import SharedParameters
from exomuscle.ocp.study_models import OCPSettings, StudyModel
from exomuscle.ocp.task_data import TaskData

WEIGHTS = ("p_T", "p_Q", "p_A")
DEVICE_KINEMATICS = ("prescribed", "coupled")
# How far a motor's torque-speed usage may exceed 1 and still count as inside its line (IPOPT's tolerance on the
# path constraint |τ| + τ_s |ω| / ω_0 ≤ τ_s, relative).
LIMIT_TOLERANCE = 1e-6


@dataclass(frozen=True)
class SizingSettings:
    """The config's exo.sizing, less the design: the weights, the grid, IPOPT's options and the springs' bounds."""

    weights: Mapping[str, float] = field(default_factory=lambda: {"p_T": 6.3e3, "p_Q": 1.6e-5, "p_A": 1e-9})
    n_intervals: int = 20
    ipopt: Mapping = field(default_factory=dict)
    spring_bounds: SpringBounds = SpringBounds()
    codegen: bool = True
    shared_springs: bool = True
    torque_weights: Mapping[str, float] = field(default_factory=dict)  # β per coordinate in Q (empty: Eq. 4.5's 1)
    device_kinematics: str = "prescribed"  # or "coupled" (the module's docstring)

    @classmethod
    def from_config(cls, cfg: Mapping) -> "SizingSettings":
        weights = dict(cfg.get("weights", {}))
        missing = [w for w in WEIGHTS if w not in weights]
        if missing:
            raise KeyError(f"exo.sizing.weights: missing {missing} (need {list(WEIGHTS)})")
        if set(weights) - set(WEIGHTS):
            raise KeyError(f"exo.sizing.weights: unknown {sorted(set(weights) - set(WEIGHTS))}; known {list(WEIGHTS)}")
        if int(cfg.get("n_intervals", 20)) < 1:
            raise ValueError(f"exo.sizing.n_intervals must be at least 1, got {cfg.get('n_intervals')}")
        kinematics = cfg.get("device_kinematics", cls.device_kinematics)
        if kinematics not in DEVICE_KINEMATICS:
            raise ValueError(f"exo.sizing.device_kinematics: {kinematics!r} is not one of {DEVICE_KINEMATICS}")
        return cls({k: float(v) for k, v in weights.items()}, int(cfg.get("n_intervals", 20)),
                   dict(cfg.get("ipopt", {})), SpringBounds.from_config(cfg.get("spring_bounds", {})),
                   bool(cfg.get("codegen", True)), bool(cfg.get("shared_springs", True)),
                   {k: float(v) for k, v in cfg.get("torque_weights", {}).items()}, kinematics)

    def ocp_settings(self) -> OCPSettings:
        return OCPSettings(model="aom", n_intervals=self.n_intervals, ipopt=dict(self.ipopt), codegen=self.codegen,
                           torque_weights=dict(self.torque_weights))


def time_rms(values: np.ndarray, quadrature: np.ndarray) -> np.ndarray:
    """(k, P) values at the collocation points -> (k,) sqrt(∫ x² dt / T) with the Radau weights."""
    return np.sqrt(np.asarray(values, float) ** 2 @ quadrature / quadrature.sum())


def build_task_ocp(model: Model, data: TaskData, device: Device, settings: SizingSettings, free_springs: bool,
                   catalogue: Mapping[str, MotorSpec], user: SymbolicModel | None = None) -> OCP:
    """One trial's OCP on one task: the AOM with the device part (springs free or fixed at the device's), its
    kinematics prescribed or coupled (settings.device_kinematics)."""
    ocp_settings = settings.ocp_settings()
    arm = StudyModel(model, ocp_settings)
    sdev = SymbolicDevice(device, user or arm.sym)
    bounds = settings.spring_bounds if free_springs else None
    if settings.device_kinematics == "prescribed":
        prescribed = PrescribedDevice(sdev, catalogue=catalogue, spring_bounds=bounds)
        part, data = prescribed.part(), prescribed.task_data(data)
    else:
        part = device_part(sdev, catalogue=catalogue, spring_bounds=bounds)
    return OCP(arm.problem().with_part(part, name=f"aom+{device.name}"), data, ocp_settings.transcription())


def solve_task(model: Model, data: TaskData, device: Device, settings: SizingSettings, free_springs: bool,
               catalogue: Mapping[str, MotorSpec], user: SymbolicModel | None = None) -> tuple[OCP, Solution]:
    ocp = build_task_ocp(model, data, device, settings, free_springs, catalogue, user)
    return ocp, ocp.solve(weights_of(ocp, settings))


def weights_of(ocp: OCP, settings: SizingSettings) -> dict[str, float]:
    """The sizing's weights the problem has terms for (a device without motors has no p_A)."""
    return {k: v for k, v in settings.weights.items() if k in ocp.weight_names}


def task_figures(ocp: OCP, sol: Solution, device: Device, catalogue: Mapping[str, MotorSpec]) -> dict:
    """What decides a trial on one task: the user's RMS torques, each motor's RMS, peak and torque-speed usage
    (max of (|τ| + τ_s |ω| / ω_0) / τ_s: at most 1 inside the line), its path, the springs, the solver's status."""
    wq = ocp.grid.quadrature
    traj = sol.trajectory
    names = list(ocp.problem.coordinates)
    user = traj.controls_at_points("Q_H")
    out = {"status": sol.status, "success": sol.success, "iterations": sol.iterations, "wall_s": sol.wall_s,
           "duration_s": float(wq.sum()), "objective": dict(sol.terms),
           "user_rms_nm": dict(zip(names, time_rms(user, wq).tolist())),
           "user_sq_integral": dict(zip(names, (user**2 @ wq).tolist())),
           "unworn_rms_nm": dict(zip(names, time_rms(ocp.sample["tau"].T, wq).tolist())), "motors": {}}
    labels = spring_labels(device)
    values = traj.parameters["springs"][:, 0] if "springs" in traj.parameters else np.r_[
        [s.stiffness for s in device.torsion_springs], [s.rest_angle for s in device.torsion_springs],
        [s.force for s in device.tension_springs]]
    out["springs"] = dict(zip(labels, np.asarray(values, float).tolist()))
    if device.motors:
        tau = traj.controls_at_points("Q_A")
        joints = [device.joint_index(m.joint) for m in device.motors]
        omega = (traj.points["qd_E"] if "qd_E" in traj.points else np.asarray(ocp.sample[VELOCITY_CHANNEL]).T)[joints]
        for i, m in enumerate(device.motors):
            spec = catalogue[m.catalogue_model]
            usage = (np.abs(tau[i]) + spec.stall_torque * np.abs(omega[i]) / spec.no_load_speed) / spec.stall_torque
            out["motors"][m.name] = {"model": m.catalogue_model, "rms_nm": float(time_rms(tau[i:i + 1], wq)[0]),
                                     "sq_integral": float(tau[i] ** 2 @ wq),
                                     "peak_nm": float(np.abs(tau[i]).max()), "peak_usage": float(usage.max()),
                                     "nominal_nm": spec.nominal_torque, "stall_nm": spec.stall_torque,
                                     "path_speed_rad_s": np.abs(omega[i]).tolist(),
                                     "path_torque_nm": np.abs(tau[i]).tolist()}
    return out


def trial_springs(trial: Trial, device: Device, selected: Mapping[str, Mapping[str, float]] | None) -> dict:
    """{spring: values} the trial mounts: the selected values, or the device's defaults as the free springs'
    initial guess."""
    out = {}
    for s in device.torsion_springs:
        if s.name in trial.springs:
            v = (selected or {}).get(s.name, {})
            out[s.name] = (v.get("stiffness", s.stiffness), v.get("rest_angle", s.rest_angle))
    for s in device.tension_springs:
        if s.name in trial.springs:
            out[s.name] = ((selected or {}).get(s.name, {}).get("force", s.force),)
    return out


def solve_trial(model: Model, tasks: Mapping[str, TaskData], base: Device, trial: Trial, motors: Mapping[str, str],
                settings: SizingSettings, catalogue: Mapping[str, MotorSpec],
                selected_springs: Mapping[str, Mapping[str, float]] | None = None) -> dict:
    """The trial on every task: its record (motors, springs, device mass, per-task figures). `motors` and
    `selected_springs` are the trial's own or its selection's; springs are free unless selected."""
    device = trial_device(base, model, motors, catalogue, trial_springs(trial, base, selected_springs))
    free = bool(trial.springs) and selected_springs is None
    shared = free and settings.shared_springs and len(tasks) > 1
    user = SymbolicModel(model)
    record = {"trial": trial.name, "select": trial.select, "basis": trial.basis, "motors": dict(motors),
              "springs_mounted": list(trial.springs), "springs_free": free, "springs_shared": shared,
              "selected_springs": {k: dict(v) for k, v in (selected_springs or {}).items()},
              "device_mass_kg": device.mass,
              "motor_mass_kg": float(sum(catalogue[m].mass for m in motors.values())), "tasks": {}}
    names = sorted(tasks)
    if shared:
        ocps = [build_task_ocp(model, tasks[t], device, settings, True, catalogue, user) for t in names]
        sols = SharedParameters(ocps).solve(weights_of(ocps[0], settings))
        for t, ocp, sol in zip(names, ocps, sols):
            record["tasks"][t] = task_figures(ocp, sol, device, catalogue)
        return record
    for task in names:
        ocp, sol = solve_task(model, tasks[task], device, settings, free, catalogue, user)
        record["tasks"][task] = task_figures(ocp, sol, device, catalogue)
    return record
