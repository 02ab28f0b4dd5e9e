"""One figure per cost: each group's EMG envelope and the cost's summed force at every hand load, on one time axis.

Everything is normalised to its own peak (the envelope to the whole recording's, a force to its solve's), so the
figure compares timing and shape, not amplitude. The EMG's bursts (above the onset threshold) are shaded; the
legend gives each solve's r and lag from comparison.csv; a non-converged solve is dashed.
"""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from exomuscle.core.vocabulary import COST_NAMES  # noqa: E402
from exomuscle.emg.comparison import GROUPS  # noqa: E402
from exomuscle.emg.stage import solve_forces  # noqa: E402
from exomuscle.emg.timing import MUSCLE_GROUPS, on_off  # noqa: E402


def cost_figure(cost: str, envelopes_csv: str, comparison_csv: str, solves: dict[float, str], onoff: dict,
                out_png: str, dpi: int) -> None:
    """solves: hand load (kg) -> solve folder of this cost."""
    emg = pd.read_csv(envelopes_csv)
    table = pd.read_csv(comparison_csv)
    table = table[table["cost"] == cost]
    fig, axes = plt.subplots(len(GROUPS), 1, figsize=(8, 5.5), sharex=True)
    colours = plt.cm.viridis(np.linspace(0.0, 0.85, max(len(solves), 1)))
    t = emg["time"].to_numpy()
    for ax, group in zip(axes, GROUPS):
        for on, off in on_off(t, emg[group].to_numpy(), **onoff):
            ax.axvspan(on, off, color="0.9", zorder=0)
        ax.plot(t, emg[group], color="k", lw=2.2, label=f"EMG envelope ({group})")
        for colour, (load, folder) in zip(colours, sorted(solves.items())):
            forces, stats = solve_forces(folder)
            summed = forces[list(MUSCLE_GROUPS[group])].sum(axis=1).to_numpy()
            row = table[(table["hand_load_kg"] == load) & (table["muscle_group"] == group)]
            peak = float(summed.max())
            label = f"{load:g} kg: peak {peak:.0f} N"
            if len(row) and bool(row["force_silent"].iloc[0]):
                label += ", silent"
            elif len(row):
                label += f", r {row['correlation'].iloc[0]:.2f}, lag {row['lag_s'].iloc[0]:+.2f} s"
            ax.plot(forces["time"], summed / peak if peak > 0 else summed, color=colour, lw=1.3,
                    ls="-" if stats["success"] else "--", label=label + ("" if stats["success"] else " (not conv.)"))
        ax.set_ylabel(f"{group}\n(normalised to peak)")
        ax.set_ylim(-0.05, 1.1)
        ax.legend(fontsize=7, loc="upper right", framealpha=0.85)
    axes[-1].set_xlabel("time in the recording (s)")
    axes[0].set_title(f"{COST_NAMES[cost]}: summed muscle forces against the EMG envelopes (shaded: EMG bursts)",
                      fontsize=10)
    fig.tight_layout()
    fig.savefig(out_png, dpi=dpi)
    plt.close(fig)
