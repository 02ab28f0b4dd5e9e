"""Shared parameters (ocp.shared): two motions, one constant elbow torque z for both.

The joint optimum satisfies d/dz Σ_i p_Q ∫ |Q_H,i|² = 0: the elbow residuals' quadratures sum to zero over the two
motions, while each alone does not vanish (each motion's own optimum differs); a single OCP through the shared
NLP gives its own solve's solution."""
import numpy as np
import pytest
from exomuscle.ocp.engine import OCP
from exomuscle.ocp.shared import SharedParameters
from exomuscle.ocp.study_models import OCPSettings, StudyModel
from exomuscle.ocp.task_data import TaskData
from test_ocp_parameters import WEIGHTS, constant_elbow_torque


def halves(data: TaskData) -> list[TaskData]:
    n = len(data.time) // 2
    cut = [slice(0, n + 1), slice(n, None)]
    return [TaskData(data.time[s], data.q[s], data.qd[s], data.qdd[s], data.tau[s], data.gravity[s], data.names)
            for s in cut]


@pytest.fixture(scope="module")
def two(model, efe_data):
    settings = OCPSettings(model="aom", n_intervals=3, codegen=False, ipopt={"tol": 1e-10})
    arm = StudyModel(model, settings)
    problem = arm.problem().with_part(constant_elbow_torque(arm))
    return arm, [OCP(problem, d, settings.transcription()) for d in halves(efe_data)]


def elbow_quadrature(arm, sol) -> float:
    return float(np.dot(sol.ocp.grid.quadrature, sol.trajectory.controls_at_points("Q_H")[arm.elbow]))


def test_one_parameter_for_two_motions(two):
    arm, ocps = two
    shared = SharedParameters(ocps)
    assert shared.n_w == sum(o.layout.n_w for o in ocps) - 1
    sols = shared.solve(WEIGHTS)
    assert all(s.success for s in sols), sols[0].status
    z = [s.trajectory.parameters["z_elbow"][0, 0] for s in sols]
    assert z[0] == z[1]
    alone = [o.solve(WEIGHTS) for o in ocps]
    z_alone = [s.trajectory.parameters["z_elbow"][0, 0] for s in alone]
    assert abs(z_alone[0] - z_alone[1]) > 0.1  # the motions want different torques
    assert min(z_alone) < z[0] < max(z_alone)
    scale = max(abs(elbow_quadrature(arm, s)) for s in sols)
    assert abs(sum(elbow_quadrature(arm, s) for s in sols)) < 1e-6 * scale
    assert scale > 1e-3  # each alone is not at its own optimum


def test_a_single_ocp_through_the_shared_nlp_is_its_own_solve(two):
    _, ocps = two
    sol = SharedParameters(ocps[:1]).solve(WEIGHTS)[0]
    own = ocps[0].solve(WEIGHTS)
    assert sol.success
    np.testing.assert_allclose(sol.w, own.w, atol=1e-6)
    assert sol.terms["Q"] == pytest.approx(own.terms["Q"], rel=1e-6)
