"""The device with its kinematics prescribed by the task (exo.device.prescribed): its channels against the loop closed
along the task (exo.device.loop), the inertia against the load's own change with the accelerations, and one solve
against the coupled formulation (exo.device.part) on the same problem."""
import numpy as np
import pytest
from exo_fixtures import study  # noqa: F401  (fixture)
from exomuscle.exo.device.prescribed import (
    INERTIA_CHANNEL,
    REQUIRED_CHANNEL,
    SPRINGS_CHANNEL,
    TRANSMISSION_CHANNEL,
    PrescribedDevice,
)

WEIGHTS = {"p_T": 7.3e3, "p_Q": 1.5e-5, "p_Mu": 8.9e-9, "p_A": 1e-6}  # the study's Cr weights, a small motor term


def test_the_channels_are_the_loop_closed_along_the_task_in_any_time_order(study, efe_data, rng):
    """At the task's own frames the channels are the loop closed there (exo.device.loop); between frames they are its
    cubic interpolation, as the motion's own channels are; the sample's time order does not matter."""
    device, sdev, loop = study
    data = PrescribedDevice(sdev).task_data(efe_data)
    frames = np.arange(3, len(efe_data.time) - 3, 7)
    t = np.sort(np.concatenate([efe_data.time[frames], 0.5 * (efe_data.time[frames] + efe_data.time[frames + 1])]))
    on_frames = np.isin(t, efe_data.time[frames])
    shuffled = rng.permutation(t.size)
    sample = data.at(t[shuffled])
    back = np.argsort(shuffled)
    exact = efe_data.at(t)
    state = loop.kinematics(exact["q"], exact["qd"], exact["qdd"])  # in time order: Newton follows the device
    forces = loop.device_forces(state, exact["gravity"])
    n_u = sdev.n_u
    inertia = sample[INERTIA_CHANNEL][back].reshape(-1, n_u, n_u).transpose(0, 2, 1)
    load = np.einsum("kij,kj->ki", inertia, exact["qdd"]) + sample[REQUIRED_CHANNEL][back]
    transmission = sample[TRANSMISSION_CHANNEL][back].reshape(len(t), len(device.motors), n_u).transpose(0, 2, 1)
    scale = np.abs(forces["required"]).max()
    assert scale > 0.1  # the device's weight is carried
    assert on_frames.sum() == len(frames)
    np.testing.assert_allclose(load[on_frames], forces["required"][on_frames], atol=1e-9 * scale)
    np.testing.assert_allclose(transmission[on_frames],
                               np.einsum("kvu,vm->kum", state.B, sdev.motor_selection)[on_frames], atol=1e-12)
    np.testing.assert_allclose(load, forces["required"], atol=1e-6 * scale)  # between frames: the interpolation
    np.testing.assert_allclose(sample[SPRINGS_CHANNEL][back], forces["applied"], atol=1e-6 * max(1.0, scale))
    for M in inertia:  # Bᵀ M_E B: symmetric, positive semi-definite
        np.testing.assert_allclose(M, M.T, atol=1e-12)
        eigenvalues = np.linalg.eigvalsh(M)
        assert eigenvalues.min() > -1e-10 * eigenvalues.max()


def test_the_inertia_is_how_the_load_changes_with_the_accelerations(study, efe_data):
    """Bᵀ ID_e is affine in q̈_u at a fixed (q_u, q̇_u): its change for a unit acceleration of one coordinate is that
    column of the inertia, exactly."""
    _, sdev, loop = study
    sample = efe_data.at(np.array([1.0]))
    prescribed = PrescribedDevice(sdev)
    inertia = prescribed.user_inertia(loop.kinematics(sample["q"], sample["qd"], sample["qdd"]))[0]

    def load(qdd):
        return loop.device_forces(loop.kinematics(sample["q"], sample["qd"], qdd), sample["gravity"])["required"][0]

    base = load(sample["qdd"])
    for j in range(sdev.n_u):
        step = sample["qdd"].copy()
        step[0, j] += 1.0
        np.testing.assert_allclose(load(step) - base, inertia[:, j], atol=1e-10 * max(1.0, np.abs(inertia).max()))


def test_a_prescribed_solve_matches_the_coupled_one(study, model, efe_data):
    """AMM, Crowninshield, E.FE on 6 intervals, rigid braces: the same muscle forces and motor torques as with the
    device's coordinates in the NLP, and the loop closed on the solved motion loads the user as the OCP assumed."""
    from exomuscle.exo.device.part import device_part
    from exomuscle.ocp.engine import OCP
    from exomuscle.ocp.study_models import OCPSettings, StudyModel

    _, sdev, _ = study
    settings = OCPSettings(model="amm", cost="cr", n_intervals=6, codegen=False)
    arm = StudyModel(model, settings)
    coupled = OCP(arm.problem().with_part(device_part(sdev)), efe_data, settings.transcription()).solve(WEIGHTS)
    prescribed = PrescribedDevice(sdev)
    ocp = OCP(arm.problem().with_part(prescribed.part()), prescribed.task_data(efe_data), settings.transcription())
    sol = ocp.solve(WEIGHTS)
    assert coupled.success and sol.success, (coupled.status, sol.status)
    assert ocp.nlp_size[0] < coupled.ocp.nlp_size[0] / 2
    error = prescribed.prescription_error(sol)
    forces = np.abs(sol.trajectory.controls["F_M"] - coupled.trajectory.controls["F_M"]).max() / arm.fmax.max()
    motors = np.abs(sol.trajectory.controls["Q_A"] - coupled.trajectory.controls["Q_A"]).max()
    print(f"prescription error {error}; forces differ by {forces:.2e} F_max, motor torques by {motors:.2e} N·m; "
          f"{sol.iterations} against {coupled.iterations} iterations")
    assert error["device_load_error_max_pct"] < 1.0
    assert error["transmission_error_max"] < 1e-3
    assert forces < 1e-3
    assert motors < 0.01 * np.abs(coupled.trajectory.controls["Q_A"]).max()
    assert sol.terms["T"] == pytest.approx(coupled.terms["T"], rel=0.05, abs=1e-9)
