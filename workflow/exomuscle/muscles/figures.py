"""Figures like the study's 3.5 and 3.6: length and moment arm against elbow flexion, ours against the reference."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from exomuscle.muscles.definition import MUSCLES  # noqa: E402

VARIANT_STYLE = {"printed": dict(color="tab:gray", ls=":"), "corrected": dict(color="tab:blue", ls="-"),
                 "wrapped": dict(color="tab:green", ls="-.")}
REFERENCE_STYLE = {"mobl": dict(color="k", ls="--"), "arm26": dict(color="tab:red", ls="--")}
ANGLE_LABEL = "elbow flexion (deg; 0 = full extension)"


def curves_figure(curves: pd.DataFrame, reference: pd.DataFrame, scale: float, quantity: str, out: str | Path,
                  engaged: dict | None = None, dpi: int = 120) -> None:
    """quantity: 'length_m' (cm on the plot) or 'moment_arm_m' (cm, positive for a flexor)."""
    fig, axes = plt.subplots(2, 4, figsize=(15, 6.5), sharex=True)
    axes = axes.ravel()
    for ax, muscle in zip(axes, MUSCLES):
        for variant, style in VARIANT_STYLE.items():
            c = curves[(curves["variant"] == variant) & (curves["muscle"] == muscle)]
            if not c.empty:
                ax.plot(c["elbow_flexion_deg"], 100 * c[quantity], lw=1.5, label=f"ours, {variant}", **style)
        for ref_id, style in REFERENCE_STYLE.items():
            r = reference[(reference["model"] == ref_id) & (reference["muscle"] == muscle)]
            if not r.empty:
                ax.plot(r["elbow_flexion_deg"], 100 * scale * r[quantity], lw=1.2, label=f"Holzbaur ({ref_id})",
                        **style)
        for lo, hi in (engaged or {}).get(("mobl", muscle), []):
            ax.axvspan(lo, hi, color="orange", alpha=0.15, lw=0)
        ax.set_title(muscle, fontsize=10)
        ax.set_ylabel(("length" if quantity == "length_m" else "moment arm") + " (cm)", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[-1].axis("off")
    handles, labels = axes[0].get_legend_handles_labels()
    axes[-1].legend(handles, labels + [], loc="center", fontsize=9, title="shaded: wrap or conditional point\n"
                    "engaged in the MoBL reference")
    for ax in axes[4:7]:
        ax.set_xlabel(ANGLE_LABEL, fontsize=8)
    what = "Musculotendon length" if quantity == "length_m" else "Elbow moment arm (-dL/dq)"
    fig.suptitle(f"{what}: via-point model against the Holzbaur reference (OpenSim), reference scaled x{scale:.3f}")
    fig.tight_layout()
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=dpi)
    plt.close(fig)
