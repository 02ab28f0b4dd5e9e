"""The device as an OCP part: at a collocation point holding Newton's solution, its loop constraints vanish and its
dynamics contributions are the coordinate partitioning's Bᵀ ID_e (required) and Bᵀ (S Q_A + Q_springs)
(applied); the problem assembles with the arm's parts without any change to the engine."""
import casadi as ca
import numpy as np
import pytest
from exo_fixtures import GRAVITY, study  # noqa: F401  (fixture)
from exomuscle.exo.device.part import device_part
from exomuscle.ocp.parts import APPLIED, REQUIRED, Point
from exomuscle.ocp.study_models import OCPSettings, StudyModel
from exomuscle.recordings.synthetic import joint_trajectory
from test_exo_loop import smooth_motion


@pytest.fixture(scope="module")
def part_and_problem(study, model):
    _, sdev, _ = study
    springs = (np.array([0.5, 1.2]), np.array([0.1, 0.3]), np.array([40.0]))
    part = device_part(sdev, springs=springs)
    arm = StudyModel(model, OCPSettings(model="aom", n_intervals=4, codegen=False))
    return part, arm.problem().with_part(part, name="aom+exoskeleton"), springs


def test_the_part_declares_blocks_constraints_and_contributions(part_and_problem, study):
    part, problem, _ = part_and_problem
    device, sdev, _ = study
    assert [b.name for b in part.algebraic] == ["q_E", "qd_E", "qdd_E", "lambda_I", "lambda_A"]
    assert [b.size for b in part.algebraic] == [14, 14, 14, 14, 14]
    torques = part.controls[0]
    assert torques.labels == tuple(m.name for m in device.motors)
    np.testing.assert_allclose(torques.upper, [9.9, 9.9, 9.9, 9.9, 4.1])  # stall torques, 12 V
    assert {d.kind for d in part.dynamics} == {REQUIRED, APPLIED}
    assert problem.weights == ("p_T", "p_Q", "p_A")


def test_at_newtons_solution_the_constraints_vanish_and_the_forces_are_the_partitionings(part_and_problem, study,
                                                                                          model):
    part, problem, springs = part_and_problem
    device, sdev, loop = study
    _, q_task = joint_trajectory(model, "es", 100.0)
    q, qd, qdd = smooth_motion(q_task[200], 0.3)
    state = loop.kinematics(q[None], qd[None], qdd[None])
    motor_torques = np.array([1.0, -2.0, 0.5, 3.0, 0.7])
    forces = loop.device_forces(state, GRAVITY, motor_torques[None], springs)
    _, _, h_v = loop.partition(q, state.q_v[0])
    values = {"q": q, "qd": qd, "qdd": qdd, "q_E": state.q_v[0], "qd_E": state.qd_v[0], "qdd_E": state.qdd_v[0],
              "lambda_I": np.linalg.solve(h_v.T, forces["ID_e"][0]),
              "lambda_A": np.linalg.solve(h_v.T, forces["Q_A"][0] + forces["Q_springs"][0]), "Q_A": motor_torques}
    symbols = {k: ca.SX.sym(k, v.size) for k, v in values.items()}
    pt = Point(symbols, {"gravity": 3, "q": 12, "qd": 12, "qdd": 12, "tau": 12}, ca.SX.sym("w"))
    exprs = [c.expression(pt) for c in part.constraints] + [d.force(pt) for d in part.dynamics]
    inputs = list(symbols.values()) + list(pt.channels.values())
    f = ca.Function("at_point", inputs, exprs)
    out = [np.asarray(x).ravel() for x in f(*values.values(), GRAVITY)]
    names = [c.name for c in part.constraints]
    for name, residual in zip(names, out):
        if name == "motor_torque_speed":
            assert residual.max() < 0, "inside the torque-speed lines"
        else:
            assert np.abs(residual).max() < 1e-9, name
    required, applied = out[len(names):]
    np.testing.assert_allclose(required, forces["required"][0], atol=1e-9)
    np.testing.assert_allclose(applied, forces["applied"][0], atol=1e-9)
    # the initial guess of the blocks is the same solution
    sample = {"time": np.array([0.0]), "q": q[None], "qd": qd[None], "qdd": qdd[None], "gravity": GRAVITY[None]}
    for block in part.algebraic[:3]:
        np.testing.assert_allclose(block.initial(sample)[0], values[block.name], atol=1e-10)


@pytest.mark.slow
def test_the_device_solves_with_the_arm_only_model_and_cheap_motors_relieve_the_elbow(study, model, efe_data):
    """AOM + the device on E.FE (4 intervals): with costly motors the user carries the device's weight (user torques
    above the inverse dynamics'); with cheap ones the elbow motor relieves the elbow, up to its torque-speed line."""
    from exomuscle.ocp.engine import OCP

    _, sdev, _ = study
    settings = OCPSettings(model="aom", n_intervals=4, codegen=False, ipopt={"tol": 1e-8})
    arm = StudyModel(model, settings)
    ocp = OCP(arm.problem().with_part(device_part(sdev)), efe_data, settings.transcription())
    elbow = arm.elbow
    rms = {}
    for p_a in (1e-2, 1e-9):
        sol = ocp.solve({"p_T": 7.3e3, "p_Q": 1.5e-5, "p_A": p_a})
        assert sol.success, sol.status
        rms[p_a] = np.sqrt(np.mean(sol.trajectory.controls["Q_H"] ** 2, axis=1))
        tau = sol.trajectory.controls_at_points("Q_A")
        speed = sol.trajectory.points["qd_E"][[sdev.device.joint_index(m.joint) for m in sdev.device.motors]]
        spec = [9.9, 9.9, 9.9, 9.9, 4.1]
        omega0 = np.array([39, 39, 39, 39, 46]) * 2 * np.pi / 60
        assert np.all(np.abs(tau) + np.array(spec)[:, None] * np.abs(speed) / omega0[:, None]
                      <= np.array(spec)[:, None] + 1e-6)
    id_rms = np.sqrt(np.mean(ocp.sample["tau"] ** 2, axis=0))
    print("user torque RMS (N·m): ID", np.round(id_rms, 3), "costly motors", np.round(rms[1e-2], 3),
          "cheap motors", np.round(rms[1e-9], 3))
    assert rms[1e-2][elbow] > id_rms[elbow]         # the device's weight on the elbow
    assert rms[1e-9][elbow] < 0.7 * rms[1e-2][elbow]  # the elbow motor takes part of it
