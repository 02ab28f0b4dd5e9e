"""A control block held at given values (OCP.fix_control), on the arm-only model with a constant elbow torque c
(test_ocp_constants): holding Q_H of a problem without c at the torques of the solution with c at other weights, plus
c on the elbow, gives that solution's motion back (the same dynamics, driven by the same forces from the same fixed
start), not the motion its own weights would choose; and a shape or a value outside the block's bounds is refused,
naming the block."""
import numpy as np
import pytest
from test_ocp_constants import WEIGHTS, build


def test_holding_the_torques_of_another_solution_gives_its_motion(model, efe_data):
    arm, with_c = build(model, efe_data, default=1.5)
    _, without_c = build(model, efe_data)
    driven = with_c.solve({**WEIGHTS, "p_Q": 1e3 * WEIGHTS["p_Q"]})  # torques its own weights would not choose
    torques = driven.trajectory.controls["Q_H"].copy()
    torques[arm.elbow] += 1.5
    without_c.fix_control("Q_H", torques)
    held = without_c.solve(WEIGHTS)
    assert driven.success and held.success, held.status
    # every torque held, the motion has no freedom left beside the fixed end states: IPOPT then relaxes the fixed
    # bounds by its bound_relax_factor instead of taking them as parameters
    np.testing.assert_allclose(held.trajectory.controls["Q_H"], torques, rtol=1e-6, atol=1e-6)
    for block in ("q", "qd"):
        np.testing.assert_allclose(held.trajectory.points[block], driven.trajectory.points[block], rtol=0, atol=1e-6)
    free = build(model, efe_data)[1].solve(WEIGHTS)  # the same problem with Q_H free goes elsewhere
    assert np.abs(free.trajectory.controls["Q_H"] - torques).max() > 1e3 * np.abs(held.trajectory.controls["Q_H"]
                                                                               - torques).max()


def test_a_held_control_of_the_wrong_shape_or_outside_its_bounds_is_refused(model, efe_data):
    _, ocp = build(model, efe_data)
    shape = ocp.unpack(ocp.lbx).controls["Q_H"].shape
    with pytest.raises(ValueError, match=r"control Q_H is \(12, 9\)"):
        ocp.fix_control("Q_H", np.zeros((shape[0], shape[1] + 1)))
    beyond = np.zeros(shape)
    beyond[3, 2] = 1e4
    with pytest.raises(ValueError, match=r"Q_H\[3\] at column 2 would be held at 10000.*1 values outside"):
        ocp.fix_control("Q_H", beyond)
    with pytest.raises(KeyError, match="no block 'Q_X'"):
        ocp.fix_control("Q_X", beyond)
