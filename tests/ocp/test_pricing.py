"""The generalised forces' pricing (exomuscle.ocp.pricing): the study's Eq. 4.5 as one setting, optimal torques per
role, the errors, the torque term it gives the OCP, and a two-joint case solved by hand: a biarticular muscle beside
a residual, and which of them carries the proximal joint's torque at which price."""
import casadi as ca
import numpy as np
import pytest
from exomuscle.ocp.costs import crowninshield, forster
from exomuscle.ocp.pricing import Pricing
from conftest import torque_term_held
from exomuscle.ocp.study_models import OCPSettings, StudyModel, prepare_ocp

NAMES = ("shoulder_flexion", "elbow_flexion", "wrist_flexion")


def test_the_studys_pricing_is_eq_4_5():
    """β = 1000 on the elbow when muscles act (τ_opt = 1/√1000 N·m), 1 everywhere else and without muscles."""
    study = Pricing()
    assert study.optimal_forces(NAMES, muscles=True) == pytest.approx([1.0, 1000**-0.5, 1.0])
    assert study.optimal_forces(NAMES, muscles=False) == pytest.approx([1.0, 1.0, 1.0])
    assert study.roles(NAMES, muscles=True) == ["residual", "reserve", "residual"]
    assert study.roles(NAMES, muscles=False) == ["residual"] * 3


def test_optimal_torques_by_role_and_by_name():
    p = Pricing(pricing="optimal_force", reserves=("elbow_flexion",), reserve_nm=0.01, residual_nm=2.0,
                coordinates={"wrist_flexion": 5.0})
    assert p.optimal_forces(NAMES, muscles=True) == pytest.approx([2.0, 0.01, 5.0])
    # without muscles nothing is a reserve
    assert p.optimal_forces(NAMES, muscles=False) == pytest.approx([2.0, 2.0, 5.0])


def test_bad_pricing_is_refused_naming_the_key():
    with pytest.raises(ValueError, match="pricing: 'moco' is not one of"):
        Pricing(pricing="moco")
    with pytest.raises(ValueError, match=r"optimal_force_nm.reserve: must be positive, got 0.0"):
        Pricing(pricing="optimal_force", reserve_nm=0.0)
    with pytest.raises(ValueError, match="coordinates price Q_H by its optimal torque: set pricing: optimal_force"):
        Pricing(coordinates={"elbow_flexion": 1.0})
    with pytest.raises(KeyError, match=r"reserves: \['elbow'\] are not coordinates of the model"):
        Pricing(reserves=("elbow",)).roles(NAMES, muscles=True)


def test_a_reserve_needs_a_muscle_that_crosses_its_coordinate(model):
    settings = OCPSettings(model="amm", n_intervals=4, codegen=False,
                           pricing=Pricing(pricing="optimal_force", reserves=("elbow_flexion", "wrist_flexion")))
    with pytest.raises(ValueError, match=r"no muscle of the model crosses \['wrist_flexion'\]"):
        StudyModel(model, settings)


def test_the_torque_term_is_the_sum_of_squared_torques_over_their_optimal_torques(model, efe_data):
    """Q_H held at c on the elbow (a reserve, τ_opt 0.05), c on shoulder flexion (a residual, 2) and 2c on the wrist
    (named, 4): Q = ((c/0.05)² + (c/2)² + (2c/4)²)·t."""
    pricing = Pricing(pricing="optimal_force", reserve_nm=0.05, residual_nm=2.0, coordinates={"wrist_flexion": 4.0})
    ocp = prepare_ocp(model, efe_data, OCPSettings(model="amm", cost="fo", n_intervals=4, codegen=False,
                                                   pricing=pricing))
    c = 1.5
    q, duration = torque_term_held(ocp, {"elbow_flexion": c, "shoulder_flexion": c, "wrist_flexion": 2 * c})
    assert q == pytest.approx(((c / 0.05) ** 2 + (c / 2) ** 2 + (2 * c / 4) ** 2) * duration, rel=1e-12)
    assert ocp.problem.info["generalised_forces"]["elbow_flexion"] == {"role": "reserve", "optimal_force_nm": 0.05}


# --- a two-joint case by hand ----------------------------------------------------------------------------------------
# The proximal joint (shoulder) needs TAU N·m, the distal one (elbow) none. A biarticular muscle B (moment arms R1 at
# the shoulder, R2 at the elbow) can carry the shoulder's torque, but its elbow moment must then be cancelled by a
# monoarticular extensor T (moment arm -RT) or by the elbow's reserve; the shoulder's residual stands beside it.
TAU, R1, R2, RT = 5.0, 0.025, 0.036, 0.021
B_MAX, T_MAX = 624.3, 624.3
PCSA_B, PCSA_T = 4.5e-4, 4.5e-4
P_Q = 1.5e-5
P_MU = {"fo": 8.0e-4, "cr": 8.9e-9}  # the study's weights (Table 4.13) of Forster's and Crowninshield's cost


