"""The ratio parametrisation of the weight calibration (beyond the study).

The OCP's objective p_T·T + p_Q·Q (+ p_Mu·Mu) has the same minimiser for every positive multiple of its weights:
its solution, and so RMSE_traj and rRMSE_Q, depend on the weights' ratios only (the study's own design tables
show it: runs with the same p_Q/p_T give the same RMSE_traj). Only IPOPT's path to it, and so `iter`, sees the
weights' absolute size, because the objective is scaled by a fixed factor (exomuscle/ocp/engine.py). And over the
study's spaces RMSE_traj grows about as a power of p_Q/p_T, which a quadratic in linearly coded weights cannot
follow.

So this parametrisation searches the logarithms of the ratios, with p_T held at a fixed value:

    r_Q  = log10(p_Q / p_T)        (step 1, the arm-only model: the only factor)
    r_Mu = log10(p_Mu / p_T)       (step 2, with r_Q, per muscle cost)

each coded linearly between its bounds by Eq. 4.10 (so a space spanning decades is sampled evenly per decade),
and each response may be modelled on a log scale (exomuscle.rsm.surface.Log10Fit). A ratio's space is its bounds
in decades; the study's update rule (x10 or /10 of a space whose optimum sits at a bound) moves them by one decade.
Step 1 has a single factor, for which there is no central composite design: it uses `levels` equally spaced
levels (exomuscle.rsm.doe.line). Step 2 has two factors: the face-centred design (a Box-Behnken one needs three).

A point is solved once per search. Solves are deterministic, so a design point an earlier iteration solved
(the same ratios) takes that solve's responses (`reuse`). The space moves so that points fall on old ones:
a shift is one decade, a whole number of level steps; a narrowed space halves around the optimum moved to the
nearest half step (`narrowed`), so every other new level is an old one; and a space the update rule would go
back to, factor by factor (the optimum on the bound two spaces share, where the study's rule alternates between
them for ever), is centred on the optimum instead, on an old level (`recentred`).

An optimum inside the space is first confirmed: one solve there (`confirmation_table`, an iteration of kind
"confirm") is compared with the fit's prediction by the verification's criterion (RSD < 10 % for every
response). If it holds, the search has converged and that solve is its verification; only if it misses does the
space narrow. The study verifies once, at the end; confirming first spends one solve where a narrowed design
would spend five to nine.
"""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np
import pandas as pd

from exomuscle.core.vocabulary import ARM_ONLY, WEIGHTS
from exomuscle.rsm import doe

NAME = "ratio"
#: Each factor, the weight whose ratio to p_T it is the log10 of.
RATIO_OF = {"r_Q": "p_Q", "r_Mu": "p_Mu"}
#: The study's x10 of a space at a bound, on a log10 factor.
SHIFT_DECADES = 1.0
#: The width, in decades, of r_Mu's initial space: the study's [bound/100, bound] for p_Mu.
PMU_SPAN_DECADES = 2.0
#: Two ratios (or bounds) closer than this are the same point of the search.
TOLERANCE_DECADES = 1e-9


def factors_of(variant: str) -> tuple[str, ...]:
    return ("r_Q",) if variant == ARM_ONLY else ("r_Q", "r_Mu")


def design_kind(variant: str) -> str:
    return "line" if variant == ARM_ONLY else "fcd"


def weights(ratios: Mapping[str, float], p_T: float) -> dict[str, float]:
    """The OCP's weights at given log10 ratios: p_T, p_Q = p_T·10^r_Q, p_Mu = p_T·10^r_Mu (0 without r_Mu: the
    arm-only model has no muscle term). Arrays give arrays."""
    if not p_T > 0:
        raise ValueError(f"p_T must be positive, got {p_T}")
    unknown = set(ratios) - set(RATIO_OF)
    if unknown or "r_Q" not in ratios:
        raise ValueError(f"ratios must be r_Q and optionally r_Mu, got {sorted(ratios)}")
    out = {"p_T": p_T, "p_Q": p_T * 10.0 ** np.asarray(ratios["r_Q"], dtype=float)}
    out["p_Mu"] = p_T * 10.0 ** np.asarray(ratios["r_Mu"], dtype=float) if "r_Mu" in ratios else 0.0
    return {k: (float(v) if np.ndim(v) == 0 else v) for k, v in out.items()}


def ratios(weights: Mapping[str, float]) -> dict[str, float]:
    """log10 of p_Q/p_T and, when p_Mu > 0, of p_Mu/p_T (the inverse of `weights`)."""
    p_T = float(weights["p_T"])
    if not p_T > 0 or not float(weights["p_Q"]) > 0:
        raise ValueError(f"the ratios need p_T > 0 and p_Q > 0, got {dict(weights)}")
    out = {"r_Q": math.log10(float(weights["p_Q"]) / p_T)}
    if float(weights.get("p_Mu") or 0.0) > 0:
        out["r_Mu"] = math.log10(float(weights["p_Mu"]) / p_T)
    return out


