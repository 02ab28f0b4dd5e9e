"""Coordinate partitioning of the human-exoskeleton loop: the dependent coordinates' velocities and accelerations
against finite differences of Newton's solutions, the sign of the user's equation on the planar elbow-only
case (analytic), the device's gravity load on the user by hand, and a misaligned elbow axis."""
import numpy as np
import pytest
from exo_fixtures import GRAVITY, planar, study  # noqa: F401  (fixture)
from exomuscle.exo.device.dimensions import Alignment, AxisOffset
from exomuscle.exo.device.loop import brace_wrenches
from exomuscle.model.definition import BodyInertia
from exomuscle.model.numeric import body_poses
from exomuscle.recordings.synthetic import joint_trajectory

FOREARM_LINK = BodyInertia(0.40, (0.03, -0.10, 0.01), ((0.002, 0.0, 0.0), (0.0, 0.0005, 0.0), (0.0, 0.0, 0.003)))
RING = BodyInertia(0.15, (0.01, 0.0, 0.02), ((0.0003, 0.0, 0.0), (0.0, 0.0004, 0.0), (0.0, 0.0, 0.0003)))


def about_elbow(device, bodies: dict[str, BodyInertia], angle: float) -> tuple[float, float]:
    """By hand: inertia about the planar elbow axis (z through the elbow centre) of links that turn rigidly with
    the elbow at `angle`, and their centre of mass's anterior distance from the elbow centre (x), for the
    gravity moment m g r_x. Link frames at the reference are parallel to the thorax's; origins from the joints."""
    origin = {"back_brace": np.zeros(3)}
    for j in device.joints:
        origin[j.child] = origin[j.parent] + np.asarray(j.origin)
    elbow = np.array([0.0, -0.30, 0.0])
    c, s = np.cos(angle), np.sin(angle)
    Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    inertia, moment = 0.0, 0.0
    for link, body in bodies.items():
        r = Rz @ (origin[link] + np.asarray(body.com) - elbow)
        inertia += body.inertia[2][2] + body.mass * (r[0] ** 2 + r[1] ** 2)
        moment += body.mass * r[0]
    return inertia, moment


@pytest.mark.parametrize("single_joint", [True, False], ids=["one_joint", "forearm_chain"])
def test_an_aligned_elbow_motor_maps_one_to_one_on_the_user(single_joint):
    """Q_u = ID_h + ID_e − Q_A on a planar elbow with rigid braces: B's elbow column is (1, 0, ...), the device's
    inertia and weight add to the user's (analytic), the motor's torque relieves the user one to one."""
    inertia = {"forearm_link": FOREARM_LINK} if single_joint else {"forearm_link": FOREARM_LINK, "pro_sup_ring": RING}
    user, sym, device, sdev, loop = planar(single_joint, inertia)
    q, qd, qdd = np.array([0.7]), np.array([0.5]), np.array([1.3])
    state = loop.kinematics(q, qd, qdd)
    expected_B = np.zeros((device.n_q, 1))
    expected_B[device.joint_index("elbow_motor"), 0] = 1.0
    np.testing.assert_allclose(state.B[0], expected_B, atol=1e-12)
    motor = np.array([[2.0] + [0.0] * (len(device.motors) - 1)])
    forces = loop.device_forces(state, GRAVITY, motor, springs=(np.zeros(1), np.zeros(1), np.zeros(0)))
    I_E, m_rx = about_elbow(device, inertia, 0.7)
    id_e_by_hand = I_E * qdd[0] - 0.0 + 9.81 * m_rx  # no velocity term about a fixed axis
    np.testing.assert_allclose(forces["required"][0], [id_e_by_hand], rtol=1e-12)
    np.testing.assert_allclose(forces["applied"][0], [2.0], rtol=1e-12)
    id_h = np.asarray(sym.inverse_dynamics(q, qd, qdd, GRAVITY)).ravel()
    user_torque = id_h + forces["user"][0]
    np.testing.assert_allclose(user_torque, id_h + id_e_by_hand - 2.0, rtol=1e-12)


def test_the_pro_sup_motor_of_the_planar_chain_reaches_the_user_only_through_the_brace():
    """The planar user cannot pronate: the pro-sup motor's torque maps to nothing on its coordinate, and the
    forearm brace takes it as a moment about the forearm axis (the brace wrench, −λ)."""
    _, _, device, _, loop = planar(False, {})
    state = loop.kinematics(np.array([0.4]), np.zeros(1), np.zeros(1))
    forces = loop.device_forces(state, np.zeros(3), np.array([[0.0, 1.5]]), springs=(np.zeros(1), np.zeros(1), np.zeros(0)))
    assert abs(forces["user"][0, 0]) < 1e-12
    wrench = brace_wrenches(device, forces["lambda"])["forearm_brace"][0]
    # the ring pushes the forearm about its long axis (segment frame −y at the reference) with the motor's torque
    np.testing.assert_allclose(wrench[3:], [0.0, -1.5, 0.0], atol=1e-9)
    np.testing.assert_allclose(wrench[:3], 0.0, atol=1e-9)


