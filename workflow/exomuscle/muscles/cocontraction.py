"""The elbow's co-contraction, which the study saw but did not measure, from a solve's tables of the muscles' moments
about the elbow (exomuscle.muscles.moments) and of their forces, so that the functional tasks and the exoskeleton's
validation measure it the same way. At each instant the muscles whose moment opposes the net muscle moment are the
antagonists, and

    antagonist share = ∫ Σ_antagonists |d_k F_k| dt / ∫ Σ_all |d_k F_k| dt · 100 %

(muscles.sharing, on the table's muscles and times), 0 when every active muscle pulls the way the joint turns
(Crowninshield's cost, which never pays for an opposing force), up to 50 % when the opposing moments cancel the
agonists'. Beside it, the study's own phrasing: the triceps' force (its three heads) while the muscles' elbow torque
is a flexion torque, as an RMS over that time.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from exomuscle.muscles import sharing
from exomuscle.muscles.definition import MUSCLES

TRICEPS = ("TRIlong", "TRIlat", "TRImed")


def _integral(t: np.ndarray, y: np.ndarray) -> float:
    return float(np.trapezoid(y, t)) if len(t) > 1 else float(y.sum())


def trapezoid_weights(t: np.ndarray) -> np.ndarray | None:
    """The trapezoidal rule's weight of each sample (None for a single sample: a plain sum)."""
    if len(t) < 2:
        return None
    dt = np.diff(t)
    w = np.zeros(len(t))
    w[:-1] += dt / 2
    w[1:] += dt / 2
    return w


def antagonist_share_pct(moments: pd.DataFrame) -> float | None:
    """The antagonists' share of the total absolute muscle moment over the motion (%, muscles.sharing, by the
    trapezoidal rule over the table's times); None without moment."""
    return sharing.antagonist_share_pct(moments[list(MUSCLES)].to_numpy(),
                                        trapezoid_weights(moments["time"].to_numpy()))


def triceps_in_flexion(moments: pd.DataFrame, forces: pd.DataFrame) -> dict:
    """RMS of the triceps' summed force (N) over the instants where the net muscle moment flexes the elbow, and
    the fraction of the motion's time that is (forces: the acting force per muscle at the moments' times)."""
    t = moments["time"].to_numpy()
    flexion = moments["net"].to_numpy() > 0
    triceps = forces[list(TRICEPS)].to_numpy().sum(axis=1)
    rms = float(np.sqrt(np.mean(triceps[flexion] ** 2))) if flexion.any() else None
    duration = t[-1] - t[0] if len(t) > 1 else 0.0
    share = _integral(t, flexion.astype(float)) / duration if duration > 0 else float(flexion.mean())
    return {"triceps_rms_in_flexion_n": rms, "flexion_time_fraction": float(share)}


def cocontraction(moments: pd.DataFrame, forces: pd.DataFrame) -> dict:
    """The elbow's co-contraction measures of one solve with the device (the exoskeleton's validation writes them
    into its stats.json): the antagonist share and the triceps' force while the elbow flexes."""
    return {"antagonist_share_pct": antagonist_share_pct(moments), **triceps_in_flexion(moments, forces)}
