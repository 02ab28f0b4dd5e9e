"""The misalignment sweep against the offset: one column per line of the sweep (an axis group's translation, its
rotation), one row per measure (C with the study's value dashed, Σ rRMS_FM with its no-device value dotted, the
antagonist share (left out where the forces have vanished), the forearm motors' spurious torque, the braces' RMS
force), every axis from zero; one colour per cost, one marker per task, solid lines for rigid braces and dash-dotted
ones with open markers for compliant braces (exo.device.compliant); a failed solve is ringed in red, so it is seen
and not read as a result."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from exomuscle.exo.device.compliant import RIGID  # noqa: E402
from exomuscle.exo.misalignment.sweep import ZERO  # noqa: E402
from exomuscle.ocp.figures import COST_COLOURS  # noqa: E402

MEASURES = (("c_pct", "C (%)", "thesis"), ("sum_rrms_fm_pct", "Σ rRMS_FM (%)", "sum_rrms_fm_without_pct"),
            ("cocontraction", "antagonist share (%)", "cocontraction_without"),
            ("spurious_torque_rms_nm", "spurious torque RMS (N·m)", None),
            ("brace_force_rms_n", "brace force RMS (N)", None))
# Every measure is drawn from 0, with at least this span: the aligned device's spurious torques are solver noise
# (1e-15-1e-12 N·m), and brace forces that move by a milli-newton would look like a trend on an autoscaled axis.
MIN_SPAN = {"spurious_torque_rms_nm": 1e-2}
# The antagonist share of forces that have all but vanished is a ratio of noise: not drawn below this Σ rRMS_FM (%).
SHARE_UNDEFINED_BELOW_PCT = 1e-3
MARKERS = "os^Dv"


def _lines(table: pd.DataFrame) -> list[tuple[str, str, str]]:
    out = []
    for axis in dict.fromkeys(table.loc[table["axis"] != ZERO, "axis"]):
        for line, column in (("translation", "offset_mm"), ("rotation", "offset_deg")):
            if ((table["axis"] == axis) & (table["line"] == line)).any():
                out.append((axis, line, column))
    return out


def misalignment_figure(table: pd.DataFrame, thesis: pd.DataFrame, out: str, dpi: int = 120) -> None:
    if "braces" not in table:
        table = table.assign(braces=RIGID)
    lines = _lines(table)
    if not lines:
        raise ValueError("misalignment figure: the sweep has no offset besides the aligned device")
    tasks = list(dict.fromkeys(table["task"]))
    study = thesis.set_index(["task", "cost"])["c_pct"]
    fig, axes = plt.subplots(len(MEASURES), len(lines), figsize=(3.6 * len(lines), 2.4 * len(MEASURES)),
                             squeeze=False, sharex="col")
    aligned = table[table["axis"] == ZERO]
    share_row = [m for m, _, _ in MEASURES].index("cocontraction")
    for j, (axis, line, column) in enumerate(lines):
        share_drawn = False
        on = pd.concat([aligned.assign(**{column: 0.0}), table[(table["axis"] == axis) & (table["line"] == line)]])
        for (braces, task, cost), g in on.groupby(["braces", "task", "cost"], sort=False):
            g = g.sort_values(column)
            colour, marker = COST_COLOURS.get(f"amm-{cost}"), MARKERS[tasks.index(task) % len(MARKERS)]
            rigid = braces == RIGID
            ok = g["success"].astype(bool)
            for i, (measure, label, reference) in enumerate(MEASURES):
                ax = axes[i, j]
                y = g[measure].where(g["sum_rrms_fm_pct"] >= SHARE_UNDEFINED_BELOW_PCT) \
                    if measure == "cocontraction" else g[measure]
                share_drawn |= measure == "cocontraction" and bool(y.notna().any())
                ax.plot(g[column], y, "-" if rigid else "-.", color=colour, lw=1.0, marker=marker, ms=4,
                        mfc=colour if rigid else "none", label=f"{cost} {task} {braces}" if i == 0 else None)
                ax.plot(g.loc[~ok, column], g.loc[~ok, measure], linestyle="none", marker=marker, ms=7,
                        mfc="none", mec="red")
                if j == 0:
                    ax.set_ylabel(label, fontsize=8)
                if reference == "thesis" and (task, cost) in study.index:
                    ax.axhline(study[(task, cost)], color=colour, ls="--", lw=0.7)
                elif reference:
                    ax.axhline(float(g[reference].iloc[0]), color=colour, ls=":", lw=0.7)
        for i, (measure, _, _) in enumerate(MEASURES):
            top = axes[i, j].dataLim.y1
            axes[i, j].set_ylim(0.0, max(1.1 * top if np.isfinite(top) else 0.0, MIN_SPAN.get(measure, 0.0), 1e-12))
        if not share_drawn:  # say why the panel is empty rather than leave it blank
            axes[share_row, j].text(0.5, 0.5, "muscle forces all but vanished\n(Σ rRMS_FM < "
                                    f"{SHARE_UNDEFINED_BELOW_PCT:g} %): share not drawn", ha="center", va="center",
                                    fontsize=7, color="0.35", transform=axes[share_row, j].transAxes)
        axes[0, j].set_title(f"{axis}: {line}", fontsize=9)
        axes[-1, j].set_xlabel("offset (mm)" if column == "offset_mm" else "offset (°)")
    # beside the last column, where it hides no point (inside, it covered the end of a line)
    axes[0, -1].legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    compliant = "; dash-dotted, open: compliant braces" if (table["braces"] != RIGID).any() else ""
    # two lines: one would be wider than a two-column figure
    fig.suptitle("device axes off the anatomical axes\n(dashed: the study's C; dotted: without the device"
                 f"{compliant};\nred rings: solve not converged)", fontsize=8)
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(out, dpi=dpi)
    plt.close(fig)
