"""The EMG solves' tracking priced against the hand load (exomuscle.emg.tracking), on hand-computed tables."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from exomuscle.emg.tracking import torque_scale, tracked_weights

TIME = np.linspace(0.0, 1.0, 11)


def torques(path, **columns) -> str:
    pd.DataFrame({"time": TIME, **columns}).to_csv(path, index=False)
    return str(path)


def test_the_scale_is_the_rms_ratio_over_every_coordinate(tmp_path):
    # unloaded: elbow 1 and shoulder 1 N·m throughout (RMS 1); loaded: elbow 3 and shoulder 4 (RMS sqrt(12.5))
    unloaded = torques(tmp_path / "u.csv", elbow_flexion=np.ones(11), shoulder_flexion=-np.ones(11))
    loaded = torques(tmp_path / "l.csv", elbow_flexion=3 * np.ones(11), shoulder_flexion=-4 * np.ones(11))
    assert torque_scale(loaded, unloaded) == pytest.approx(np.sqrt(12.5))
    assert torque_scale(unloaded, unloaded) == pytest.approx(1.0)


@pytest.mark.parametrize("cost, p_mu_factor", [("cr", 3.0), ("wen", 3.0), ("fo", 1.0)])
def test_torque_scaled_grows_every_term_by_the_square_of_the_scale(cost, p_mu_factor):
    """At s = 3: p_T (tracking, degree 0) times 9, p_Mu times 3 for the norms (degree 1), as calibrated for
    Forster's squares; p_Q and p_dF (degree 2) as calibrated, p_dF pinned by name (it would follow p_Mu)."""
    weights = {"p_T": 1e3, "p_Q": 8e-6, "p_Mu": 2.5e-9}
    scaled, rule = tracked_weights(weights, "torque_scaled", 3.0, cost, force_rate_weight=3e-4)
    assert scaled == pytest.approx({"p_T": 9e3, "p_Q": 8e-6, "p_Mu": 2.5e-9 * p_mu_factor, "p_dF": 3e-4}, rel=1e-12)
    assert rule == {"rule": "torque_scaled", "torque_scale": 3.0, "p_T_factor": 9.0, "p_Mu_factor": p_mu_factor}
    same, rule = tracked_weights(weights, "calibrated", 3.0, cost, force_rate_weight=3e-4)
    assert same == {**weights, "p_dF": 3e-4} and rule["p_T_factor"] == rule["p_Mu_factor"] == 1.0


def test_the_balance_keeps_a_scaled_optimum():
    """The rule's reason, on a one-joint case: minimise p_T (q − q0)² + p_Q Q² + p_Mu N(F) + p_dF F² with the
    torque τ = Q + F·d required, N the norm |F| (degree 1), written as F ≥ 0. Loading τ by s with the rule's
    weights gives the unloaded optimum times s in F and Q (the tracking term has no force in it)."""
    from scipy.optimize import minimize

    def optimum(w, tau):
        d = 0.04
        f = lambda x: w["p_Q"] * (tau - d * x[0]) ** 2 + w["p_Mu"] * abs(x[0]) + w["p_dF"] * x[0] ** 2
        x = minimize(f, [tau / d / 2], method="Nelder-Mead", options={"xatol": 1e-10, "fatol": 1e-16}).x[0]
        return x, tau - d * x

    base = {"p_T": 1.0, "p_Q": 1.0, "p_Mu": 0.05, "p_dF": 1e-4}
    F0, Q0 = optimum(base, 2.0)
    loaded, _ = tracked_weights(base, "torque_scaled", 3.0, "cr", force_rate_weight=base["p_dF"])
    F3, Q3 = optimum(loaded, 6.0)
    assert 0 < F0 and abs(Q0) > 0.01  # both carry part of the torque
    assert (F3, Q3) == pytest.approx((3 * F0, 3 * Q0), rel=1e-6)
    unbalanced, _ = tracked_weights(base, "calibrated", 3.0, "cr", force_rate_weight=base["p_dF"])
    assert optimum(unbalanced, 6.0)[0] > 3.05 * F0  # the muscle grows cheap: it takes over the residual's share


def test_bad_input_names_the_key_or_the_files(tmp_path):
    unloaded = torques(tmp_path / "u.csv", elbow_flexion=np.ones(11), shoulder_flexion=np.ones(11))
    with pytest.raises(ValueError, match="emg.tracking must be one of torque_scaled, calibrated, got 'tight'"):
        tracked_weights({"p_T": 1.0}, "tight", 1.0, "cr", 0.0)
    with pytest.raises(ValueError, match="muscle cost 'abc' is not one of cr, fo, wen"):
        tracked_weights({"p_T": 1.0, "p_Mu": 1.0}, "torque_scaled", 1.0, "abc", 0.0)
    partial = torques(tmp_path / "p.csv", elbow_flexion=np.ones(11))
    with pytest.raises(ValueError, match=r"p.csv: no torque of shoulder_flexion"):
        torque_scale(partial, unloaded)
    zero = torques(tmp_path / "z.csv", elbow_flexion=np.zeros(11), shoulder_flexion=np.zeros(11))
    with pytest.raises(ValueError, match="z.csv: every torque is zero"):
        torque_scale(unloaded, zero)
    pd.DataFrame({"time": TIME[:5], "elbow_flexion": 1.0, "shoulder_flexion": 1.0}).to_csv(tmp_path / "s.csv")
    with pytest.raises(ValueError, match="must share their times"):
        torque_scale(str(tmp_path / "s.csv"), unloaded)
