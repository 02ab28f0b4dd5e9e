"""Our Crowninshield forces beside MocoInverse's, on Moco's times: the table results/tasks/<study>/moco_comparison.csv.

Both sides are reduced to a `Side` on the same times (Moco's mesh and midpoints; ours interpolated linearly from
its collocation points): the seven forces, the muscles' moment and the residual's (our Q_H, Moco's reserve)
about each compared coordinate, and the solver's record. `comparison_table` does the arithmetic only (a test
checks it on a hand-made case); the loaders in `exomuscle.moco.sides` build the Sides from the stage's files.

One long table, columns `section, item, quantity, unit, ours, moco, value`:
- muscle / <name>: peak force and RMS force of each side (value = Moco - ours), RMS(F_moco - F_ours)/F_max (%),
  the Pearson correlation of the two force histories (empty when a side is constant), and Table 3.1's F_max,
  PCSA and F_max/PCSA (Moco's weights are 1/F_max², ours 1/PCSA²: the same ranking if that ratio is constant);
- <coordinate> / muscles: peak and RMS of Σ d F, its RMS difference and rRMSE against inverse dynamics;
  / residual: RMS and its share of the required torque at the peak of |inverse dynamics|; / required: RMS of
  (Σ d F + residual) - inverse dynamics, the torque each solve's own dynamics asked for;
- ends / first_time, last_time: the first compared coordinate's muscle torque minus inverse dynamics there (the
  other rows leave the `trim` end times out: both solves have end effects);
- solver / ...: status, iterations, wall times, tolerances, grids (strings and numbers).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

COLUMNS = ["section", "item", "quantity", "unit", "ours", "moco", "value"]


@dataclass
class Side:
    """One solve on the common times: forces (n, m) in muscle order, and per coordinate the muscles' moment and
    the residual torque (n,), plus what its solver reported."""

    forces: np.ndarray
    muscle_moment: dict[str, np.ndarray]
    residual: dict[str, np.ndarray]
    solver: dict = field(default_factory=dict)


def rms(x) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def correlation(a, b) -> float:
    """Pearson r, NaN when either history is constant (a muscle both sides leave at zero)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if np.ptp(a) < 1e-9 * max(1.0, np.abs(a).max()) or np.ptp(b) < 1e-9 * max(1.0, np.abs(b).max()):
        return float("nan")
    return float(np.corrcoef(a, b)[0, 1])


def _row(section, item, quantity, unit, ours=np.nan, moco=np.nan, value=np.nan) -> dict:
    return dict(zip(COLUMNS, (section, item, quantity, unit, ours, moco, value)))


def muscle_rows(muscles: list[str], ours: Side, moco: Side, fmax: np.ndarray, pcsa_cm2: np.ndarray) -> list[dict]:
    rows = []
    for k, m in enumerate(muscles):
        a, b = ours.forces[:, k], moco.forces[:, k]
        rows += [
            _row("muscle", m, "peak_force", "N", a.max(), b.max(), b.max() - a.max()),
            _row("muscle", m, "rms_force", "N", rms(a), rms(b), rms(b) - rms(a)),
            _row("muscle", m, "rms_difference_over_fmax", "%", value=100 * rms(b - a) / fmax[k]),
            _row("muscle", m, "correlation", "-", value=correlation(a, b)),
            _row("muscle", m, "fmax", "N", value=fmax[k]),
            _row("muscle", m, "pcsa", "cm2", value=pcsa_cm2[k]),
            _row("muscle", m, "fmax_over_pcsa", "N/cm2", value=fmax[k] / pcsa_cm2[k]),
        ]
    ratio = fmax / pcsa_cm2
    rows.append(_row("muscle", "all", "fmax_over_pcsa_spread", "%",
                     value=100 * (ratio.max() - ratio.min()) / ratio.mean()))
    return rows


