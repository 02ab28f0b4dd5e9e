"""The exoskeleton's validation (chapter 5.2-5.3): the user wearing the customised device, with muscles.

- Table 5.2 needs no muscles: the user's torques from inverse dynamics without the device (the arm alone) and with
  it (the arm plus Bᵀ ID_e, the device's weight and inertia carried by the user, motors and springs off).
- Table 5.3: the arm-and-muscles OCP of a functional task with the device as one more part (exo.device.part), at the
  calibrated weights. The motors play the torques the device was designed to give (exo.validation.design, the
  default `designed`), or, `optimised`, are controls within their limits priced by p_A ∫|Q_A|² (a small weight: the
  study's cost has no motor term; see config/README.md, exo.validation). The user torque ratio
  C = RMS(Q_M,exo) / RMS(Q_M,ref) · 100 (Eq. 5.7) compares the muscles' elbow torque with the device to the
  functional-task solve's without it.
- Beside the study: the brace interaction wrenches along the task (−λ of each body cut) and the spurious torques
  the forearm motors put on the user's coordinates other than the one each assists (Bᵀ S τ off it), the
  misalignment's signature.
"""
from __future__ import annotations

import dataclasses
import logging
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from exomuscle.core.io import write_table_csv
from exomuscle.exo.device.architecture import STUDY_MOTORS
from exomuscle.exo.device.compliant import BUSHING, RIGID, Bushing, CompliantBraces, rotation_deg
from exomuscle.exo.device.definition import Device
from exomuscle.exo.device.loop import Loop, brace_wrenches
from exomuscle.exo.device.motors import load_catalogue
from exomuscle.exo.device.part import Motors, device_part
from exomuscle.exo.device.prescribed import PrescribedDevice
from exomuscle.exo.device.symbolic import SymbolicDevice
from exomuscle.exo.validation.design import play, read_designed_torques
from exomuscle.model.definition import Model
from exomuscle.muscles.cocontraction import cocontraction
from exomuscle.muscles.definition import MUSCLES
from exomuscle.muscles.moments import moments_about
from exomuscle.ocp.engine import OCP
from exomuscle.ocp.results import acting_controls, control_table, state_table, write_solve
from exomuscle.ocp.strategies import best_of
from exomuscle.ocp.study_models import ELBOW, StudyModel, solver_settings
from exomuscle.ocp.task_data import TaskData

log = logging.getLogger(__name__)
ELBOW_MOTOR = "elbow_flexion"
# the device motors that assist one user coordinate each (motor name -> coordinate)
ASSISTED = {"elbow_flexion": "elbow_flexion", "pro_sup": "pro_sup"}
SOLUTION = "solution.npz"  # a compliant solve's primal-dual solution, the cross-starts' start


def write_solution(path: Path, sol) -> None:
    """A solve's primal-dual solution (x, lam_x, lam_g; NLP units), the start another solve can be warm-started from."""
    with open(path, "wb") as f:
        np.savez(f, **sol.primal_dual)


def read_solution(path: str | Path) -> dict[str, np.ndarray]:
    """write_solution's file read back, or an error naming it."""
    try:
        with np.load(path) as data:
            return {k: data[k] for k in ("x", "lam_x", "lam_g")}
    except (OSError, KeyError, ValueError) as err:
        raise ValueError(f"{path}: not a solution written by a compliant solve (x, lam_x, lam_g): {err}") from err


def rms(x) -> float:
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x**2)))


def user_torque_ratio_pct(with_device, without_device) -> float:
    """C (Eq. 5.7, %): RMS of the muscles' elbow torque with the device over its RMS without."""
    ref = rms(without_device)
    if not ref > 0:
        raise ValueError("user torque ratio: the reference (no-device) torque has zero RMS")
    return 100.0 * rms(with_device) / ref


def with_motors(device: Device, motors: Mapping[str, str], catalogue=None) -> Device:
    """The device with the catalogue models `motors` names (motor name -> model); unnamed motors keep theirs, and a
    study motor the device lacks (the direct flexion drive's rear crank) is passed over."""
    catalogue = catalogue or load_catalogue()
    names = [m.name for m in device.motors]
    unknown = sorted(set(motors) - set(names) - set(STUDY_MOTORS))  # the direct drive has no rear flexion motor
    if unknown:
        raise ValueError(f"exo.validation.motors: {', '.join(unknown)} not a motor of the device "
                         f"(its motors: {', '.join(names)})")
    missing = sorted({v for v in motors.values() if v not in catalogue})
    if missing:
        raise ValueError(f"exo.validation.motors: {', '.join(missing)} not in resources/exo/motors.csv "
                         f"({', '.join(sorted(catalogue))})")
    return dataclasses.replace(device, motors=tuple(dataclasses.replace(m, catalogue_model=motors.get(m.name,
                                                                                                   m.catalogue_model))
                                                    for m in device.motors))


