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


def test_torque_scaled_multiplies_p_T_by_the_square_and_nothing_else():
    weights = {"p_T": 1e3, "p_Q": 8e-6, "p_Mu": 2.5e-9, "p_dF": 3e-4}
    scaled, rule = tracked_weights(weights, "torque_scaled", 3.0)
    assert scaled == {**weights, "p_T": 9e3}
    assert rule == {"rule": "torque_scaled", "torque_scale": 3.0, "p_T_factor": 9.0}
    same, rule = tracked_weights(weights, "calibrated", 3.0)
    assert same == weights and rule["p_T_factor"] == 1.0


def test_bad_input_names_the_key_or_the_files(tmp_path):
    unloaded = torques(tmp_path / "u.csv", elbow_flexion=np.ones(11), shoulder_flexion=np.ones(11))
    with pytest.raises(ValueError, match="emg.tracking must be one of torque_scaled, calibrated, got 'tight'"):
        tracked_weights({"p_T": 1.0}, "tight", 1.0)
    partial = torques(tmp_path / "p.csv", elbow_flexion=np.ones(11))
    with pytest.raises(ValueError, match=r"p.csv: no torque of shoulder_flexion"):
        torque_scale(partial, unloaded)
    zero = torques(tmp_path / "z.csv", elbow_flexion=np.zeros(11), shoulder_flexion=np.zeros(11))
    with pytest.raises(ValueError, match="z.csv: every torque is zero"):
        torque_scale(unloaded, zero)
    pd.DataFrame({"time": TIME[:5], "elbow_flexion": 1.0, "shoulder_flexion": 1.0}).to_csv(tmp_path / "s.csv")
    with pytest.raises(ValueError, match="must share their times"):
        torque_scale(str(tmp_path / "s.csv"), unloaded)
