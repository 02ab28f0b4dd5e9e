"""Parameter blocks (ocp.parts.ParameterBlock): time-invariant decision variables every collocation point sees.

A constant torque z on the elbow (one parameter) added to the arm-only model: the layout puts Z last in w, the
structured derivatives (whose z entries sum over the points) equal CasADi's on the plain NLP, and at the optimum
the condition d/dz p_Q ∫ |Q_H|² = 0 holds exactly: the quadrature of the elbow's residual torque Q_H vanishes
(Q_H = ID − z at the elbow, and z enters nothing else)."""
import casadi as ca
import numpy as np
import pytest
from exomuscle.ocp.engine import OCP
from exomuscle.ocp.parts import APPLIED, Dynamics, ParameterBlock, Part, Problem, StateBlock
from exomuscle.ocp.study_models import OCPSettings, StudyModel
from test_ocp_structure import automatic_derivatives, relative_error

WEIGHTS = {"p_T": 6.3e3, "p_Q": 1.6e-5}


def constant_elbow_torque(arm: StudyModel) -> Part:
    selection = np.zeros((arm.n, 1))
    selection[arm.elbow, 0] = 1.0
    block = ParameterBlock("z_elbow", ("elbow_bias",), -20.0, 20.0, lambda sample: np.full((1, 1), 0.5), scale=2.0)
    return Part("elbow_bias", parameters=(block,),
                dynamics=(Dynamics("elbow_bias", APPLIED, lambda pt: ca.DM(selection) @ pt["z_elbow"]),))


def build(model, data, derivatives):
    settings = OCPSettings(model="aom", n_intervals=3, derivatives=derivatives, codegen=False, ipopt={"tol": 1e-10})
    arm = StudyModel(model, settings)
    return arm, OCP(arm.problem().with_part(constant_elbow_torque(arm)), data, settings.transcription())


@pytest.fixture(scope="module")
def pair(model, efe_data):
    return build(model, efe_data, "structured"), build(model, efe_data, "plain")


def test_the_layout_puts_the_parameters_last_once(pair):
    (_, ocp), _ = pair
    L = ocp.layout
    assert L.nz == 1 and L.shapes["Z"] == (1, 1)
    assert L.offsets["Z"] == L.n_w - 1
    cols = L.point_columns()
    assert cols.shape == (ocp.grid.n_points, L.nx + L.na + L.nu + 1)
    assert np.all(cols[:, -1] == L.n_w - 1)  # the same variable at every point
    traj = ocp.unpack(ocp.initial_guess())
    assert traj.parameters["z_elbow"].shape == (1, 1) and traj.parameters["z_elbow"][0, 0] == pytest.approx(0.5)
    assert ocp.initial_guess()[-1] == pytest.approx(0.25)  # the NLP sees value / scale
    assert ocp.lbx[-1] == pytest.approx(-10.0) and ocp.ubx[-1] == pytest.approx(10.0)
    assert np.allclose(ocp.pack(traj), ocp.initial_guess())
    with pytest.raises(ValueError, match="derivative block 'z' must be a state or algebraic"):
        Problem("bad", ("x",), (Part("p", states=(StateBlock("s", ("s",), 0, 1, None, derivative="z"),),
                                     parameters=(ParameterBlock("z", ("z",), 0, 1, None),)),))


def test_structured_derivatives_with_a_parameter_equal_casadis(pair, rng):
    (_, fast), (_, plain) = pair
    assert fast.nlp_size == plain.nlp_size
    auto, ours = automatic_derivatives(plain), fast.derivative_fns
    assert ours["hess_lag"].sparsity_out(0).is_triu()
    for _ in range(2):
        x = fast.initial_guess() * (1 + 0.2 * rng.standard_normal(fast.nlp_size[0])) + 0.01 * rng.standard_normal(
            fast.nlp_size[0])
        p = np.array([7e3, 2e-5]) * rng.uniform(0.5, 2, 2)
        lam_f, lam_g = rng.uniform(0.5, 2), rng.standard_normal(fast.nlp_size[1])
        assert relative_error(ours["hess_lag"](x, p, lam_f, lam_g), auto["hess_lag"](x, p, lam_f, lam_g)) < 1e-8
        for name in ("jac_g", "grad_f"):
            for a, b in zip(ours[name](x, p), auto[name](x, p)):
                assert relative_error(a, b) < 1e-8, name
        # the parameter's column of the constraint Jacobian: one entry per collocation point (the elbow row)
        J = ours["jac_g"](x, p)[1]
        assert J[:, -1].nnz() == fast.grid.n_points


def test_the_optimal_constant_torque_zeroes_the_elbows_integrated_residual(pair):
    (arm, ocp), _ = pair
    sol = ocp.solve(WEIGHTS)
    assert sol.success, sol.status
    z = sol.trajectory.parameters["z_elbow"][0, 0]
    residual = sol.trajectory.controls_at_points("Q_H")[arm.elbow]
    mean_id = np.dot(ocp.grid.quadrature, ocp.sample["tau"][:, arm.elbow]) / ocp.grid.quadrature.sum()
    assert abs(np.dot(ocp.grid.quadrature, residual)) < 1e-6 * np.abs(residual).max()
    assert abs(z) > 0.1 and z == pytest.approx(mean_id, rel=0.05)  # about the mean elbow torque of the motion