def first_space(variant: str, ratio_cfg: dict, step1_space: Mapping | None, p_Mu_upper: float | None,
                step1_optimum: Mapping[str, float] | None = None) -> dict:
    """Iteration 0: step 1 from the config; step 2 on step 1's last r_Q space and the decades below p_Mu's bound:
    r_Mu in [log10(bound/p_T) - 2, log10(bound/p_T)] (the study's [bound/100, bound]).

    Step 1 may end confirmed on a space wider than `narrow_to_decades` (its optimum verified before the space had
    to narrow): with `step1_optimum` given, step 2's r_Q space is that space narrowed around it to that width,
    as step 1 would have narrowed it (`around`)."""
    if variant == ARM_ONLY:
        return {"r_Q": tuple(float(b) for b in ratio_cfg["r_Q"])}
    if step1_space is None or p_Mu_upper is None:
        raise ValueError(f"{variant}: step 2 of the ratio search needs step 1's last decision and the p_Mu bound")
    r_Q = tuple(step1_space["r_Q"])
    if step1_optimum is not None:
        r_Q = around({"r_Q": r_Q}, step1_optimum, ratio_cfg.get("narrow_to_decades"),
                     ratio_cfg.get("levels", 5))["r_Q"]
    top = math.log10(p_Mu_upper / ratio_cfg["p_T"])
    return {"r_Q": r_Q, "r_Mu": (top - PMU_SPAN_DECADES, top)}


def around(space: Mapping[str, tuple[float, float]], optimum: Mapping[str, float], width: float | None,
           levels: int) -> dict[str, tuple[float, float]]:
    """`space` narrowed around `optimum` as the search narrows it (`narrowed`, the first time on the design's
    `levels` levels, then on 3) until no factor is wider than `width` decades."""
    out = {f: tuple(b) for f, b in space.items()}
    while True:
        out, narrowing = narrowed(out, optimum, width, levels)
        if not narrowing:
            return out
        levels = 3


def confirmation_table(variant: str, space: Mapping[str, tuple[float, float]], at: Mapping[str, float],
                       p_T: float) -> pd.DataFrame:
    """The one-point design that confirms an inside optimum (`at`, its log10 ratios) before the space narrows:
    the columns of `design_table` (point 0, type "confirm", coded in `space`), so the search reuses and
    records it as any other solved point."""
    factors = factors_of(variant)
    row = {"point_id": 0, "run": 1, "type": "confirm"}
    row.update({doe.coded_name(f): float(doe.actual_to_coded(at[f], *space[f])) for f in factors})
    row.update({f: float(at[f]) for f in factors})
    row.update(weights({f: at[f] for f in factors}, p_T))
    row["replicate_of"] = np.nan
    return pd.DataFrame([row])


def design_table(variant: str, space: Mapping[str, tuple[float, float]], n_center: int, p_T: float,
                 levels: int) -> pd.DataFrame:
    """The design over the ratios' space: point_id, run, type, coded columns (x_rQ, ...), the ratios (r_Q, ...),
    the OCP's weights (p_T fixed, p_Q, p_Mu) and replicate_of, replicates as in exomuscle.rsm.doe.design_table."""
    factors = {f: tuple(space[f]) for f in factors_of(variant)}
    table = doe.design_table(design_kind(variant), factors, n_center, required=(), coding="linear", levels=levels)
    w = weights({f: table[f].to_numpy() for f in factors}, p_T)
    position = table.columns.get_loc("replicate_of")
    for i, name in enumerate(WEIGHTS):
        value = w[name]
        table.insert(position + i, name, np.full(len(table), float(value)) if np.ndim(value) == 0 else value)
    return table


def levels_of(variant: str, levels: int) -> int:
    """Levels per factor of the variant's design: `levels` on step 1's line, 3 on step 2's face-centred design."""
    return levels if design_kind(variant) == "line" else 3


def _snap(value: float, origin: float, step: float) -> float:
    """`value` moved to the nearest point origin + k·step."""
    return origin + round((value - origin) / step) * step