def load_task(inputs: dict, lab_up_axis: str, gravity_m_s2: float) -> tuple[Model, TaskData]:
    model = Model.from_json(inputs["model"])
    return model, TaskData.from_files(inputs["kinematics"], inputs["torques"], inputs["thorax"],
                                      model.coordinate_names, lab_up_axis, gravity_m_s2)


def inverse_dynamics_with_device(loop: Loop, data: TaskData) -> pd.DataFrame:
    """time, and per user coordinate its torque from inverse dynamics without (`<coord>_without_nm`) and with the
    device (`<coord>_with_nm` = ID + Bᵀ ID_e: motors and springs off), at the task's frames."""
    state = loop.kinematics(data.q, data.qd, data.qdd)
    required = loop.device_forces(state, data.gravity)["required"]
    out = {"time": data.time}
    for j, name in enumerate(data.names):
        out[f"{name}_without_nm"] = data.tau[:, j]
        out[f"{name}_with_nm"] = data.tau[:, j] + required[:, j]
    return pd.DataFrame(out)


def inverse_dynamics_table(inputs: dict, device_json: str, lab_up_axis: str, gravity_m_s2: float,
                           out_csv: str) -> pd.DataFrame:
    """Table 5.2's series of one task, written to out_csv."""
    model, data = load_task(inputs, lab_up_axis, gravity_m_s2)
    from exomuscle.model.symbolic import SymbolicModel

    loop = Loop(SymbolicDevice(Device.from_json(device_json), SymbolicModel(model)))
    table = inverse_dynamics_with_device(loop, data)
    write_table_csv(out_csv, table)
    return table


DEVICE_KINEMATICS = ("prescribed", "coupled")


def build(inputs: dict, device: Device, cost: str, solver_cfg: dict, muscles_cfg: dict, lab_up_axis: str,
          gravity_m_s2: float, codegen: bool = True, bushing: Bushing | None = None, kinematics: str = "coupled",
          motor_limits: bool = True) -> tuple[OCP, StudyModel, SymbolicDevice, CompliantBraces | None,
                                               PrescribedDevice | None]:
    """The AMM OCP of one task and cost with the device attached, and what built it: with rigid braces the device's
    kinematics `prescribed` by the task (exo.device.prescribed, returned last) or `coupled` to the user's in the NLP
    (exo.device.part); with `bushing`, compliant braces (exo.device.compliant, returned fourth), always coupled.
    `codegen` False evaluates the point functions in CasADi's virtual machine instead of compiling them;
    `motor_limits` False leaves out the motors' torque-speed lines (for designed torques: exo.validation.design)."""
    if kinematics not in DEVICE_KINEMATICS:
        raise ValueError(f"exo.validation.device_kinematics: {kinematics!r} is not one of {DEVICE_KINEMATICS}")
    model, data = load_task(inputs, lab_up_axis, gravity_m_s2)
    settings = dataclasses.replace(solver_settings(f"amm-{cost}", solver_cfg, muscles_cfg), codegen=codegen)
    arm = StudyModel(model, settings)
    sdev = SymbolicDevice(device, arm.sym)
    compliant = prescribed = None
    if bushing is not None:
        compliant = CompliantBraces(sdev, bushing)
        part = compliant.part(velocity_bound=settings.velocity_bound, motor_limits=motor_limits)
    elif kinematics == "prescribed":
        prescribed = PrescribedDevice(sdev, motor_limits=motor_limits)
        part, data = prescribed.part(), prescribed.task_data(data)
    else:
        part = device_part(sdev, velocity_bound=settings.velocity_bound, motor_limits=motor_limits)
    ocp = OCP(arm.problem().with_part(part, name=f"amm-{cost}+exoskeleton"), data, settings.transcription())
    return ocp, arm, sdev, compliant, prescribed


