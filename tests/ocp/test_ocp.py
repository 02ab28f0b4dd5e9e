"""The optimal control problem on a short, exactly known E.FE motion: physics and optimality checks.

The motion is the synthetic generator's own E.FE trajectory (no noise), its torques from inverse dynamics, so
every quantity the OCP should reproduce is known exactly.
"""
import numpy as np
import pytest
from exomuscle.muscles.definition import MUSCLES
from exomuscle.ocp.costs import smooth_cbrt
from exomuscle.ocp.results import responses
from conftest import torque_term_held
from exomuscle.ocp.study_models import OCPSettings, prepare_ocp
from scipy.optimize import minimize

TIGHT = {"tol": 1e-10, "max_iter": 500}
STUDY_CR = {"p_T": 7.3e3, "p_Q": 1.5e-5, "p_Mu": 8.9e-9}  # Table 4.13


@pytest.fixture(scope="module", params=["collocation", "interval"])
def aom_solution(model, efe_data, request):
    ocp = prepare_ocp(model, efe_data, OCPSettings(model="aom", n_intervals=20, controls=request.param, ipopt=TIGHT))
    return ocp, ocp.solve({"p_T": 1e6, "p_Q": 1e-6})


@pytest.fixture(scope="module")
def amm_solution(model, efe_data):
    ocp = prepare_ocp(model, efe_data, OCPSettings(model="amm", cost="cr", n_intervals=20, ipopt=TIGHT))
    return ocp, ocp.solve(STUDY_CR)


@pytest.fixture(scope="module")
def amm_euler(model, efe_data):
    """Degree-1 Radau (one point per interval), where the controls' optimality is exactly the static problem."""
    ocp = prepare_ocp(model, efe_data, OCPSettings(model="amm", cost="cr", n_intervals=10, degree=1, ipopt=TIGHT))
    return ocp, ocp.solve(STUDY_CR)


def test_aom_with_large_tracking_weight_reproduces_inverse_dynamics(aom_solution):
    ocp, sol = aom_solution
    assert sol.success, sol.status
    U = sol.trajectory.controls["Q_H"]
    elbow = ocp.problem.context.elbow
    grid = ocp.grid
    if grid.controls == "collocation":
        # torques at the collocation points: the inverse-dynamics torques there, up to the tracking error
        expected = ocp.sample["tau"].T
        elbow_tol, worst_tol = 0.005, 0.02
    else:
        # constant torques can only match the interval means of the inverse-dynamics torque; every coordinate
        # within 6 %: the discretisation error (O(h²)), largest on the light shoulder-girdle bodies and in the
        # first interval, which starts from the identified state
        fine = grid.t_nodes[:-1, None] + grid.h * (np.arange(20) + 0.5)[None] / 20
        expected = ocp.data.at(fine.ravel())["tau"].reshape(fine.shape[0], 20, -1).mean(axis=1).T
        elbow_tol, worst_tol = 0.005, 0.06
    scale = np.sqrt(np.mean(expected**2, axis=1))
    err = np.sqrt(np.mean((U - expected) ** 2, axis=1)) / scale
    assert err[elbow] < elbow_tol
    assert err.max() < worst_tol
    assert responses(ocp, sol)["rmse_traj_mm"] < 0.1


def test_amm_muscles_produce_the_elbow_torque(amm_solution):
    """With the study's weights (Table 4.13) the muscles, not the joint, carry the elbow torque."""
    ocp, sol = amm_solution
    arm = ocp.problem.context
    assert sol.success, sol.status
    r = responses(ocp, sol)
    assert r["rrmse_q_pct"] < 5.0
    tau_elbow = ocp.sample["tau"][:, arm.elbow]
    assert r["residual_elbow_torque_rms_nm"] < 0.05 * np.sqrt(np.mean(tau_elbow**2))
    F = sol.trajectory.controls["F_M"]
    assert (F >= -1e-6).all() and (F <= arm.fmax[:, None] + 1e-6).all()


