"""A load in the hand: identity at 0 kg, the combined inertia by hand, and the elbow torque it adds."""
from __future__ import annotations

import numpy as np
import pytest
from exomuscle.kinematics.dynamics import inverse_dynamics
from exomuscle.model.definition import BodyInertia
from exomuscle.model.hand_load import combined_inertia, grip_point, with_hand_load
from exomuscle.model.numeric import body_poses
from exomuscle.model.symbolic import SymbolicModel


def test_zero_kg_is_the_identity(model):
    loaded = with_hand_load(model, 0.0, ["MET2", "MET5"])
    assert loaded.inertia == model.inertia
    assert loaded.joints == model.joints and loaded.markers == model.markers
    assert loaded.info["hand_load"]["mass_kg"] == 0.0


def test_combined_mass_centre_and_inertia_by_hand():
    # a 0.5 kg hand, centre at (0, -0.06, 0), diagonal inertia; 2 kg at (0.02, -0.10, 0.01)
    hand = BodyInertia(0.5, (0.0, -0.06, 0.0), ((1e-3, 0, 0), (0, 4e-4, 0), (0, 0, 1e-3)))
    out = combined_inertia(hand, 2.0, (0.02, -0.10, 0.01))
    assert out.mass == pytest.approx(2.5)
    # centre: (0.5 * (0, -0.06, 0) + 2 * (0.02, -0.10, 0.01)) / 2.5
    np.testing.assert_allclose(out.com, (0.016, -0.092, 0.008), atol=1e-15)
    # offsets from the combined centre: hand d_h = (-0.016, 0.032, -0.008), load d_p = (0.004, -0.008, 0.002);
    # m (|d|² E - d dᵀ) for each, summed with the hand's own inertia:
    d_h, d_p = np.array([-0.016, 0.032, -0.008]), np.array([0.004, -0.008, 0.002])
    expected = np.diag([1e-3, 4e-4, 1e-3])
    for m, d in ((0.5, d_h), (2.0, d_p)):
        expected = expected + m * ((d @ d) * np.eye(3) - np.outer(d, d))
    np.testing.assert_allclose(out.inertia, expected, atol=1e-15)
    # Ixx written out: 1e-3 + 0.5 (0.032² + 0.008²) + 2 (0.008² + 0.002²)
    assert out.inertia[0][0] == pytest.approx(1e-3 + 0.5 * (0.032**2 + 0.008**2) + 2 * (0.008**2 + 0.002**2))
    assert out.inertia[0][1] == pytest.approx(-(0.5 * -0.016 * 0.032 + 2 * 0.004 * -0.008))


def test_grip_point_is_the_markers_mean_or_the_hand_centre(model):
    expected = (np.asarray(model.markers["MET2"].position) + np.asarray(model.markers["MET5"].position)) / 2
    np.testing.assert_allclose(grip_point(model, ["MET2", "MET5"]), expected)
    np.testing.assert_allclose(grip_point(model), model.inertia["hand"].com)
    with pytest.raises(ValueError, match="not on the hand"):
        grip_point(model, ["MET2", "EPI_lat"])
    with pytest.raises(KeyError, match="NOPE"):
        grip_point(model, ["NOPE"])
    with pytest.raises(ValueError, match="non-negative"):
        with_hand_load(model, -1.0)


def test_elbow_torque_of_a_static_pose_rises_by_m_g_lever_arm(model):
    """Static pose (q̇ = q̈ = 0): the load adds axis · (r × (-m g)) at the elbow, r from the elbow centre to the
    grip point, to machine precision."""
    mass, gravity = 3.0, np.array([0.0, -9.81, 0.0])
    q = model.neutral.copy()
    q[model.coordinate_index("shoulder_flexion")] = np.deg2rad(20.0)
    q[model.coordinate_index("elbow_flexion")] = np.deg2rad(90.0)
    q[model.coordinate_index("pro_sup")] = np.deg2rad(30.0)
    zeros = np.zeros((1, model.n_q))
    loaded = with_hand_load(model, mass, ["MET2", "MET5"])
    tau_bare = inverse_dynamics(SymbolicModel(model), q[None], zeros, zeros, gravity)[0]
    tau_loaded = inverse_dynamics(SymbolicModel(loaded), q[None], zeros, zeros, gravity)[0]

    poses = body_poses(model, q)
    R_hand, p_hand = poses["hand"]
    grip = p_hand + R_hand @ grip_point(model, ["MET2", "MET5"])
    elbow = model.coordinate_index("elbow_flexion")
    R_hum, _ = poses["humerus"]
    _, centre = poses["ulna"]  # the elbow joint's origin
    axis = R_hum @ np.asarray(model.coordinates[elbow].axis)
    expected = axis @ np.cross(grip - centre, -mass * gravity)
    assert 0.25 < expected / (mass * 9.81) < 0.45  # the forearm and hand's lever with the elbow at 90 deg, in m
    assert tau_loaded[elbow] - tau_bare[elbow] == pytest.approx(expected, rel=1e-12, abs=1e-12)
    # a proximal joint carries it too, with its own lever arm
    shoulder = model.coordinate_index("shoulder_flexion")
    R_sca, _ = poses["scapula"]
    _, gh = poses["humerus"]
    assert tau_loaded[shoulder] - tau_bare[shoulder] == pytest.approx(
        (R_sca @ np.asarray(model.coordinates[shoulder].axis)) @ np.cross(grip - gh, -mass * gravity), rel=1e-12)