def solve_two_joint(pricing: Pricing, cost: str, elbow_reserve: bool = True) -> dict[str, float]:
    """min p_Q Σ (Q_j/τ_opt,j)² + p_Mu Ω(B, T) s.t. R1 B + Q_s = TAU, R2 B - RT T + Q_e = 0 (IPOPT, tight)."""
    tau_opt = pricing.optimal_forces(("shoulder_flexion", "elbow_flexion"), muscles=True)
    x = ca.SX.sym("x", 2)  # B, T in units of F_max
    F = x * ca.DM([B_MAX, T_MAX])
    q_shoulder = TAU - R1 * F[0]
    q_elbow = (RT * F[1] - R2 * F[0]) if elbow_reserve else 0
    muscle = (forster(F, ca.DM([B_MAX, T_MAX]), xs=0.0) if cost == "fo"
              else crowninshield(F, ca.DM([PCSA_B, PCSA_T])))
    f = P_Q * ((q_shoulder / tau_opt[0]) ** 2 + (q_elbow / tau_opt[1]) ** 2) + P_MU[cost] * muscle
    g = [] if elbow_reserve else [RT * F[1] - R2 * F[0]]
    solver = ca.nlpsol("s", "ipopt", {"x": x, "f": 1e6 * f, "g": ca.vertcat(*g)},
                       {"ipopt.print_level": 0, "print_time": False, "ipopt.tol": 1e-12})
    sol = solver(x0=[0.01, 0.01], lbx=0, ubx=1, lbg=0, ubg=0)
    assert solver.stats()["success"], solver.stats()["return_status"]
    B, T = np.asarray(sol["x"]).ravel() * [B_MAX, T_MAX]
    return {"B": B, "T": T, "share": R1 * B / TAU}


@pytest.mark.parametrize("residual_nm", [0.3, 1.0, 3.0, 10.0])
def test_quadratic_muscle_cost_shares_the_proximal_torque_by_the_price_ratio(residual_nm):
    """With Ω = Σ (F/F_max)², eliminating the torques: T balances B's elbow moment against the reserve,
    T = a_e RT R2 B/(a_e RT² + m_T), which makes B's effective price m = m_B + R2² a_e m_T/(a_e RT² + m_T); then
    B = a_s R1 TAU/(a_s R1² + m) and the muscle's share of the shoulder torque is a_s R1²/(a_s R1² + m), with
    a_j = p_Q/τ_opt,j² and m_k = p_Mu/F_max,k². It is one half where the residual's τ_opt is R1 √(p_Q/m)."""
    pricing = Pricing(pricing="optimal_force", reserve_nm=0.01, residual_nm=residual_nm)
    a_s, a_e = P_Q / residual_nm**2, P_Q / 0.01**2
    m_b, m_t = P_MU["fo"] / B_MAX**2, P_MU["fo"] / T_MAX**2
    m = m_b + R2**2 * a_e * m_t / (a_e * RT**2 + m_t)
    expected_b = a_s * R1 * TAU / (a_s * R1**2 + m)
    got = solve_two_joint(pricing, "fo")
    assert got["B"] == pytest.approx(expected_b, rel=1e-6)
    assert got["T"] == pytest.approx(a_e * RT * R2 * expected_b / (a_e * RT**2 + m_t), rel=1e-6)
    half = R1 * np.sqrt(P_Q / m)
    assert (got["share"] > 0.5) == (residual_nm < half)  # a dearer residual (smaller τ_opt) hands the muscle more


def test_crowninshields_muscle_takes_none_of_the_shoulder_below_a_price():
    """With Crowninshield's Ω = √Σ (F/PCSA)² and no elbow reserve, T = R2 B/RT and Ω = g B, g = √(1/PCSA_B² +
    (R2/(RT PCSA_T))²): the cost a_s (TAU - R1 B)² + p_Mu g B is least at B = (2 a_s R1 TAU - p_Mu g)/(2 a_s R1²),
    or 0 where that is negative. The residual keeps the whole shoulder while τ_opt² ≥ 2 p_Q R1 TAU/(p_Mu g)."""
    g, p_mu = np.sqrt(1 / PCSA_B**2 + (R2 / (RT * PCSA_T)) ** 2), P_MU["cr"]
    threshold = np.sqrt(2 * P_Q * R1 * TAU / (p_mu * g))
    for residual_nm in (0.5 * threshold, 0.9 * threshold):
        a_s = P_Q / residual_nm**2
        got = solve_two_joint(Pricing(pricing="optimal_force", residual_nm=residual_nm), "cr", elbow_reserve=False)
        assert got["B"] == pytest.approx((2 * a_s * R1 * TAU - p_mu * g) / (2 * a_s * R1**2), rel=1e-5)
        assert got["T"] == pytest.approx(R2 * got["B"] / RT, rel=1e-6)
    none = solve_two_joint(Pricing(pricing="optimal_force", residual_nm=1.1 * threshold), "cr", elbow_reserve=False)
    assert none["B"] < 1e-6 * B_MAX