def test_crowninshield_forces_match_a_static_optimisation(amm_euler):
    """At one instant, with the states fixed, (Q_H, F) must minimise p_Q Σβ Q² + p_Mu Cr(F) subject to
    Q + Dᵀ F = ID(q, q̇, q̈): solve that with scipy and compare."""
    ocp, sol = amm_euler
    arm, points = ocp.problem.context, sol.trajectory.points
    k = 5
    q, v, a = points["q"][:, k], points["qd"][:, k], points["qdd"][:, k]
    tau = np.asarray(arm.sym.inverse_dynamics(q, v, a, ocp.sample["gravity"][k])).ravel()
    D = np.asarray(arm.geometry.moment_arms(q))  # (7, 12)
    beta = arm.prices
    p_Q, p_Mu = sol.weights["p_Q"], sol.weights["p_Mu"]
    scale = arm.fmax

    def cost(x):
        F = x * scale
        Q = tau - D.T @ F
        return 1e4 * (p_Q * np.sum(beta * Q**2) + p_Mu * np.sqrt(np.sum((F / arm.pcsa) ** 2)))

    res = minimize(cost, np.full(7, 0.05), method="L-BFGS-B", bounds=[(0, 1)] * 7,
                   options={"ftol": 1e-15, "gtol": 1e-12, "maxiter": 5000})
    F_static = res.x * scale
    F_ocp = sol.trajectory.controls["F_M"][:, k]
    assert F_ocp == pytest.approx(F_static, abs=0.01 * scale.max())
    assert cost(F_ocp / scale) == pytest.approx(res.fun, rel=1e-4)


def test_muscle_elbow_torque_is_moment_arms_times_forces(amm_euler):
    ocp, sol = amm_euler
    tau, d = ocp.problem.context.muscle_elbow_torque(sol)
    F = sol.trajectory.controls["F_M"]
    assert tau[3] == pytest.approx(d[3] @ F[:, 3])
    assert d.shape == (ocp.grid.n_points, len(MUSCLES))


def test_objective_terms_on_a_hand_computed_trajectory(model, efe_data):
    """Offset q by δ on one coordinate, hold Q_H at c and F at 0: T = δ²·t, Q = β c²·t, Fo = 7 x_s²·t."""
    ocp = prepare_ocp(model, efe_data, OCPSettings(model="amm", cost="fo", n_intervals=4))
    arm, traj = ocp.problem.context, ocp.unpack(ocp.initial_guess())
    delta, c = 0.01, 2.0
    traj.nodes["q"][arm.elbow] += delta
    traj.points["q"][arm.elbow] += delta
    traj.controls["Q_H"][:] = 0.0
    traj.controls["F_M"][:] = 0.0
    traj.controls["Q_H"][arm.elbow] = c
    terms = ocp.term_values(ocp.pack(traj))
    T, Q, Mu = terms["T"], terms["Q"], terms["Mu"]
    duration = ocp.grid.t_nodes[-1] - ocp.grid.t_nodes[0]
    assert T == pytest.approx(delta**2 * duration, rel=1e-9)
    assert Q == pytest.approx(arm.settings.pricing.beta_elbow * c**2 * duration, rel=1e-12)
    assert Mu == pytest.approx(len(MUSCLES) * 0.125**2 * duration, rel=1e-12)


def test_torque_weights_price_only_the_coordinates_they_name(model, efe_data):
    """torque_weights (exo.sizing's option): β 0 on the elbow, 4 on shoulder flexion, 1 on the rest; Q_H held at c on
    the elbow and shoulder flexion and at 2c on the wrist: Q = (4 + 4) c²·t."""
    settings = OCPSettings(model="aom", n_intervals=4, codegen=False,
                           torque_weights={"elbow_flexion": 0.0, "shoulder_flexion": 4.0})
    ocp = prepare_ocp(model, efe_data, settings)
    c = 1.5
    q, duration = torque_term_held(ocp, {"elbow_flexion": c, "shoulder_flexion": c, "wrist_flexion": 2 * c})
    assert q == pytest.approx(8 * c**2 * duration, rel=1e-12)
    with pytest.raises(KeyError, match=r"torque_weights: \['elbow'\] are not coordinates"):
        prepare_ocp(model, efe_data, OCPSettings(model="aom", n_intervals=4, codegen=False,
                                                 torque_weights={"elbow": 0.0}))


def test_smooth_cube_root_is_odd_and_exact_away_from_zero():
    s = np.array([-8.0, -1e-6, 0.0, 1e-6, 27.0, 1e12])
    y = np.asarray(smooth_cbrt(s, 1e-3), dtype=float).ravel()
    assert y[0] == pytest.approx(-2.0, rel=1e-6) and y[4] == pytest.approx(3.0, rel=1e-6)
    assert y[5] == pytest.approx(1e4, rel=1e-9)
    assert y[2] == 0.0 and y[1] == pytest.approx(-y[3])
