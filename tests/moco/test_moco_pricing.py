"""Moco's reserves priced as our Crowninshield solve prices its generalised forces (exomuscle.moco.pricing).

The check is the one the formula claims: at a constant joint torque, our problem (p_Q (Q/τ)² + p_Mu √Σ(F/PCSA)²,
solved numerically) and Moco's (Σ (F/F_max)² + (Q/τ_M)², solved in closed form) split the torque alike between
two muscles and a reserve once τ_M is taken from our solution's stress norm."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from exomuscle.moco.pricing import equivalent_reserves, reserves_from_solve, stress_norm
from scipy.optimize import minimize

D = np.array([0.03, 0.05])           # moment arms (m)
PCSA_CM2 = np.array([4.5, 7.1])
KAPPA = 1.39e6                        # F_max/PCSA (N/m²)
FMAX = KAPPA * PCSA_CM2 * 1e-4        # N
WEIGHTS = {"p_Q": 8e-6, "p_Mu": 2.5e-9}
TAU = 0.5                             # our generalised force's optimal torque (N·m): it carries about a quarter
TORQUE = 4.0                          # N·m


def ours():
    """F1, F2, Q minimising our instant cost at TORQUE (numerically, from a feasible start)."""
    pcsa = PCSA_CM2 * 1e-4

    def cost(x):
        return WEIGHTS["p_Q"] * (x[2] / TAU) ** 2 + WEIGHTS["p_Mu"] * np.sqrt(np.sum((x[:2] / pcsa) ** 2))

    res = minimize(cost, [40.0, 40.0, 0.0], method="SLSQP", bounds=[(0, None), (0, None), (None, None)],
                   constraints=[{"type": "eq", "fun": lambda x: D @ x[:2] + x[2] - TORQUE}],
                   options={"ftol": 1e-16, "maxiter": 500})
    assert res.success
    return res.x


def moco(tau_m: float):
    """Moco's static optimum in closed form: F_k = d_k F_max,k² μ/2, Q = τ_M² μ/2, μ from the torque."""
    half_mu = TORQUE / (np.sum(D**2 * FMAX**2) + tau_m**2)
    return np.r_[D * FMAX**2 * half_mu, tau_m**2 * half_mu]


def test_equivalent_reserves_split_the_torque_as_ours():
    x = ours()
    norm = float(stress_norm(pd.DataFrame([x[:2]], columns=["a", "b"]), ["a", "b"], PCSA_CM2)[0])
    tau_m = equivalent_reserves(WEIGHTS, {"elbow_flexion": TAU}, norm, KAPPA)["elbow_flexion"]
    y = moco(tau_m)
    assert y == pytest.approx(x, rel=1e-4)
    assert 0.05 < x[2] / TORQUE < 0.95  # a case where the split is at stake, not all muscles or all reserve
    assert moco(100.0)[2] / TORQUE > 2 * x[2] / TORQUE  # Moco's fixed 100 N·m reserve would carry far more


def test_reserves_from_a_solve_take_its_weights_optimal_torques_and_mean_norm():
    forces = pd.DataFrame({"time": [0.0, 1.0], "BIClong": [10.0, 30.0], "BRA": [20.0, 60.0]})
    stats = {"cost": "cr", "weights": WEIGHTS,
             "generalised_forces": {"elbow_flexion": {"role": "reserve", "optimal_force_nm": TAU},
                                    "shoulder_flexion": {"role": "residual", "optimal_force_nm": 1.0}}}
    reserves, how = reserves_from_solve(stats, forces, ["BIClong", "BRA"], FMAX, PCSA_CM2)
    norm = np.mean(np.hypot(forces["BIClong"] / 4.5e-4, forces["BRA"] / 7.1e-4))
    assert how["mean_stress_norm_n_m2"] == pytest.approx(norm)
    factor = KAPPA * np.sqrt(WEIGHTS["p_Mu"] / (2 * WEIGHTS["p_Q"] * norm))
    assert reserves == pytest.approx({"elbow_flexion": TAU * factor, "shoulder_flexion": factor})
    with pytest.raises(ValueError, match="moco.variant solves 'fo'"):
        reserves_from_solve({**stats, "cost": "fo"}, forces, ["BIClong", "BRA"], FMAX, PCSA_CM2)
    with pytest.raises(ValueError, match="positive p_Q and p_Mu"):
        reserves_from_solve({**stats, "weights": {"p_Q": 1e-5, "p_Mu": 0.0}}, forces, ["BIClong", "BRA"], FMAX,
                            PCSA_CM2)
