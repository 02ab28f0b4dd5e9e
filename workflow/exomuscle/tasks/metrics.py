"""What the study compares between costs beyond each solve's own responses (rRMS_FM, Eq. 4.17, is one: stats.json,
exomuscle.ocp.study_models), and what drives the co-contraction it saw (measured in exomuscle.muscles.cocontraction)
where it appears: the share of the shoulder's flexion torque (inverse dynamics) that the muscles carry. Only BIClong
and TRIlong cross the shoulder, so where the residual shoulder torques are weighted heavily against the muscles
(p_Q/p_Mu large) the solver makes BIClong a shoulder flexor and cancels its elbow moment with the monoarticular
triceps heads: co-contraction at the elbow, agonist work at the shoulder.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

SHOULDER = "shoulder_flexion"


def shoulder_flexion_by_muscles_pct(shoulder_moments: pd.DataFrame, torques: pd.DataFrame) -> float | None:
    """RMS of the muscles' moment about shoulder flexion over RMS of the inverse-dynamics shoulder flexion torque
    (%; torques: time and shoulder_flexion, interpolated at the moments' times); None without that torque."""
    t = shoulder_moments["time"].to_numpy()
    tau = np.interp(t, torques["time"].to_numpy(), torques[SHOULDER].to_numpy())
    rms_tau = float(np.sqrt(np.mean(tau**2)))
    if rms_tau <= 0:
        return None
    return 100.0 * float(np.sqrt(np.mean(shoulder_moments["net"].to_numpy() ** 2))) / rms_tau
