"""Shared builders of the exoskeleton tests: the study's device on the session's model, and a planar elbow-only
user (humerus fixed to the thorax, one elbow coordinate about z) with the elbow module alone."""
import numpy as np
import pytest
from exomuscle.exo.device.architecture import Landmarks, elbow_only_device, study_device
from exomuscle.exo.device.loop import Loop
from exomuscle.exo.device.symbolic import SymbolicDevice
from exomuscle.model.definition import BodyInertia, Coordinate, Joint, Model
from exomuscle.model.symbolic import SymbolicModel

GRAVITY = np.array([0.0, -9.81, 0.0])
ELBOW_Y = -0.30  # the planar user's elbow centre below the glenohumeral centre (m)
PLANAR_DIMS = {"elbow_lateral_offset": 0.06, "forearm_slider_distance": 0.08, "forearm_roll_distance": 0.12,
               "forearm_hinge_distance": 0.16, "forearm_brace_distance": 0.20}


@pytest.fixture(scope="session")
def study(model, sym):
    device = study_device(model)
    sdev = SymbolicDevice(device, sym)
    return device, sdev, Loop(sdev)


def planar_user() -> Model:
    """Thorax -> ulna through one elbow coordinate about z at (0, ELBOW_Y, 0); a 1.5 kg forearm."""
    elbow = Joint("elbow", "thorax", "ulna", (0.0, ELBOW_Y, 0.0),
                  (Coordinate("elbow_flexion", (0.0, 0.0, 1.0), np.deg2rad(-5), np.deg2rad(150), 0.0),))
    inertia = {"thorax": BodyInertia(0.0, (0.0, 0.0, 0.0), ((0.0,) * 3,) * 3),
               "ulna": BodyInertia(1.5, (0.0, -0.12, 0.0), ((0.008, 0, 0), (0, 0.001, 0), (0, 0, 0.008)))}
    return Model((elbow,), inertia, {}, {"thorax": 1.0, "ulna": 1.0})


def planar_landmarks() -> Landmarks:
    E = np.array([0.0, ELBOW_Y, 0.0])
    return Landmarks(gh=np.zeros(3), humerus_rotation=np.eye(3), elbow=E, elbow_axis=np.array([0.0, 0.0, 1.0]),
                     forearm_direction=np.array([0.0, -1.0, 0.0]), pro_sup_point=E,
                     pro_sup_axis=np.array([0.0, -1.0, 0.0]), forearm_segment="ulna", forearm_rotation=np.eye(3),
                     forearm_origin=E, upper_arm_segment="thorax")


def planar(single_joint: bool, inertia: dict, alignment=None):
    user = planar_user()
    device = elbow_only_device(planar_landmarks(), PLANAR_DIMS, alignment, single_joint=single_joint, inertia=inertia,
                                reference_q_user=(0.0,))
    sym = SymbolicModel(user)
    sdev = SymbolicDevice(device, sym)
    return user, sym, device, sdev, Loop(sdev)