def narrowed(space: Mapping[str, tuple[float, float]], optimum: Mapping[str, float], min_width: float | None,
             levels: int = 3) -> tuple[dict[str, tuple[float, float]], dict[str, str]]:
    """Once the optimum sits inside the space, the space narrows around it: each factor wider than `min_width`
    decades halves (never below `min_width`), centred on the optimum and kept inside the old bounds. A quadratic
    over four decades of a ratio cannot follow a response between its three levels (the verification misses by
    10-20 % there); over one decade it can.

    The centre is the optimum moved to the nearest half step of the old design's `levels` levels, so that when the
    width halves the new levels fall on the old ones every other level: those points are solved already
    (exomuscle.rsm.ratio.reuse). Returns the new space and the reason per factor that narrowed."""
    new, reasons = {f: tuple(b) for f, b in space.items()}, {}
    if min_width is None:
        return new, reasons
    for f, (low, high) in space.items():
        width = high - low
        if width <= min_width + 1e-12:
            continue
        half = max(width / 2.0, min_width) / 2.0
        centre = _snap(optimum[f], low, width / (levels - 1) / 2.0)
        centre = min(max(centre, low + half), high - half)
        new[f] = (centre - half, centre + half)
        reasons[f] = (f"optimum inside [{low:.3g}, {high:.3g}] at {optimum[f]:.3g}: narrowed to "
                      f"[{new[f][0]:.3g}, {new[f][1]:.3g}] around it (rsm.ratio.narrow_to_decades {min_width:g})")
    return new, reasons


def same_space(a: Mapping[str, tuple[float, float]], b: Mapping[str, tuple[float, float]]) -> bool:
    """The same bounds for every factor (to 1e-9 decades)."""
    return a.keys() == b.keys() and all(_same(a[f], b[f]) for f in a)


def recentred(space: Mapping[str, tuple[float, float]], new_space: Mapping[str, tuple[float, float]],
              optimum: Mapping[str, float], earlier: list[Mapping[str, tuple[float, float]]],
              levels: int = 3) -> tuple[dict[str, tuple[float, float]], dict[str, str]]:
    """The next space, with every factor the update rule moves back to bounds an earlier iteration searched
    centred on the optimum instead. Such a factor's optimum sits on the bound its two spaces share, and the rule
    would alternate between them for ever (the default study's Forster search did, for six iterations, while
    its other factor moved). The width is kept and the centre is the nearest level of the old design, so every
    level of the factor is one the two spaces have. Returns that space and the reason per factor re-centred."""
    out, reasons = {f: tuple(b) for f, b in new_space.items()}, {}
    for f, (low, high) in space.items():
        moved = not _same(new_space[f], (low, high))
        if not moved or not any(_same(new_space[f], seen[f]) for seen in earlier if f in seen):
            continue
        width = high - low
        centre = _snap(optimum[f], low, width / (levels - 1))
        out[f] = (centre - width / 2.0, centre + width / 2.0)
        reasons[f] = (f"the update rule moves {f} back to [{new_space[f][0]:.4g}, {new_space[f][1]:.4g}], "
                      f"searched already: its optimum {optimum[f]:.4g} sits on the bound that space shares with "
                      f"[{low:.4g}, {high:.4g}]; centred on it instead -> [{out[f][0]:.4g}, {out[f][1]:.4g}]")
    return out, reasons


def _same(a: tuple[float, float], b: tuple[float, float]) -> bool:
    return abs(a[0] - b[0]) < TOLERANCE_DECADES and abs(a[1] - b[1]) < TOLERANCE_DECADES


def reuse(design: pd.DataFrame, solved: pd.DataFrame, factors: tuple[str, ...]) -> pd.DataFrame:
    """The design's points that an earlier iteration of the same search solved already (the same ratios, to
    1e-9 decades): a deterministic solve at the same weights gives the same responses, so they are taken, not
    solved again. `solved` holds the earlier iterations' solved points (iteration, point_id, the factors, the
    weights and the solve's columns, as in their design_responses.csv; replicates and reused rows are left out
    by the caller). Returns one row per reused design point: point_id, from_iteration, from_point and the earlier
    row's weights and solve columns."""
    columns = ["point_id", "from_iteration", "from_point"]
    if solved.empty:
        return pd.DataFrame(columns=columns)
    rows = []
    points = design[design["replicate_of"].isna()]
    earlier = solved[list(factors)].to_numpy(dtype=float)
    for _, point in points.iterrows():
        gap = np.abs(earlier - point[list(factors)].to_numpy(dtype=float)).max(axis=1)
        match = np.flatnonzero(gap < TOLERANCE_DECADES)
        if match.size:
            source = solved.iloc[match[0]]
            rows.append({"point_id": int(point["point_id"]), "from_iteration": int(source["iteration"]),
                         "from_point": int(source["point_id"]),
                         **source.drop(labels=["iteration", "point_id"]).to_dict()})
    return pd.DataFrame(rows, columns=None if rows else columns)
