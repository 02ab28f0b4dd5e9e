"""Which weights the functional tasks are solved with (forces.weights), and where they come from.

- "calibration": the calibration's optimum, results/rsm/<study>/optimal_weights.csv (the first parametrisation of
  rsm.parametrisation, as every later stage takes it);
- "ratio": the optimum of the calibration over weight ratios (results/rsm/<study>/ratio/<variant>/final.json),
  the one that verifies (beyond the study);
- "study": the study's Table 4.13 (ocp.study_weights).

The weights and their source are written into every artifact of the stage (stats.json, summary.csv).
"""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from exomuscle.core.vocabulary import WEIGHTS, parse_variant
from exomuscle.rsm.contracts import Final

CHOICES = ("calibration", "ratio", "study")


def resolve(choice: str, variant: str, study_weights: dict | None = None, optimal_weights_csv: str | None = None,
            ratio_final_json: str | None = None) -> tuple[dict[str, float], str]:
    """(p_T, p_Q, p_Mu) of one variant under the choice, and a sentence naming their source."""
    if choice == "study":
        if not study_weights or variant not in study_weights:
            raise ValueError(f"forces.weights: study needs ocp.study_weights.{variant}")
        w = study_weights[variant]
        return {k: float(w.get(k) or 0.0) for k in WEIGHTS}, "the study's Table 4.13 (ocp.study_weights)"
    if choice == "calibration":
        if optimal_weights_csv is None:
            raise ValueError("forces.weights: calibration needs results/rsm/<study>/optimal_weights.csv")
        return _from_optimal_weights(optimal_weights_csv, variant)
    if choice == "ratio":
        if ratio_final_json is None:
            raise ValueError(f"forces.weights: ratio needs the ratio calibration's final.json of {variant}")
        final = Final.read(ratio_final_json)
        if final.optimum is None:
            raise ValueError(f"{ratio_final_json}: the ratio calibration of {variant} has no optimum "
                             f"({final.reason})")
        return ({k: float(final.optimum.ocp_weights.get(k) or 0.0) for k in WEIGHTS},
                f"the ratio calibration's optimum ({ratio_final_json}, verified: {final.verified})")
    raise ValueError(f"forces.weights must be one of {', '.join(CHOICES)}, got {choice!r}")


def _from_optimal_weights(path: str, variant: str) -> tuple[dict[str, float], str]:
    table = pd.read_csv(path)
    model, cost = parse_variant(variant)
    rows = table[(table["model"] == model) & (table["cost"].fillna("") == (cost or ""))]
    if rows.empty:
        known = ", ".join(f"{m}-{c}" if isinstance(c, str) else m for m, c in zip(table["model"], table["cost"]))
        raise ValueError(f"{path}: no calibrated weights for {variant} (calibrated: {known}); add its cost to "
                         f"rsm.step2.costs or set forces.weights: study")
    row = rows.iloc[0]
    if pd.isna(row["p_T"]):
        raise ValueError(f"{path}: the calibration of {variant} ended without an optimum; set forces.weights: study")
    return ({k: float(row[k]) if pd.notna(row[k]) else 0.0 for k in WEIGHTS},
            f"the calibration's optimum ({Path(path).as_posix()}, converged: {bool(row['converged'])})")

