"""Figures like the study's 4.6 (simulated vs identified wrist path) and 4.10 (elbow torque and muscle forces)."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from exomuscle.muscles.definition import MUSCLES  # noqa: E402

COST_COLOURS = {"amm-cr": "tab:cyan", "amm-fo": "tab:purple", "amm-wen": "tab:red", "aom": "tab:blue"}


def _save(fig, out, dpi):
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(out, dpi=dpi)
    plt.close(fig)


def wrist_path(paths: dict[str, pd.DataFrame], reference: pd.DataFrame, out: str, dpi: int = 120) -> None:
    """paths: variant -> (time, x, y, z) of the solution's wrist; reference: the identified one (m)."""
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.6))
    for i, axis in enumerate("xyz"):
        ax = axes[i]
        ax.plot(reference["time"], 1000 * reference[axis], "--", color="purple", lw=1.6, label="identified")
        for variant, p in paths.items():
            ax.plot(p["time"], 1000 * p[axis], color=COST_COLOURS.get(variant), lw=1.0, label=variant)
        ax.set_xlabel("time (s)")
        ax.set_ylabel(f"wrist {axis} (mm, thorax frame)")
    ax = axes[3]
    ax.plot(1000 * reference["x"], 1000 * reference["y"], "--", color="purple", lw=1.6, label="identified")
    for variant, p in paths.items():
        ax.plot(1000 * p["x"], 1000 * p["y"], color=COST_COLOURS.get(variant), lw=1.0, label=variant)
    ax.set_xlabel("anterior x (mm)")
    ax.set_ylabel("superior y (mm)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=7)
    fig.suptitle("Wrist path: optimal control solutions (solid) against the identified kinematics (dashed)")
    _save(fig, out, dpi)


def elbow_torque_and_forces(torques: dict[str, pd.DataFrame], reference: pd.DataFrame,
                            forces: dict[str, pd.DataFrame], fmax: np.ndarray, out: str, dpi: int = 120) -> None:
    """A: Σ d_k F_k per cost vs inverse dynamics; B-D: F/F_max per muscle, one panel per cost."""
    n = 1 + len(forces)
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 3.8))
    ax = axes[0]
    ax.plot(reference["time"], reference["tau"], "k--", lw=1.6, label="inverse dynamics")
    for variant, t in torques.items():
        ax.plot(t["time"], t["tau"], color=COST_COLOURS.get(variant), lw=1.1, label=variant)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("elbow flexion torque (N·m)")
    ax.set_title("A. muscles' elbow torque", fontsize=10)
    ax.legend(fontsize=7)
    for k, (variant, f) in enumerate(forces.items(), start=1):
        ax = axes[k]
        for j, m in enumerate(MUSCLES):
            if "time_start" in f:  # constant per interval
                ax.step(f["time_start"], f[m] / fmax[j], where="post", lw=1.0, label=m)
            else:
                ax.plot(f["time"], f[m] / fmax[j], lw=1.0, label=m)
        ax.set_title(f"{chr(65 + k)}. {variant}: F / F_max", fontsize=10)
        ax.set_xlabel("time (s)")
        ax.set_ylim(bottom=0)
    axes[1].legend(fontsize=7)
    _save(fig, out, dpi)
