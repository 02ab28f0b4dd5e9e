"""Golden baseline of one validation solve (chapter 5's user wearing the device, exo.validation): eating with a spoon
(ES), Crowninshield, rigid braces with the device's kinematics prescribed by the task, at the default settings.

The motion is the default study's ES joint trajectory itself (as tests/golden/test_golden_tasks.py), the device the
study's architecture at its initial dimensions on this subject (the customisation is its own stage and test), with
exo.validation's motors and motor weight; the weights are the default study's ratio-calibrated Crowninshield ones.
Pinned (tests/golden/validation_es.json): the solver's record, the user torque ratio C against the same solve without
the device, each motor's RMS torque, each brace's RMS force and moment, and the prescription's error.
"""
import pytest
from exomuscle.exo.device.architecture import study_device
from exomuscle.exo.device.prescribed import PrescribedDevice
from exomuscle.exo.device.symbolic import SymbolicDevice
from exomuscle.exo.validation.solve import rms, solution_series, user_torque_ratio_pct, with_motors
from exomuscle.ocp.engine import OCP
from exomuscle.ocp.study_models import StudyModel, solver_settings
from golden.baseline import check, tolerance
from golden.test_golden_tasks import DEFAULT_CR_WEIGHTS, config, es_data  # noqa: F401  (fixtures)

EXACT, SOLVER, TORQUE = tolerance(), tolerance(rel=1e-5, abs=1e-9), tolerance(rel=1e-4, abs=1e-6)


@pytest.fixture(scope="module")
def validation(model, es_data, config):
    solver = {k: v for k, v in config["ocp"].items() if k not in ("study_weights", "points_per_job")}
    settings = solver_settings("amm-cr", solver, config["muscles"])
    arm = StudyModel(model, settings)
    reference = OCP(arm.problem(), es_data, settings.transcription()).solve(DEFAULT_CR_WEIGHTS)
    device = with_motors(study_device(model), config["exo"]["validation"]["motors"])
    sdev = SymbolicDevice(device, arm.sym)
    prescribed = PrescribedDevice(sdev)
    ocp = OCP(arm.problem().with_part(prescribed.part()), prescribed.task_data(es_data), settings.transcription())
    sol = ocp.solve({**DEFAULT_CR_WEIGHTS, "p_A": config["exo"]["validation"]["motor_weight"]})
    return arm, reference, ocp, sol, sdev, prescribed


def test_golden_es_crowninshield_validation_with_prescribed_device_kinematics(validation):
    arm, reference, ocp, sol, sdev, prescribed = validation
    assert reference.success and sol.success, (reference.status, sol.status)
    motors, braces = solution_series(ocp, sol, sdev, prescribed=prescribed)
    with_device = arm.muscle_elbow_torque(sol)[0]
    values = {"status": sol.status, "success": sol.success, "iter": sol.iterations,
              "c_pct": user_torque_ratio_pct(with_device, arm.muscle_elbow_torque(reference)[0]),
              "muscle_elbow_torque_rms_nm": rms(with_device),
              **{f"{m.name}_motor_rms_nm": rms(motors[f"{m.name}_motor_torque_nm"]) for m in sdev.device.motors},
              **{f"{b}_force_rms_n": rms(g["force_n"]) for b, g in braces.groupby("brace")},
              **{f"{b}_moment_rms_nm": rms(g["moment_nm"]) for b, g in braces.groupby("brace")},
              "device_load_error_max_pct": prescribed.prescription_error(sol)["device_load_error_max_pct"]}
    tol = {k: EXACT if k in ("status", "success", "iter") else TORQUE if k.endswith(("_nm", "_n")) else SOLVER
           for k in values}
    tol["c_pct"] = tolerance(abs=1e-3)  # C is a ratio of a near-zero RMS: pinned to a thousandth of a point
    check("validation_es", "amm-cr-prescribed", values, tol,
          about="The default study's ES joint trajectory, the study's device at its initial dimensions with "
                "exo.validation's motors, rigid braces with prescribed kinematics, every default of "
                "config/config.yaml, the ratio-calibrated Crowninshield weights and exo.validation.motor_weight.")
    # what the numbers must say whatever their last digits: the device carries the elbow, its weight reaches the braces
    assert values["c_pct"] < 5.0
    assert values["elbow_flexion_motor_rms_nm"] > 0.5
    assert all(values[f"{b}_force_rms_n"] > 1.0 for b in ("upper_arm_brace", "forearm_brace"))
    assert values["device_load_error_max_pct"] < 5.0
