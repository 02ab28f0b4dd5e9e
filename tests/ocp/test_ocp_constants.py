"""Constants (ocp.parts.Constant): values the NLP takes as parameters beside the weights, so a solve may change them
without a rebuild (the compliant braces' stiffness, stepped down by continuation).

A constant torque c on the elbow, applied to the arm-only model: solving one build with c given equals solving a
build whose default is c, the structured derivatives equal CasADi's with c in p, and bad names and sizes are
refused naming the constant."""
import casadi as ca
import numpy as np
import pytest
from exomuscle.ocp.engine import OCP
from exomuscle.ocp.parts import APPLIED, Constant, Dynamics, Part
from exomuscle.ocp.study_models import OCPSettings, StudyModel
from test_ocp_structure import automatic_derivatives, relative_error

WEIGHTS = {"p_T": 6.3e3, "p_Q": 1.6e-5}


def elbow_torque(arm: StudyModel, default: float) -> Part:
    selection = np.zeros((arm.n, 1))
    selection[arm.elbow, 0] = 1.0
    return Part("elbow_torque", constants=(Constant("elbow_torque", [default]),),
                dynamics=(Dynamics("elbow_torque", APPLIED,
                                   lambda pt: ca.DM(selection) @ pt.constant("elbow_torque")),))


def build(model, data, default=0.0, derivatives="structured"):
    settings = OCPSettings(model="aom", n_intervals=3, derivatives=derivatives, codegen=False, ipopt={"tol": 1e-10})
    arm = StudyModel(model, settings)
    return arm, OCP(arm.problem().with_part(elbow_torque(arm, default)), data, settings.transcription())


@pytest.fixture(scope="module")
def built(model, efe_data):
    return build(model, efe_data)


def test_a_constant_given_to_the_solve_equals_one_built_in(built, model, efe_data):
    arm, ocp = built
    _, baked = build(model, efe_data, default=1.5)
    given, default, zero = ocp.solve(WEIGHTS, constants={"elbow_torque": 1.5}), baked.solve(WEIGHTS), ocp.solve(WEIGHTS)
    assert given.success and default.success and zero.success
    np.testing.assert_allclose(given.w, default.w, rtol=1e-9, atol=1e-9)
    assert given.constants == {"elbow_torque": [1.5]} and zero.constants == {"elbow_torque": [0.0]}
    assert given.weights == pytest.approx(WEIGHTS)
    # the torque the constant applies is taken off the elbow's residual torque at every point (the motion tracks
    # the same data, so Q_H + c is nearly the same series)
    q_given = given.trajectory.controls_at_points("Q_H")[arm.elbow]
    q_zero = zero.trajectory.controls_at_points("Q_H")[arm.elbow]
    assert np.abs(q_given + 1.5 - q_zero).max() < 0.05 * 1.5


def test_structured_derivatives_with_a_constant_equal_casadis(model, efe_data, rng):
    _, fast = build(model, efe_data)
    _, plain = build(model, efe_data, derivatives="plain")
    auto, ours = automatic_derivatives(plain), fast.derivative_fns
    x = fast.initial_guess() * (1 + 0.2 * rng.standard_normal(fast.nlp_size[0]))
    p = np.r_[7e3, 2e-5, 0.8]
    lam_f, lam_g = 1.3, rng.standard_normal(fast.nlp_size[1])
    assert relative_error(ours["hess_lag"](x, p, lam_f, lam_g), auto["hess_lag"](x, p, lam_f, lam_g)) < 1e-8
    for name in ("jac_g", "grad_f"):
        for a, b in zip(ours[name](x, p), auto[name](x, p)):
            assert relative_error(a, b) < 1e-8, name
    g_with, g_without = (np.asarray(ours["jac_g"](x, np.r_[7e3, 2e-5, c])[0]).ravel() for c in (0.8, 0.0))
    assert np.abs(g_with - g_without).max() > 0.1  # the constant reaches the dynamics rows


def test_bad_constants_are_refused_naming_them(built):
    _, ocp = built
    with pytest.raises(ValueError, match="no constant.*'stiffness'"):
        ocp.parameters(WEIGHTS, {"stiffness": 1.0})
    with pytest.raises(ValueError, match="constant elbow_torque needs 1 finite values"):
        ocp.parameters(WEIGHTS, {"elbow_torque": [1.0, 2.0]})
    with pytest.raises(ValueError, match="constant elbow_torque needs 1 finite values"):
        ocp.parameters(WEIGHTS, {"elbow_torque": np.nan})
    with pytest.raises(ValueError, match="constant c: its default must be finite"):
        Constant("c", [np.inf])
