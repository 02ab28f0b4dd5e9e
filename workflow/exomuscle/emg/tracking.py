"""How the EMG solves price their terms against a hand load (config emg.tracking).

The weights are calibrated on an unloaded task: p_T against p_Q and p_Mu balances a tracking error in mm against
torques and forces of that task's size. A hand load multiplies the joint torques, and with them the forces, by a
factor s; each term then grows as s to its degree in the forces: the torque term (Q_H²) and the force-rate term
by s², Crowninshield's and Wen's muscle terms (a norm of the stresses) by s, Forster's (a sum of squares) by
about s², and the tracking term not at all. At the calibrated weights the loaded solves would buy torque with
tracking (a motion a fraction of a millimetre away whose accelerations spare the torques), and Crowninshield's and
Wen's muscles would become cheap against the residuals, so that the biarticular muscles carry the shoulder's
residual torque and the triceps cancel their elbow moment.

- `torque_scaled` (the default) keeps the calibrated balance: every weight times s^(2 − its term's degree), so
  that every term grows by s² and the unloaded solve's optimum, scaled by s, stays the loaded one's (as far as
  the load scales every torque alike): p_T times s², p_Mu times s for Crowninshield and Wen, p_Q, p_dF and
  Forster's p_Mu as calibrated. s is the RMS of the loaded inverse dynamics over the unloaded one's (every
  coordinate, the solved window), so the unloaded solve keeps its weights;
- `calibrated` solves every hand load at the calibrated weights as they are.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

CHOICES = ("torque_scaled", "calibrated")
# Each muscle cost's degree in the forces (exomuscle.ocp.costs): Eq. 4.7 and 4.9 are norms (Wen's co-contraction
# force x_s grows with the elbow torque too), Eq. 4.8 a sum of squares (its offset x_s aside).
MUSCLE_TERM_DEGREE = {"cr": 1, "fo": 2, "wen": 1}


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


def tracked_weights(weights: dict[str, float], choice: str, scale: float, cost: str,
                    force_rate_weight: float) -> tuple[dict[str, float], dict]:
    """The weights one loaded solve uses under `choice`, and what stats.json records of the rule.

    `force_rate_weight` is the unloaded solve's p_dF: it is given by name, since by default p_dF follows p_Mu
    (exomuscle.ocp.parts.RateTerm), which torque_scaled moves while the rate term, quadratic in the forces like
    the torque term, must stay as calibrated."""
    if choice not in CHOICES:
        raise ValueError(f"emg.tracking must be one of {', '.join(CHOICES)}, got {choice!r}")
    if cost not in MUSCLE_TERM_DEGREE:
        raise ValueError(f"muscle cost {cost!r} is not one of {', '.join(MUSCLE_TERM_DEGREE)}")
    scaled = choice == "torque_scaled"
    factors = {"p_T": scale**2 if scaled else 1.0,
               "p_Mu": scale ** (2 - MUSCLE_TERM_DEGREE[cost]) if scaled else 1.0}
    out = {**weights, "p_dF": float(force_rate_weight)}
    out.update({k: weights[k] * f for k, f in factors.items()})
    return out, {"rule": choice, "torque_scale": scale, "p_T_factor": factors["p_T"],
                 "p_Mu_factor": factors["p_Mu"]}
