"""The transcription's end and the force-rate term: the muscles' torque at t_f, the rate term's value and
derivatives, and the roughness every AMM solve records."""
import casadi as ca
import numpy as np
import pytest
from exomuscle.muscles.definition import MUSCLES
from exomuscle.ocp.results import responses
from exomuscle.ocp.study_models import OCPSettings, prepare_ocp

STUDY_CR = {"p_T": 7.3e3, "p_Q": 1.5e-5, "p_Mu": 8.9e-9}  # Table 4.13


def _end_solve(model, efe_data, fix_final_state):
    ocp = prepare_ocp(model, efe_data, OCPSettings(model="amm", cost="cr", n_intervals=20, force_rate_weight=0.0,
                                                   fix_final_state=fix_final_state))
    sol = ocp.solve(STUDY_CR)
    arm = ocp.problem.context
    tau, _ = arm.muscle_elbow_torque(sol)
    return ocp, sol, tau, ocp.sample["tau"][:, arm.elbow]


def test_the_muscles_carry_the_inverse_dynamics_torque_up_to_the_final_state(model, efe_data):
    """Radau's last collocation point is t_f. With the final state free, the solver bends the acceleration there
    (it moves only the untracked final velocity) and the muscles' elbow torque at t_f falls away from inverse
    dynamics; with the final state fixed at the identified one it stays within 3 % of it, as at the other points."""
    ocp, sol, tau, tau_id = _end_solve(model, efe_data, fix_final_state=False)
    assert sol.success, sol.status
    assert abs(tau[-1] - tau_id[-1]) > 0.2 * abs(tau_id[-1])  # the end effect, as it was
    ocp, sol, tau, tau_id = _end_solve(model, efe_data, fix_final_state=True)
    assert sol.success, sol.status
    assert abs(tau[-1] - tau_id[-1]) < 0.03 * abs(tau_id[-1])
    interior = np.sqrt(np.mean((tau[:-1] - tau_id[:-1]) ** 2)) / np.sqrt(np.mean(tau_id**2))
    assert abs(tau[-1] - tau_id[-1]) / np.sqrt(np.mean(tau_id**2)) < 3 * interior + 0.01
    # and the last node is where identification says
    final = ocp.data.at(np.array([ocp.grid.t_nodes[-1]]))
    assert sol.trajectory.nodes["q"][:, -1] == pytest.approx(final["q"][0], abs=1e-9)
    assert sol.trajectory.nodes["qd"][:, -1] == pytest.approx(final["qd"][0], abs=1e-9)


@pytest.fixture(scope="module")
def small_amm(model, efe_data):
    """A 4-interval Crowninshield problem, on CasADi's VM, its force-rate term on first differences."""
    return prepare_ocp(model, efe_data, OCPSettings(model="amm", cost="cr", n_intervals=4, codegen=False,
                                                    force_rate_order=1))


@pytest.mark.parametrize("controls", ["linear", "alternating"])
def test_the_force_rate_term_on_hand_computed_forces(small_amm, controls):
    """F = F_max·c·t gives Σ_k (c Δt_k)²/Δt_k = c² (t_last − t_first) per muscle; F = F_max·a·(−1)^k gives
    Σ_k (2a)²/Δt_k per muscle."""
    ocp = small_amm
    traj = ocp.unpack(ocp.initial_guess())
    t = ocp.grid.control_times
    fmax = ocp.problem.context.fmax[:, None]
    if controls == "linear":
        c = 0.3
        traj.controls["F_M"][:] = fmax * c * (t - t[0])[None, :]
        expected = len(MUSCLES) * c**2 * (t[-1] - t[0])
    else:
        a = 0.05
        traj.controls["F_M"][:] = fmax * a * (-1.0) ** np.arange(t.size)[None, :]
        expected = len(MUSCLES) * np.sum((2 * a) ** 2 / np.diff(t))
    assert ocp.term_values(ocp.pack(traj))["dF"] == pytest.approx(expected, rel=1e-12)


@pytest.fixture(scope="module")
def small_amm_second(model, efe_data):
    """small_amm with the second-difference rate term (ocp.force_rate_order 2)."""
    return prepare_ocp(model, efe_data, OCPSettings(model="amm", cost="cr", n_intervals=4, codegen=False,
                                                    force_rate_order=2))


@pytest.mark.parametrize("controls", ["linear", "quadratic", "alternating"])
def test_the_second_difference_rate_term_on_hand_computed_forces(small_amm_second, controls):
    """With v_k = ΔF_k/(F_max Δt_k): a linear F has constant v and costs nothing; F = F_max·c·t² has
    v_k = c (t_k + t_{k+1}), so each row is c (t_{k+1} − t_{k−1}) = 2 c Δt̄_k and the term Σ_k 4 c² Δt̄_k³;
    an alternating F_max·a·(−1)^k has v_k = ±2a/Δt_k of alternating sign, rows 2a (1/Δt_k + 1/Δt_{k−1})."""
    ocp = small_amm_second
    traj = ocp.unpack(ocp.initial_guess())
    t = ocp.grid.control_times
    dt = np.diff(t)
    mean_dt = 0.5 * (dt[1:] + dt[:-1])
    fmax = ocp.problem.context.fmax[:, None]
    c, a = 0.3, 0.05
    if controls == "linear":
        traj.controls["F_M"][:] = fmax * (0.1 + c * (t - t[0]))[None, :]
        expected = 0.0
    elif controls == "quadratic":
        traj.controls["F_M"][:] = fmax * c * (t**2)[None, :]
        expected = len(MUSCLES) * np.sum(4 * c**2 * mean_dt**3)
    else:
        traj.controls["F_M"][:] = fmax * a * (-1.0) ** np.arange(t.size)[None, :]
        expected = len(MUSCLES) * np.sum((2 * a * (1 / dt[1:] + 1 / dt[:-1])) ** 2 * mean_dt)
    assert ocp.term_values(ocp.pack(traj))["dF"] == pytest.approx(expected, rel=1e-10, abs=1e-14)


