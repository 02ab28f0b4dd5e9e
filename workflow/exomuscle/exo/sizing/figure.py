"""The dynamic sizing at a glance (Table 5.1): per assisted user joint, each trial's RMS torque over the reference
trial's (the Control) task by task, and each motor's RMS torque over its nominal torque, the two conditions of
success a reader checks by eye (below 1 is success). A trial that failed any condition or did not converge is
marked on the axis."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

TASK_MARKERS = ("o", "s", "^", "D", "v")


def sizing_figure(sizing_csv: str, tasks_csv: str, reference: str, user_joints: list[str], out: str,
                  dpi: int = 120) -> None:
    trials = pd.read_csv(sizing_csv)
    per_task = pd.read_csv(tasks_csv)
    order = list(trials["trial"])
    x = np.arange(len(order))
    tasks = sorted(per_task["task"].unique())
    motors = sorted({c[len("motor_"):-len("_rms_nm")] for c in per_task.columns
                     if c.startswith("motor_") and c.endswith("_rms_nm")})
    nominal = {s: trials[f"motor_{s}_nominal_nm"] for s in motors if f"motor_{s}_nominal_nm" in trials}
    n = len(user_joints) + 1
    fig, axes = plt.subplots(1, n, figsize=(3.4 * n, 3.6), sharex=True)
    ref = per_task[per_task["trial"] == reference].set_index("task")
    for ax, joint in zip(axes, user_joints):
        for k, task in enumerate(tasks):
            rows = per_task[per_task["task"] == task].set_index("trial").reindex(order)
            ratio = rows[f"{joint}_rms_nm"] / ref.loc[task, f"{joint}_rms_nm"]
            ax.plot(x, ratio, TASK_MARKERS[k % len(TASK_MARKERS)] + "-", lw=0.8, ms=4, label=task)
        ax.axhline(1.0, color="k", lw=0.8, ls="--")
        ax.set_title(f"{joint}: RMS over {reference}", fontsize=9)
        ax.set_ylim(bottom=0.0)
    axes[0].set_ylabel("user RMS torque / reference")
    axes[0].legend(fontsize=7)
    ax = axes[-1]
    for s in motors:
        if s not in nominal:
            continue
        usage = trials[f"motor_{s}_max_task_rms_nm"] / nominal[s]
        ax.plot(x, usage, "o-", lw=0.8, ms=4, label=s)
    ax.axhline(1.0, color="k", lw=0.8, ls="--")
    ax.set_title("motors: largest task RMS over nominal", fontsize=9)
    ax.set_ylim(bottom=0.0)
    ax.legend(fontsize=6)
    for ax in axes:
        ax.set_xticks(x)
        ax.set_xticklabels(order, rotation=90, fontsize=7)
        for i, ok in enumerate(trials["success"]):
            if order[i] != reference:
                ax.get_xticklabels()[i].set_color("tab:green" if ok else "tab:red")
    fig.suptitle("Dynamic sizing (Table 5.1): trial labels green where every condition of success holds", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=dpi)
    plt.close(fig)
