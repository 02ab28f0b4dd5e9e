"""Golden baseline of one validation solve (chapter 5's user wearing the device, exo.validation): eating with a spoon
(ES), Crowninshield, rigid braces with the device's kinematics prescribed by the task, at the default settings.

The motion is the default study's ES joint trajectory itself (as tests/golden/test_golden_tasks.py), the device the
study's architecture at its initial dimensions on this subject (the customisation is its own stage and test), with
exo.validation's motors and motor weight; the weights are the default study's ratio-calibrated Crowninshield ones.
Pinned (tests/golden/validation_es.json): the solver's record, the user torque ratio C against the same solve without
the device, each motor's RMS torque, each brace's RMS force and moment, and the prescription's error; for both ways
the motors enter (exo.validation.motor_torques): `designed`, the default, playing the torques the device was designed
to give on ES (exo.validation.design, with exo.sizing's weights on the validation's grid), and `optimised` with the
muscles at exo.validation.motor_weight.
"""

import pytest
from exomuscle.exo.device.architecture import study_device
from exomuscle.exo.device.motors import load_catalogue
from exomuscle.exo.device.prescribed import PrescribedDevice
from exomuscle.exo.device.symbolic import SymbolicDevice
from exomuscle.exo.validation.design import design_motor_torques, design_settings, play, read_designed_torques
from exomuscle.exo.validation.solve import (
    rms,
    solution_series,
    torque_speed_usage_max,
    user_torque_ratio_pct,
    with_motors,
)
from exomuscle.ocp.engine import OCP
from exomuscle.ocp.study_models import StudyModel, solver_settings
from golden.baseline import check, tolerance
from golden.test_golden_tasks import DEFAULT_CR_WEIGHTS, config, es_data  # noqa: F401  (fixtures)

EXACT, SOLVER, TORQUE = tolerance(), tolerance(rel=1e-5, abs=1e-9), tolerance(rel=1e-4, abs=1e-6)


@pytest.fixture(scope="module")
def setup(model, es_data, config):
    solver = {k: v for k, v in config["ocp"].items() if k not in ("study_weights", "points_per_job")}
    settings = solver_settings("amm-cr", solver, config["muscles"])
    arm = StudyModel(model, settings)
    reference = OCP(arm.problem(), es_data, settings.transcription()).solve(DEFAULT_CR_WEIGHTS)
    device = with_motors(study_device(model), config["exo"]["validation"]["motors"])
    return solver, settings, arm, reference, device, SymbolicDevice(device, arm.sym)


def solve_with_device(setup, es_data, config, designed=None):
    solver, settings, arm, reference, device, sdev = setup
    prescribed = PrescribedDevice(sdev, motor_limits=designed is None)
    ocp = OCP(arm.problem().with_part(prescribed.part()), prescribed.task_data(es_data), settings.transcription())
    if designed is not None:
        play(ocp, designed)
    sol = ocp.solve({**DEFAULT_CR_WEIGHTS, "p_A": config["exo"]["validation"]["motor_weight"]})
    return ocp, sol, prescribed


def figures(setup, ocp, sol, prescribed) -> dict:
    _, _, arm, reference, _, sdev = setup
    motors, braces = solution_series(ocp, sol, sdev, prescribed=prescribed)
    with_device = arm.muscle_elbow_torque(sol)[0]
    return {"status": sol.status, "success": sol.success, "iter": sol.iterations,
            "c_pct": user_torque_ratio_pct(with_device, arm.muscle_elbow_torque(reference)[0]),
            "muscle_elbow_torque_rms_nm": rms(with_device),
            **{f"{m.name}_motor_rms_nm": rms(motors[f"{m.name}_motor_torque_nm"]) for m in sdev.device.motors},
            **{f"{b}_force_rms_n": rms(g["force_n"]) for b, g in braces.groupby("brace")},
            **{f"{b}_moment_rms_nm": rms(g["moment_nm"]) for b, g in braces.groupby("brace")},
            "device_load_error_max_pct": prescribed.prescription_error(sol)["device_load_error_max_pct"]}


def tolerances(values: dict) -> dict:
    tol = {k: EXACT if k in ("status", "success", "iter") else TORQUE if k.endswith(("_nm", "_n")) else SOLVER
           for k in values}
    tol["c_pct"] = tolerance(abs=1e-3)  # C is a ratio of a near-zero RMS: pinned to a thousandth of a point
    return tol


ABOUT = ("The default study's ES joint trajectory, the study's device at its initial dimensions with exo.validation's "
         "motors, rigid braces with prescribed kinematics, every default of config/config.yaml, the ratio-calibrated "
         "Crowninshield weights and exo.validation.motor_weight.")


def assert_the_device_carries_the_elbow(values):
    """What the numbers must say whatever their last digits: the device carries the elbow, its weight reaches the
    braces, the prescription holds."""
    assert values["success"] and values["c_pct"] < 5.0
    assert values["elbow_flexion_motor_rms_nm"] > 0.5
    assert all(values[f"{b}_force_rms_n"] > 1.0 for b in ("upper_arm_brace", "forearm_brace"))
    assert values["device_load_error_max_pct"] < 5.0


def test_golden_es_crowninshield_validation_with_prescribed_device_kinematics(setup, es_data, config):
    ocp, sol, prescribed = solve_with_device(setup, es_data, config)
    assert setup[3].success and sol.success, (setup[3].status, sol.status)
    values = figures(setup, ocp, sol, prescribed)
    check("validation_es", "amm-cr-prescribed", values, tolerances(values), about=ABOUT)
    assert_the_device_carries_the_elbow(values)


def test_golden_es_crowninshield_validation_playing_the_designed_torques(model, setup, es_data, config,
                                                                        tmp_path_factory):
    solver, _, _, _, device, sdev = setup
    folder = tmp_path_factory.mktemp("design")
    catalogue = load_catalogue()
    design = design_motor_torques(model, es_data, device, design_settings(config["exo"]["sizing"], solver, True,
                                                                          "prescribed"), catalogue, "es", folder)
    designed = read_designed_torques(folder, tuple(m.name for m in device.motors))
    ocp, sol, prescribed = solve_with_device(setup, es_data, config, designed)
    values = {"design_status": design["status"], "design_iter": design["iter"],
              **{f"design_{m}_rms_nm": r for m, r in designed.record()["motor_rms_torque_nm"].items()},
              **figures(setup, ocp, sol, prescribed),
              **{f"{m}_usage_max": u for m, u in torque_speed_usage_max(sdev, sol, prescribed=prescribed).items()}}
    tol = {**tolerances(values), "design_status": EXACT, "design_iter": EXACT}
    check("validation_es", "amm-cr-prescribed-designed", values, tol, about=ABOUT)
    assert_the_device_carries_the_elbow(values)
    # the motors give exactly the design's torques, within their torque-speed lines on the device they were designed on
    for m in device.motors:
        assert values[f"{m.name}_motor_rms_nm"] == pytest.approx(values[f"design_{m.name}_rms_nm"], rel=1e-9)
        assert values[f"{m.name}_usage_max"] < 1.01
