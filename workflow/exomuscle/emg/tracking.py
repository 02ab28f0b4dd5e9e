"""How the EMG solves price tracking against a hand load (config emg.tracking).

The weights are calibrated on an unloaded task: p_T against p_Q and p_Mu balances a tracking error in mm against
torques and forces of that task's size. A hand load multiplies the joint torques by a factor s, and with them the
torque term (Q_H²) and Crowninshield's and Wen's muscle terms by s² (Forster's roughly so), while the tracking term
does not change. At the calibrated p_T the loaded solves then buy torque with tracking: a motion a fraction of a
millimetre away whose accelerations spare the torques, so the muscles no longer carry the recorded motion's load.

- `torque_scaled` (the default) keeps the calibrated balance: p_T times s², with s the RMS of the loaded inverse
  dynamics over the unloaded one's (every coordinate, the solved window), so the unloaded solve keeps its weights;
- `calibrated` solves every hand load at the calibrated weights as they are.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

CHOICES = ("torque_scaled", "calibrated")


def torque_scale(loaded_csv: str, unloaded_csv: str) -> float:
    """s: the RMS of the loaded torques over the unloaded ones', over every coordinate and the times both share."""
    loaded, unloaded = pd.read_csv(loaded_csv), pd.read_csv(unloaded_csv)
    coordinates = [c for c in unloaded.columns if c != "time"]
    missing = sorted(set(coordinates) - set(loaded.columns))
    if missing:
        raise ValueError(f"{loaded_csv}: no torque of {', '.join(missing)} (the unloaded {unloaded_csv} has them)")
    if len(loaded) != len(unloaded) or not np.allclose(loaded["time"], unloaded["time"]):
        raise ValueError(f"{loaded_csv} and {unloaded_csv}: the loaded and unloaded inverse dynamics must share their "
                         f"times (the same identified window)")
    rms_unloaded = float(np.sqrt(np.mean(unloaded[coordinates].to_numpy() ** 2)))
    if not rms_unloaded > 0:
        raise ValueError(f"{unloaded_csv}: every torque is zero, so no hand load can be scaled against it")
    return float(np.sqrt(np.mean(loaded[coordinates].to_numpy() ** 2))) / rms_unloaded


def tracked_weights(weights: dict[str, float], choice: str, scale: float) -> tuple[dict[str, float], dict]:
    """The weights one loaded solve uses under `choice`, and what stats.json records of the rule."""
    if choice not in CHOICES:
        raise ValueError(f"emg.tracking must be one of {', '.join(CHOICES)}, got {choice!r}")
    factor = scale**2 if choice == "torque_scaled" else 1.0
    return {**weights, "p_T": weights["p_T"] * factor}, {"rule": choice, "torque_scale": scale, "p_T_factor": factor}