def motor_on_user(sdev: SymbolicDevice, q_u: np.ndarray, q_v: np.ndarray, torque: np.ndarray,
                  motor: str = ELBOW_MOTOR) -> np.ndarray:
    """(N, n_u): the generalised force one motor's torque puts on the user's coordinates, Bᵀ S_motor τ with
    B = −h_v⁻¹ h_u at each (q_u, q_v) (q_u (N, n_u), q_v (N, n_v), torque (N,)). Aligned with an anatomical axis, it
    acts on that coordinate alone; what it puts on the others is the misalignment's spurious torque."""
    k = [m.name for m in sdev.device.motors].index(motor)
    s_motor = sdev.motor_selection[:, k]
    out = np.empty((len(q_u), sdev.n_u))
    for i in range(len(q_u)):
        _, h_u, h_v = (np.asarray(x) for x in sdev.loop_jacobians(q_u[i], q_v[i]))
        out[i] = -(h_u.T @ np.linalg.solve(h_v.T, s_motor)) * torque[i]
    return out


def spurious_torques(sdev: SymbolicDevice, q_u: np.ndarray, q_v: np.ndarray, tau: np.ndarray,
                     names) -> np.ndarray:
    """(N, n_u): what the forearm motors (ASSISTED: the elbow and pro-sup motors, each assisting one user
    coordinate) put on the user's coordinates other than the one each assists; tau (N, n_motors). Zero on an
    aligned device (each maps one to one on its coordinate); a misaligned elbow axis makes the pro-sup motor load
    the elbow. The shoulder motors are left out: no single anatomical coordinate is theirs."""
    motors = [m.name for m in sdev.device.motors]
    out = np.zeros((len(q_u), sdev.n_u))
    for motor, coordinate in ASSISTED.items():
        if motor not in motors:
            continue
        on_user = motor_on_user(sdev, q_u, q_v, tau[:, motors.index(motor)], motor)
        on_user[:, list(names).index(coordinate)] = 0.0
        out += on_user
    return out


