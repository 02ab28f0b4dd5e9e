"""Figures shaped like the study's 5.5-5.7, one per task: (A) the muscles' elbow torque with each cost (solid) and
the elbow motor's torque (dashed, same colour) against inverse dynamics with the device's weight (black dashed) and
without it (grey dotted); (B-D) the seven forces per cost over F_max, with the functional-task stage's no-device
forces faint behind them, so the rise or fall of each force shows."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from exomuscle.exo.validation.solve import ELBOW, ELBOW_MOTOR  # noqa: E402
from exomuscle.muscles.definition import MUSCLES, load_parameters  # noqa: E402
from exomuscle.ocp.figures import COST_COLOURS  # noqa: E402

MUSCLE_COLOURS = dict(zip(MUSCLES, plt.get_cmap("tab10").colors))


def validation_figure(task: str, solves: dict[str, str], references: dict[str, str], id_csv: str, out: str,
                      dpi: int = 120) -> None:
    """solves, references: cost -> solve folder with the device / functional-task solve without it."""
    fmax = np.array([load_parameters()[m].peak_force for m in MUSCLES])
    id_table = pd.read_csv(id_csv)
    n = 1 + len(solves)
    fig, axes = plt.subplots(1, n, figsize=(4.3 * n, 3.9))
    ax = axes[0]
    ax.plot(id_table["time"], id_table[f"{ELBOW}_with_nm"], "k--", lw=1.5, label="ID with device")
    ax.plot(id_table["time"], id_table[f"{ELBOW}_without_nm"], ":", color="0.5", lw=1.2, label="ID without")
    for cost, folder in solves.items():
        colour = COST_COLOURS.get(f"amm-{cost}")
        m = pd.read_csv(Path(folder) / "elbow_moments.csv")
        motors = pd.read_csv(Path(folder) / "motors.csv")
        ax.plot(m["time"], m["net"], color=colour, lw=1.1, label=f"{cost}: muscles")
        ax.plot(motors["time"], motors[f"{ELBOW_MOTOR}_motor_torque_nm"], "--", color=colour, lw=1.1,
                label=f"{cost}: elbow motor")
    ax.axhline(0.0, color="0.8", lw=0.6)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("elbow flexion torque (N·m, + flexion)")
    ax.set_title(f"A. {task}: elbow torque", fontsize=10)
    ax.legend(fontsize=6)
    top = 0.0
    for k, (cost, folder) in enumerate(solves.items(), start=1):
        ax = axes[k]
        f = pd.read_csv(Path(folder) / "controls.csv")
        ref = pd.read_csv(Path(references[cost]) / "controls.csv") if cost in references else None
        for j, mus in enumerate(MUSCLES):
            c = MUSCLE_COLOURS[mus]
            if ref is not None:
                ax.plot(ref["time"], ref[mus] / fmax[j], color=c, lw=2.2, alpha=0.25)
            ax.plot(f["time"], f[mus] / fmax[j], color=c, lw=1.0, label=mus)
            top = max(top, float((f[mus] / fmax[j]).max()), float((ref[mus] / fmax[j]).max()) if ref is not None else 0)
        ax.set_title(f"{chr(65 + k)}. {cost}: F / F_max (faint: no device)", fontsize=10)
        ax.set_xlabel("time (s)")
    for ax in axes[1:]:
        ax.set_ylim(0, 1.05 * top if top > 0 else 1.0)
    axes[1].legend(fontsize=6)
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(out, dpi=dpi)
    plt.close(fig)
