"""The validation's designed motor torques (exo.validation.design): the torque-speed usage of hand-computed motors, a
design played on its own device (the motors give exactly the design's torques, and they relieve the elbow muscles,
which is what the device was designed for), and a design solved on another grid refused."""
import dataclasses

import numpy as np
import pytest
from exo_fixtures import study  # noqa: F401  (fixture)
from exomuscle.exo.device.motors import MotorSpec
from exomuscle.exo.device.part import Motors
from exomuscle.exo.device.prescribed import PrescribedDevice
from exomuscle.exo.sizing.solve import SizingSettings
from exomuscle.exo.validation.design import design_motor_torques, play, read_designed_torques
from exomuscle.ocp.engine import OCP
from exomuscle.ocp.study_models import OCPSettings, StudyModel

CR_WEIGHTS = {"p_T": 7.3e3, "p_Q": 1.5e-5, "p_Mu": 8.9e-9}  # Table 4.13's Crowninshield weights


def unlimited(device) -> dict:
    """100 N·m, 100 rad/s for every motor model of the device: the design is not held back by the catalogue's lines."""
    return {m.catalogue_model: MotorSpec(m.catalogue_model, 100.0, 100.0, 12.0, 0.1, 1.0, 50.0) for m in device.motors}


def test_the_torque_speed_usage_of_hand_computed_motors(study):
    device, sdev, _ = study
    # stall 2 N·m, no-load speed 4 rad/s: usage (|τ| + 2 |ω| / 4) / 2
    catalogue = {m.catalogue_model: MotorSpec(m.catalogue_model, 2.0, 4.0, 12.0, 0.1, 1.0, 1.0)
                 for m in device.motors}
    motors = Motors(sdev, catalogue)
    velocities = np.zeros((sdev.n_v, 2))
    velocities[motors.rows, 0], velocities[motors.rows, 1] = 2.0, -1.0
    torques = np.tile([[1.0, -0.5]], (len(device.motors), 1))
    np.testing.assert_allclose(motors.torque_speed_usage(torques, velocities), [[1.0, 0.5]] * len(device.motors),
                               rtol=1e-12)
    assert Motors(sdev, catalogue, limits=False).constraints(lambda pt: None) == ()


@pytest.fixture(scope="module")
def design(study, model, efe_data, tmp_path_factory):
    device, _, _ = study
    settings = SizingSettings(weights={"p_T": 6.3e3, "p_Q": 1.6e-5, "p_A": 1e-9}, n_intervals=4, codegen=False,
                              ipopt={"tol": 1e-8})
    folder = tmp_path_factory.mktemp("design")
    record = design_motor_torques(model, efe_data, device, settings, unlimited(device), "efe", folder)
    return record, read_designed_torques(folder, tuple(m.name for m in device.motors))


def amm_with_device(study, model, efe_data, n_intervals=4):
    device, sdev, _ = study
    settings = OCPSettings(model="amm", cost="cr", n_intervals=n_intervals, codegen=False, ipopt={"tol": 1e-8})
    arm = StudyModel(model, settings)
    prescribed = PrescribedDevice(sdev, catalogue=unlimited(device), motor_limits=False)
    ocp = OCP(arm.problem().with_part(prescribed.part()), prescribed.task_data(efe_data), settings.transcription())
    return arm, ocp


def test_a_design_played_on_its_own_device_relieves_the_elbow_muscles(study, model, efe_data, design):
    record, designed = design
    assert record["success"] and designed.success and designed.torques.shape == (len(study[0].motors), 12)
    arm, ocp = amm_with_device(study, model, efe_data)
    play(ocp, designed)
    played = ocp.solve({**CR_WEIGHTS, "p_A": 1e-6})
    alone = OCP(arm.problem(), efe_data, dataclasses.replace(arm.settings, n_intervals=4).transcription()).solve(
        CR_WEIGHTS)
    assert played.success and alone.success, (played.status, alone.status)
    np.testing.assert_allclose(played.trajectory.controls["Q_A"], designed.torques, rtol=0, atol=1e-12)
    with_device = np.sqrt(np.mean(arm.muscle_elbow_torque(played)[0] ** 2))
    without = np.sqrt(np.mean(arm.muscle_elbow_torque(alone)[0] ** 2))
    print(f"muscles' elbow torque RMS: {with_device:.4f} N·m with the design played, {without:.4f} without the device")
    assert without > 1.0 and with_device < 0.05 * without


def test_a_design_solved_on_another_grid_is_refused(study, model, efe_data, design):
    _, designed = design
    _, ocp = amm_with_device(study, model, efe_data, n_intervals=5)
    with pytest.raises(ValueError, match="design's 12 control times are not this problem's 15"):
        play(ocp, designed)