def smooth_motion(q0: np.ndarray, t: float):
    """q_u(t) = q0 + a sin(ω t + φ), a few degrees on every coordinate, with its exact derivatives."""
    n = q0.size
    a = np.deg2rad(np.linspace(2.0, 6.0, n))
    w = np.linspace(2.0, 5.0, n)
    phi = np.linspace(0.0, 2.0, n)
    return q0 + a * np.sin(w * t + phi), a * w * np.cos(w * t + phi), -a * w**2 * np.sin(w * t + phi)


def test_dependent_velocities_and_accelerations_match_finite_differences(study, model):
    device, _, loop = study
    _, q_task = joint_trajectory(model, "es", 100.0)
    q0 = q_task[200]  # mid-task: elbow 130°, shoulder flexed and abducted
    t, h = 0.3, 1e-4
    q_u = np.array([smooth_motion(q0, t + k * h)[0] for k in (-2, -1, 0, 1, 2)])
    q_v = loop.solve_path(q_u, loop.from_reference(q_u[0]))
    _, qd_u, qdd_u = smooth_motion(q0, t)
    state = loop.kinematics(q_u[2:3], qd_u[None], qdd_u[None], q_v[2])
    qd_fd = (q_v[0] - 8 * q_v[1] + 8 * q_v[3] - q_v[4]) / (12 * h)
    qdd_fd = (-q_v[0] + 16 * q_v[1] - 30 * q_v[2] + 16 * q_v[3] - q_v[4]) / (12 * h**2)
    velocity_error = np.abs(state.qd_v[0] - qd_fd).max()
    acceleration_error = np.abs(state.qdd_v[0] - qdd_fd).max()
    print(f"|q̇_v| max {np.abs(qd_fd).max():.3g}, FD error {velocity_error:.2e}; "
          f"|q̈_v| max {np.abs(qdd_fd).max():.3g}, FD error {acceleration_error:.2e}")
    assert velocity_error < 1e-8 * max(1.0, np.abs(qd_fd).max())
    assert acceleration_error < 1e-4 * max(1.0, np.abs(qdd_fd).max())


def distal_links(device, joint: str) -> set[str]:
    """The links carried by a joint (its child and everything below it)."""
    out = {device.joints[device.joint_index(joint)].child}
    for j in device.joints:
        if j.parent in out:
            out.add(j.child)
    return out


@pytest.mark.parametrize("frame", [0, 200], ids=["rest", "es_peak"])
def test_the_device_weight_on_the_user_matches_a_hand_computation(study, model, frame):
    """At rest and at the peak of ES, static: the elbow and pro-sup components of Bᵀ ID_e(g) are the moments of
    the weights the aligned elbow and pro-sup motors carry, about the anatomical axes (hand computation: −a·Σ r×mg);
    every component equals dV/dq_u, the device's potential differentiated through Newton's closure."""
    device, sdev, loop = study
    _, q_task = joint_trajectory(model, "es", 100.0)
    q_u = q_task[frame]
    state = loop.kinematics(q_u[None], np.zeros((1, 12)), np.zeros((1, 12)))
    load = loop.device_forces(state, GRAVITY)["required"][0]
    poses = body_poses(model, q_u)
    frames = np.asarray(sdev.link_frames()(state.q_v[0]))
    link_pose = {link: (frames[:9, k].reshape(3, 3), frames[9:, k]) for k, link in enumerate(device.links)}

    def moment(joint, centre, axis):
        total = np.zeros(3)
        for link in distal_links(device, joint):
            if link in device.inertia:
                R, p = link_pose[link]
                com = p + R @ np.asarray(device.inertia[link].com)
                total += np.cross(com - centre, device.inertia[link].mass * GRAVITY)
        return -float(np.dot(axis, total))

    R_h, elbow_centre = poses["ulna"][0], poses["ulna"][1]
    elbow_axis = poses["humerus"][0] @ np.asarray(model.joint("elbow").coordinates[0].axis)
    ps_axis = R_h @ np.asarray(model.joint("radioulnar").coordinates[0].axis)
    by_hand = {"elbow_flexion": moment("elbow_motor", elbow_centre, elbow_axis),
               "pro_sup": moment("pro_sup_motor", poses["radius"][1], ps_axis)}
    for name, value in by_hand.items():
        assert load[model.coordinate_index(name)] == pytest.approx(value, rel=1e-9, abs=1e-12), name
    eps, dV = 1e-6, np.empty(12)
    for i in range(12):
        e = np.zeros(12)
        e[i] = eps
        plus, minus = (loop.solve(q_u + s * e, state.q_v[0]) for s in (1, -1))
        dV[i] = (float(sdev.potential_energy(plus, GRAVITY)) - float(sdev.potential_energy(minus, GRAVITY))) / (2 * eps)
    print(f"frame {frame}: device weight on the user (N·m) {np.round(load, 3)}")
    np.testing.assert_allclose(load, dV, atol=1e-7)
    assert abs(load[model.coordinate_index("elbow_flexion")]) > 0.01 or frame == 0