def solution_series(ocp: OCP, sol, sdev: SymbolicDevice, compliant: CompliantBraces | None = None,
                    prescribed: PrescribedDevice | None = None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """At the collocation points of a solve: (time, each motor's torque, the elbow motor's generalised force on
    every user coordinate Bᵀ S_elbow τ_elbow (`<coord>_elbow_motor_nm`) and the forearm motors' spurious torques
    (`<coord>_spurious_nm`, spurious_torques); the brace wrenches applied to the user, in the segment's frame, long
    form as exo.customisation.stage.braces writes them: −(λ_I − λ_A) of each body cut, or with compliant braces the
    bushings' K δ (no damping: exo.device.compliant.Bushing), with their deflection). With bushings, Bᵀ S τ is the
    motors' quasi-static transmission: what a massless device in equilibrium on its braces would put on the user
    (h_vᵀ w = S τ). With the device's kinematics prescribed, its coordinates and the brace wrenches are those of the
    loop closed again on the solved motion (PrescribedDevice.solved_state), with the solved motor torques."""
    device = sdev.device
    traj = sol.trajectory
    t = ocp.grid.t_points
    q = traj.points["q"].T
    tau = traj.controls_at_points("Q_A").T
    if prescribed is not None:
        state = prescribed.solved_state(sol)
        q_e = state.q_v
    else:
        q_e = traj.points["q_E"].T if compliant is None else compliant.device_coordinates(sol)
    k = [m.name for m in device.motors].index(ELBOW_MOTOR)
    names = ocp.problem.coordinates
    on_user = motor_on_user(sdev, q, q_e, tau[:, k], ELBOW_MOTOR)
    spurious = spurious_torques(sdev, q, q_e, tau, names)
    motors = pd.DataFrame({"time": t, **{f"{m.name}_motor_torque_nm": tau[:, j] for j, m in enumerate(device.motors)},
                           **{f"{n}_elbow_motor_nm": on_user[:, j] for j, n in enumerate(names)},
                           **{f"{n}_spurious_nm": spurious[:, j] for j, n in enumerate(names)}})
    if prescribed is not None:
        forces = prescribed.loop.device_forces(state, ocp.sample["gravity"], tau, prescribed.springs)
        wrenches, deflections = brace_wrenches(device, forces["lambda"]), {}
    elif compliant is None:
        wrenches = brace_wrenches(device, (traj.points["lambda_I"] - traj.points["lambda_A"]).T)
        deflections = {}
    else:
        stacked, delta = compliant.wrenches(sol)
        wrenches, deflections = compliant.by_brace(stacked), compliant.by_brace(delta)
    rows = []
    for brace, w in wrenches.items():
        for i in range(len(t)):
            row = {"time": float(t[i]), "brace": brace, "fx_n": w[i, 0], "fy_n": w[i, 1], "fz_n": w[i, 2],
                   "mx_nm": w[i, 3], "my_nm": w[i, 4], "mz_nm": w[i, 5],
                   "force_n": float(np.linalg.norm(w[i, :3])), "moment_nm": float(np.linalg.norm(w[i, 3:]))}
            if brace in deflections:
                d = deflections[brace][i]
                row.update({"deflection_mm": float(1e3 * np.linalg.norm(d[:3])),
                            "rotation_deg": float(rotation_deg(d[3:])[0])})
            rows.append(row)
    return motors, pd.DataFrame(rows)


def device_joint_velocities(sol, compliant: CompliantBraces | None = None,
                            prescribed: PrescribedDevice | None = None) -> np.ndarray:
    """(P, n_v): every device coordinate's velocity at the collocation points of a solve."""
    traj = sol.trajectory
    if prescribed is not None:
        return prescribed.solved_state(sol).qd_v
    if compliant is not None:
        return (compliant.T @ traj.points["qd_E"]).T
    return traj.points["qd_E"].T


def torque_speed_usage_max(sdev: SymbolicDevice, sol, compliant: CompliantBraces | None = None,
                           prescribed: PrescribedDevice | None = None) -> dict[str, float]:
    """Per motor, the largest (|τ| + τ_s |ω| / ω_0) / τ_s over the task: above 1 where its torque-speed line cannot
    give the torque it was asked for (designed torques played on another device or motion)."""
    if not sdev.device.motors:
        return {}
    usage = Motors(sdev).torque_speed_usage(sol.trajectory.controls_at_points("Q_A"),
                                            device_joint_velocities(sol, compliant, prescribed).T)
    return {m.name: float(u) for m, u in zip(sdev.device.motors, usage.max(axis=1))}


def spurious_torque_rms_nm(motors: pd.DataFrame, names) -> float:
    """RMS over the task of the norm of the forearm motors' spurious torques (motors.csv's `<coord>_spurious_nm`)."""
    return rms(np.linalg.norm(motors[[f"{n}_spurious_nm" for n in names]].to_numpy(), axis=1))


def solve_validation(inputs: dict, device: Device, task: str, cost: str, solver_cfg: dict, muscles_cfg: dict,
                     lab_up_axis: str, gravity_m_s2: float, weights: dict[str, float], weights_source: str,
                     motor_weight: float, out_dir: str, codegen: bool = True, bushing: Bushing | None = None,
                     starts: Mapping[str, str] | None = None, kinematics: str = "coupled",
                     designed: str | Path | None = None) -> dict:
    """One validation solve: the OCP stage's files, elbow_moments.csv (each muscle's d·F about the elbow, at the
    state times), motors.csv and braces.csv (solution_series), and in stats.json the validation's numbers. A solve
    that does not converge keeps every output, flagged (success false, IPOPT's status). `bushing`: compliant braces
    (exo.device.compliant) in place of the rigid body cuts, solved from the rigid braces' solution of the same problem
    through exo.bushing's continuation (CompliantBraces.solve; stats.json's started_from records every solve), and its
    primal-dual solution kept in solution.npz. `starts` (label -> another compliant solve's solution.npz): the
    cross-starts instead (ocp.strategies.best_of), the best of one solve from each. `kinematics`: rigid braces with
    the device's kinematics prescribed by the task or coupled (build); the rigid start of compliant braces is coupled,
    as their blocks are. `designed` (a folder of exo.validation.design): the motors play its torques, in every solve
    of this validation, instead of being optimised; stats.json then gives the design's status and each motor's largest
    torque-speed usage on this device."""
    played = read_designed_torques(designed, tuple(m.name for m in device.motors)) if designed else None
    ocp, arm, sdev, compliant, prescribed = build(inputs, device, cost, solver_cfg, muscles_cfg, lab_up_axis,
                                                  gravity_m_s2, codegen, bushing, kinematics, played is None)
    if played is not None:
        play(ocp, played)
        if not played.success:
            log.warning("%s %s: the motors play a design that did not converge (%s, %s)", task, cost, played.status,
                        played.source)
    weights = {**weights, "p_A": motor_weight}
    started = None
    if starts:
        if compliant is None:
            raise ValueError("cross-starts are for compliant braces: give the bushing too")
        # with soft braces the objective is flat across force sharings, so one start lands in one of several optima;
        # the best of the neighbours' solutions is the best optimum found for this problem, so that a point's C can
        # be read as its offset's effect
        sol, kept, tried = best_of(ocp, weights, {label: read_solution(path) for label, path in starts.items()},
                                   compliant.stiffness())
        started = {"from": "cross-starts", "kept": kept, "starts": tried}
        for record in tried:
            log.info("%s %s: from %s: %s, %d iterations, objective %.8g", task, cost, record["start"],
                     record["status"], record["iterations"], record["objective"])
        log.info("%s %s: kept the solve from %s", task, cost, kept)
    elif compliant is not None:  # from the rigid braces' solution (CompliantBraces.warm_start says why)
        rigid_ocp = build(inputs, device, cost, solver_cfg, muscles_cfg, lab_up_axis, gravity_m_s2, codegen,
                          motor_limits=played is None)[0]
        if played is not None:
            play(rigid_ocp, played)
        rigid = rigid_ocp.solve(weights)
        started = {"from": "rigid braces", "status": rigid.status, "iterations": rigid.iterations,
                   "wall_s": rigid.wall_s, "used": rigid.success}
        log.info("%s %s: the rigid braces' solve to start from: %s, %d iterations", task, cost, rigid.status,
                 rigid.iterations)
        sol, steps = compliant.solve(ocp, weights, rigid)
        started["continuation"] = steps
        for step in steps:
            log.info("%s %s: bushings ×%g: %s, %d iterations, %.1f s", task, cost, step["stiffness_factor"],
                     step["status"], step["iterations"], step["wall_s"])
    else:
        sol = ocp.solve(weights)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    states, controls = state_table(ocp, sol), control_table(ocp, sol)
    forces = acting_controls(states, controls, list(MUSCLES))
    moments = moments_about(arm.model, muscles_cfg, states, forces)
    write_table_csv(out / "elbow_moments.csv", moments)
    motors, braces = solution_series(ocp, sol, sdev, compliant, prescribed)
    write_table_csv(out / "motors.csv", motors)
    write_table_csv(out / "braces.csv", braces)
    by_brace = braces.groupby("brace")
    extra = {"variant": f"amm-{cost}", "weights_source": weights_source,
             "braces": BUSHING if compliant else RIGID, "bushing": dataclasses.asdict(bushing) if compliant else None,
             "device_kinematics": "coupled" if prescribed is None else "prescribed",
             "prescription_error": None if prescribed is None else prescribed.prescription_error(sol),
             "started_from": started, "cocontraction": cocontraction(moments, forces),
             "motor_torques": "optimised" if played is None else "designed",
             "motor_design": None if played is None else played.record(),
             "motor_torque_speed_usage_max": torque_speed_usage_max(sdev, sol, compliant, prescribed),
             "device_motors": {m.name: m.catalogue_model for m in device.motors},
             "muscle_elbow_torque_rms_nm": rms(moments["net"]),
             "elbow_motor_torque_rms_nm": rms(motors[f"{ELBOW_MOTOR}_motor_torque_nm"]),
             "spurious_torque_rms_nm": spurious_torque_rms_nm(motors, ocp.problem.coordinates),
             "brace_force_rms_n": {b: rms(g["force_n"]) for b, g in by_brace},
             "brace_moment_rms_nm": {b: rms(g["moment_nm"]) for b, g in by_brace}}
    record = write_solve(ocp, sol, out, task, extra)
    if compliant is not None:
        write_solution(out / SOLUTION, sol)
    log.info("%s %s with the device: %s, %d iterations, %.1f s, muscles' elbow torque RMS %.3f N·m, elbow motor "
             "%.3f N·m", task, cost, record["status"], record["iter"], record["wall_s"],
             extra["muscle_elbow_torque_rms_nm"], extra["elbow_motor_torque_rms_nm"])
    if not record["success"]:
        log.warning("%s %s with the device did not converge (%s): kept and flagged", task, cost, record["status"])
    return record
