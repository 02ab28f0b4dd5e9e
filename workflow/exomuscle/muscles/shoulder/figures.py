"""Figures of the shoulder-muscle validation: ours against OpenSim along the tasks' frames and the sweeps."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from exomuscle.muscles.shoulder.definition import MUSCLES, validated_coordinates  # noqa: E402

COORDINATE_COLOUR = {"shoulder_flexion": "tab:blue", "shoulder_abduction": "tab:orange",
                     "shoulder_rotation": "tab:green", "elbow_flexion": "tab:purple", "pro_sup": "tab:brown"}


def _grid():
    fig, axes = plt.subplots(3, 6, figsize=(20, 9))
    return fig, axes.ravel()


def _save(fig, out, dpi, title):
    fig.suptitle(title)
    fig.tight_layout()
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=dpi)
    plt.close(fig)


def task_figure(curves: pd.DataFrame, quantity: str, out: str | Path, dpi: int = 120) -> None:
    """quantity 'length' or 'moment_arm': along the validation frames of the four tasks, one after the other
    (ours: lines; OpenSim: dots; grey: poses where OpenSim's path is broken)."""
    fig, axes = _grid()
    for ax, muscle in zip(axes, MUSCLES):
        c = curves[(curves["muscle"] == muscle) & (curves["set"] == "task")].reset_index(drop=True)
        x = np.arange(len(c))
        series = [("length_m", "length_m", "k")] if quantity == "length" else [
            (f"moment_arm_{k}_m", f"moment_arm_{k}_m", COORDINATE_COLOUR[k]) for k in validated_coordinates(muscle)]
        for ours, ref, colour in series:
            ax.plot(x, 100 * c[ours], color=colour, lw=1.2, label=ours.replace("moment_arm_", "").replace("_m", ""))
            ax.plot(x, 100 * c[f"reference_{ref}"], ".", color=colour, ms=2)
        for b in np.flatnonzero(c["reference_broken"].to_numpy()):
            ax.axvline(b, color="0.85", lw=0.8, zorder=0)
        for start in np.flatnonzero(c["source"].ne(c["source"].shift()).to_numpy())[1:]:
            ax.axvline(start - 0.5, color="k", lw=0.5, ls=":")
        if quantity == "moment_arm":
            lo, hi = np.nanpercentile(100 * c[[s[1] for s in series]].to_numpy(), [1, 99])
            ax.set_ylim(min(lo, -0.5) - 0.5, max(hi, 0.5) + 0.5)
            ax.legend(fontsize=6, loc="best")
        ax.set_title(muscle, fontsize=10)
        ax.set_xlabel("validation frame (tasks " + ", ".join(c["source"].unique()) + ")", fontsize=7)
        ax.set_ylabel(("length" if quantity == "length" else "moment arm -dL/dq") + " (cm)", fontsize=7)
        ax.tick_params(labelsize=7)
    what = "Musculotendon length" if quantity == "length" else "Moment arms about the validated coordinates"
    _save(fig, out, dpi, f"{what}: ours (lines) against OpenSim on MoBL-ARMS (dots) at the tasks' frames; "
                         "grey: OpenSim's path broken")


def sweep_figure(curves: pd.DataFrame, poses: pd.DataFrame, out: str | Path, dpi: int = 120) -> None:
    """Each validated moment arm against its own coordinate, swept with the others at the neutral pose."""
    fig, axes = _grid()
    for ax, muscle in zip(axes, MUSCLES):
        for k in validated_coordinates(muscle):
            c = curves[(curves["muscle"] == muscle) & (curves["set"] == "sweep") & (curves["source"] == k)]
            angle = np.rad2deg(poses.set_index("pose").loc[c["pose"], k].to_numpy())
            colour = COORDINATE_COLOUR[k]
            ax.plot(angle, 100 * c[f"moment_arm_{k}_m"], color=colour, lw=1.2, label=k)
            ax.plot(angle, 100 * c[f"reference_moment_arm_{k}_m"], "--", color=colour, lw=1.0)
        ax.set_title(muscle, fontsize=10)
        ax.set_xlabel("swept coordinate (deg, project's convention)", fontsize=7)
        ax.set_ylabel("moment arm -dL/dq (cm)", fontsize=7)
        ax.legend(fontsize=6, loc="best")
        ax.tick_params(labelsize=7)
    _save(fig, out, dpi, "Moment arms along one-coordinate sweeps (others neutral, elbow 90 deg): ours (solid) "
                         "against OpenSim on MoBL-ARMS (dashed)")