def test_a_rate_term_of_another_order_is_refused():
    from exomuscle.ocp.parts import RateTerm
    with pytest.raises(ValueError, match="rate term dF: order 3 is not 1 or 2"):
        RateTerm("dF", "p_dF", "F_M", order=3)


def test_the_force_rate_terms_derivatives_match_finite_differences(small_amm, rng):
    """With only the rate term weighted (p = (0, 0, 0, 1)), the structured f, gradient and Hessian are the rate
    term's: central differences of its value and of the gradient (exact but for rounding: it is quadratic)."""
    ocp = small_amm
    fns = ocp.derivative_fns
    weights = np.array([0.0, 0.0, 0.0, 1.0])
    w = ocp.initial_guess() * (1 + 0.2 * rng.standard_normal(ocp.nlp_size[0]))
    v = np.zeros(ocp.nlp_size[0])
    u = ocp.layout.offsets["U"]
    v[u:] = rng.standard_normal(v.size - u)  # the controls (the rate term depends on nothing else)
    f, grad = (np.asarray(a).ravel() for a in fns["grad_f"](w, weights))
    assert f[0] == pytest.approx(ocp.term_values(w)["dF"], rel=1e-12)
    step = 1e-3
    dF = [ocp.term_values(w + s * v)["dF"] for s in (step, -step)]
    assert grad @ v == pytest.approx((dF[0] - dF[1]) / (2 * step), rel=1e-7)
    H = np.asarray(ca.densify(fns["hess_lag"](w, weights, 1.0, np.zeros(ocp.nlp_size[1]))))
    H = H + np.triu(H, 1).T
    g = [np.asarray(fns["grad_f"](w + s * v, weights)[1]).ravel() for s in (step, -step)]
    assert np.abs(H @ v - (g[0] - g[1]) / (2 * step)).max() < 1e-7 * np.abs(H @ v).max()
    assert np.abs(H @ v).max() > 0


def test_every_amm_solve_records_its_roughness(small_amm):
    """stats.json's responses: each muscle's force roughness, its RMS over F_max, the largest roughness of the
    muscles above 1 % of F_max, and the muscles' elbow torque's; the rate weight defaults to the setting's."""
    ocp = small_amm
    sol = ocp.solve(STUDY_CR)
    assert sol.weights["p_dF"] == pytest.approx(OCPSettings().force_rate_weight, rel=1e-12)
    r = responses(ocp, sol)
    assert set(r["force_roughness"]) == set(MUSCLES) == set(r["rrms_fm_pct"])
    active = [r["force_roughness"][m] for m in MUSCLES if r["rrms_fm_pct"][m] > 1.0]
    assert active and r["force_roughness_max_active"] == max(active)
    assert r["muscle_elbow_torque_roughness"] >= 0
    assert "dF" in r["objective"] and r["objective"]["weighted"]["dF"] == pytest.approx(
        sol.weights["p_dF"] * r["objective"]["dF"])


def test_the_force_rate_weight_follows_the_muscle_weight(small_amm):
    """p_dF = force_rate_weight · p_Mu / p_Mu(Table 4.13): the smoothing keeps its share of the muscle term at
    another calibration's weights (an absolute p_dF decided the sharing where p_Mu is small), and the sharing
    at p_Mu·c with p_dF·c is that at (p_Mu, p_dF) with the other weights scaled by 1/c, to solver precision."""
    ocp = small_amm
    for factor in (1.0, 0.05, 20.0):
        p = ocp.parameters({**STUDY_CR, "p_Mu": STUDY_CR["p_Mu"] * factor})
        assert dict(zip(ocp.weight_names, p))["p_dF"] == pytest.approx(1e-3 * factor, rel=1e-12)
    explicit = dict(zip(ocp.weight_names, ocp.parameters({**STUDY_CR, "p_dF": 0.0})))
    assert explicit["p_dF"] == 0.0  # a weight given by name wins
    low = ocp.solve({"p_T": STUDY_CR["p_T"] * 20, "p_Q": STUDY_CR["p_Q"] * 20, "p_Mu": STUDY_CR["p_Mu"]})
    scaled = ocp.solve({**STUDY_CR, "p_Mu": STUDY_CR["p_Mu"] / 20})
    assert low.success and scaled.success
    F_low, F_scaled = (s.trajectory.controls["F_M"] for s in (low, scaled))
    assert np.abs(F_low - F_scaled).max() < 1e-2 * np.abs(F_low).max()
