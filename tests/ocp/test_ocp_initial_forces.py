"""The forces' initial guess (ocp.initial_forces): the elbow-sharing guess against its closed form, by hand."""
import numpy as np
import pytest
from exomuscle.muscles.definition import MUSCLES
from exomuscle.ocp.study_models import FORCE_FLOOR, OCPSettings, StudyModel


@pytest.fixture(scope="module")
def arm(model):
    return StudyModel(model, OCPSettings(model="amm", cost="cr", initial_forces="elbow_sharing"))


@pytest.mark.parametrize("elbow_torque", [4.0, -3.0])
def test_the_elbow_torque_goes_to_the_muscles_of_its_sign_as_d_pcsa_squared(arm, model, elbow_torque):
    """One muscle group of the torque's sign, F_i = λ d_i PCSA_i² with Σ d_i F_i = τ; the other group at the floor;
    the generalised forces take inverse dynamics less the guessed forces' moments (none left at the elbow)."""
    q = np.asarray(model.neutral, float)[None, :]
    tau = np.zeros((1, arm.n))
    tau[0, arm.elbow], tau[0, 0] = elbow_torque, 1.5
    forces, generalised = arm.initial_split({"q": q, "tau": tau, "time": np.zeros(1)})
    d = np.asarray(arm.geometry.moment_arms(q[0])).reshape(len(MUSCLES), arm.n)
    de = d[:, arm.elbow]
    agonists = de * np.sign(elbow_torque) > 0
    assert agonists.any() and (~agonists).any()
    expected = de * arm.pcsa**2 * elbow_torque / np.sum((de**2 * arm.pcsa**2)[agonists])
    assert forces[0, agonists] == pytest.approx(expected[agonists], rel=1e-12)
    assert forces[0, ~agonists] == pytest.approx(FORCE_FLOOR * arm.fmax[~agonists], rel=1e-12)
    assert generalised[0] == pytest.approx(tau[0] - d.T @ forces[0], abs=1e-12)
    floor_moment = de[~agonists] @ forces[0, ~agonists]
    assert generalised[0, arm.elbow] == pytest.approx(-floor_moment, abs=1e-12)


def test_the_floor_guess_leaves_inverse_dynamics_to_the_generalised_forces(model):
    arm = StudyModel(model, OCPSettings(model="amm", cost="cr"))
    tau = np.arange(2 * arm.n, dtype=float).reshape(2, arm.n)
    forces, generalised = arm.initial_split({"q": np.tile(model.neutral, (2, 1)), "tau": tau, "time": np.zeros(2)})
    assert forces == pytest.approx(np.tile(FORCE_FLOOR * arm.fmax, (2, 1)))
    assert generalised == pytest.approx(tau)


def test_an_unknown_guess_is_refused():
    with pytest.raises(ValueError, match="initial_forces 'zero' is not one of"):
        OCPSettings(initial_forces="zero")