def test_a_misaligned_elbow_axis_is_absorbed_and_leaks_motor_torque_to_other_coordinates(model, sym):
    """5 mm and 5° off the anatomical elbow axis: the passive joints take it up (the loop closes along E.FE) and the
    forearm motors' torques reach coordinates other than the one each assists: the pro-sup motor now loads the
    elbow, and the elbow motor's ratio on the elbow departs from one. Aligned, each motor reaches only its own
    coordinate, one to one. The elbow motor never reaches the shoulder or pro-sup: between two rigid braces its
    coordinate depends on the elbow angle alone (q9..q13 follow the pro-sup axis line, which only the elbow moves),
    so by virtual power its torque has nowhere else to go; its misalignment shows in the braces instead."""
    from exomuscle.exo.device.architecture import study_device
    from exomuscle.exo.device.loop import Loop
    from exomuscle.exo.device.symbolic import SymbolicDevice

    _, q = joint_trajectory(model, "efe", 100.0)
    q = q[::10]
    elbow, pro_sup = model.coordinate_index("elbow_flexion"), model.coordinate_index("pro_sup")
    offset = AxisOffset(translation=(0.0, 0.005, 0.0), rotation=(np.deg2rad(5.0), 0.0, 0.0))
    found = {}
    for label, alignment in (("aligned", Alignment()), ("misaligned", Alignment({"elbow_flexion": offset}))):
        device = study_device(model, alignment=alignment)
        loop = Loop(SymbolicDevice(device, sym))
        state = loop.kinematics(q, np.zeros_like(q), np.zeros_like(q))
        assert state.residual.max() < 1e-9
        motors = [m.name for m in device.motors]
        user = {}
        for motor in ("elbow_flexion", "pro_sup"):
            unit_torque = np.zeros(len(motors))
            unit_torque[motors.index(motor)] = 1.0  # 1 N·m
            user[motor] = loop.device_forces(state, np.zeros(3), unit_torque[None],
                                             springs=(np.zeros(2), np.zeros(2), np.zeros(1)))["applied"]
        passive = [device.joint_index(n) for n in ("forearm_axial_slide", "forearm_lateral_slide", "forearm_roll",
                                                   "forearm_hinge")]
        found[label] = {"passive": np.abs(state.q_v[:, passive]).max(),
                        "elbow_motor_on_elbow": user["elbow_flexion"][:, elbow],
                        "elbow_motor_elsewhere": np.abs(np.delete(user["elbow_flexion"], elbow, axis=1)).max(),
                        "pro_sup_motor_on_elbow": np.abs(user["pro_sup"][:, elbow]).max(),
                        "pro_sup_motor_on_pro_sup": user["pro_sup"][:, pro_sup]}
    aligned, misaligned = found["aligned"], found["misaligned"]
    print({k: {n: (float(np.max(np.abs(v - 1))) if n.endswith(("on_elbow", "on_pro_sup")) and np.ndim(v) else float(np.max(v)))
               for n, v in f.items()} for k, f in found.items()})
    assert aligned["passive"] < 1e-9 and aligned["elbow_motor_elsewhere"] < 1e-9
    assert aligned["pro_sup_motor_on_elbow"] < 1e-9
    np.testing.assert_allclose(aligned["elbow_motor_on_elbow"], 1.0, atol=1e-9)
    np.testing.assert_allclose(aligned["pro_sup_motor_on_pro_sup"], 1.0, atol=1e-9)
    assert misaligned["passive"] > 1e-2                     # absorbed by the passive joints
    assert misaligned["pro_sup_motor_on_elbow"] > 1e-2      # spurious torque on another coordinate
    assert np.abs(misaligned["elbow_motor_on_elbow"] - 1.0).max() > 1e-3
    assert misaligned["elbow_motor_elsewhere"] < 1e-9