def torque_rows(coordinate: str, inverse_dynamics: np.ndarray, ours: Side, moco: Side) -> list[dict]:
    """The muscles' and residual's torques about `coordinate` against the inverse-dynamics torque."""
    tau = np.asarray(inverse_dynamics, float)
    peak = int(np.argmax(np.abs(tau)))
    rows = [_row(coordinate, "inverse_dynamics", "peak", "N·m", value=tau[peak]),
            _row(coordinate, "inverse_dynamics", "rms", "N·m", value=rms(tau))]
    stats = {}
    for name, side in (("ours", ours), ("moco", moco)):
        mm, res = side.muscle_moment[coordinate], side.residual[coordinate]
        stats[name] = {
            "peak": mm[int(np.argmax(np.abs(mm)))], "rms": rms(mm), "rms_vs_id": rms(mm - tau),
            "rrmse": 100 * rms(mm - tau) / rms(tau), "residual_rms": rms(res),
            "share": 100 * res[peak] / (mm[peak] + res[peak]) if mm[peak] + res[peak] != 0 else np.nan,
            "required": rms(mm + res - tau)}
    o, m = stats["ours"], stats["moco"]
    rows += [_row(coordinate, "muscles", "peak", "N·m", o["peak"], m["peak"], m["peak"] - o["peak"]),
             _row(coordinate, "muscles", "rms", "N·m", o["rms"], m["rms"], m["rms"] - o["rms"]),
             _row(coordinate, "muscles", "rms_vs_inverse_dynamics", "N·m", o["rms_vs_id"], m["rms_vs_id"]),
             _row(coordinate, "muscles", "rrmse_vs_inverse_dynamics", "%", o["rrmse"], m["rrmse"]),
             _row(coordinate, "muscles", "rms_difference", "N·m",
                  value=rms(moco.muscle_moment[coordinate] - ours.muscle_moment[coordinate])),
             _row(coordinate, "residual", "rms", "N·m", o["residual_rms"], m["residual_rms"]),
             _row(coordinate, "residual", "share_at_peak", "%", o["share"], m["share"]),
             _row(coordinate, "required", "rms_vs_inverse_dynamics", "N·m", o["required"], m["required"])]
    return rows


def end_rows(coordinate: str, inverse_dynamics: np.ndarray, ours: Side, moco: Side) -> list[dict]:
    """The muscles' torque about `coordinate` at the first and last time against inverse dynamics: both solves
    have end effects there (ours a free last acceleration, Moco's spline end conditions), left out of the rest."""
    rows = []
    for item, k in (("first_time", 0), ("last_time", -1)):
        o, m = ours.muscle_moment[coordinate][k], moco.muscle_moment[coordinate][k]
        rows.append(_row("ends", item, f"{coordinate}_muscles_minus_inverse_dynamics", "N·m",
                         o - inverse_dynamics[k], m - inverse_dynamics[k]))
    return rows


def trimmed(side: Side, keep: slice) -> Side:
    return Side(side.forces[keep], {c: v[keep] for c, v in side.muscle_moment.items()},
                {c: v[keep] for c, v in side.residual.items()}, side.solver)


def solver_rows(ours: Side, moco: Side) -> list[dict]:
    keys = sorted(set(ours.solver) | set(moco.solver), key=lambda k: (k not in ours.solver, k))
    return [_row("solver", k, "value", "", ours.solver.get(k, ""), moco.solver.get(k, "")) for k in keys]


def comparison_table(muscles: list[str], inverse_dynamics: dict[str, np.ndarray], ours: Side, moco: Side,
                     fmax, pcsa_cm2, extra: list[dict] = (), trim: int = 1) -> pd.DataFrame:
    """The whole table; `inverse_dynamics` names the compared coordinates (each side must have them). The
    muscle and torque rows leave out `trim` times at each end (the `ends` rows show the first and last)."""
    fmax, pcsa_cm2 = np.asarray(fmax, float), np.asarray(pcsa_cm2, float)
    for side in (ours, moco):
        if side.forces.shape[1] != len(muscles):
            raise ValueError(f"a side has {side.forces.shape[1]} force columns for {len(muscles)} muscles")
    keep = slice(trim, ours.forces.shape[0] - trim)
    o, m = trimmed(ours, keep), trimmed(moco, keep)
    rows = muscle_rows(muscles, o, m, fmax, pcsa_cm2)
    for coordinate, tau in inverse_dynamics.items():
        rows += torque_rows(coordinate, np.asarray(tau, float)[keep], o, m)
    first = next(iter(inverse_dynamics))
    rows += end_rows(first, np.asarray(inverse_dynamics[first], float), ours, moco)
    rows += list(extra) + solver_rows(ours, moco)
    return pd.DataFrame(rows, columns=COLUMNS)


def extra_row(section, item, quantity, unit, ours=np.nan, moco=np.nan, value=np.nan) -> dict:
    """A row the caller computed (e.g. the gravity check), in the table's layout."""
    return _row(section, item, quantity, unit, ours, moco, value)
