"""The stage's tables: every (task, variant)'s responses and forces beside the study's (Tables 4.12, 4.14-4.16),
in long format (summary.csv) and shaped like the study's tables (summary_wide.csv), the study's comparisons
restated from our numbers (extremes.csv: which cost gives the lowest and highest rRMS_FM per muscle and task), and
every solve against the stated plausibility checks (checks.csv, muscles.plausibility)."""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from exomuscle.core.io import write_table_csv
from exomuscle.core.resources import resource
from exomuscle.core.vocabulary import COST_NAMES, parse_variant
from exomuscle.muscles import plausibility, sharing
from exomuscle.muscles.definition import MUSCLES
from exomuscle.ocp.records import read_stats

LONG_COLUMNS = ["study", "task", "model", "cost", "quantity", "muscle", "value", "study_value", "status", "success"]
RESPONSES = ("rmse_traj_mm", "iter", "rrmse_q_pct", *sharing.RESPONSES)  # timings stay in stats.json, the wide table
COCONTRACTION = ("triceps_rms_in_flexion_n", "flexion_time_fraction", "shoulder_flexion_by_muscles_pct")
EXTREME_COLUMNS = ["task", "muscle", "n_costs", "ours_lowest", "ours_highest", "study_lowest", "study_highest",
                   "same_lowest", "same_highest"]
PER_MUSCLE = {"rrms_fm_pct": "rrms_fm_pct", "force_roughness": "force_roughness"}


def thesis_values() -> tuple[pd.DataFrame, pd.DataFrame]:
    """The study's responses (Table 4.15, and 4.12 for E.FE) and rRMS_FM (Tables 4.14, 4.16), by (task, cost)."""
    responses = pd.read_csv(resource("thesis", "thesis_table_4_15.csv"), comment="#").set_index(["task", "cost"])
    forces = pd.read_csv(resource("thesis", "thesis_table_4_14_4_16.csv"), comment="#").set_index(["task", "cost"])
    return responses, forces


def _study(table: pd.DataFrame, task: str, cost: str | None, column: str) -> float | None:
    key = (task, cost)
    if cost is None or key not in table.index or column not in table.columns:
        return None
    return float(table.loc[key, column])


def long_table(stats: dict[tuple[str, str], dict], study: str) -> pd.DataFrame:
    """One row per (task, variant, quantity[, muscle]); stats: (task, variant) -> stats.json."""
    thesis_responses, thesis_forces = thesis_values()
    rows = []
    for (task, variant), s in sorted(stats.items()):
        model, cost = parse_variant(variant)
        base = {"study": study, "task": task, "model": model, "cost": cost or "", "status": s["status"],
                "success": bool(s["success"])}
        for q in RESPONSES:
            if s.get(q) is not None:
                rows.append(dict(base, quantity=q, muscle="", value=float(s[q]),
                                 study_value=_study(thesis_responses, task, cost, q)))
        for q in COCONTRACTION:
            value = (s.get("cocontraction") or {}).get(q)
            if value is not None:
                rows.append(dict(base, quantity=q, muscle="", value=float(value), study_value=None))
        for q, key in PER_MUSCLE.items():
            for m, value in (s.get(key) or {}).items():
                study_value = _study(thesis_forces, task, cost, m) if q == "rrms_fm_pct" else None
                rows.append(dict(base, quantity=q, muscle=m, value=value, study_value=study_value))
    return pd.DataFrame(rows, columns=LONG_COLUMNS)


def wide_table(long: pd.DataFrame, wall_s: dict[tuple[str, str, str], float] | None = None) -> pd.DataFrame:
    """Shaped like Tables 4.15 and 4.16 side by side: one row per (task, cost), ours beside the study's, and each
    solve's wall time (wall_s: (task, model, cost) -> s)."""
    rows = []
    for (task, model, cost), g in long.groupby(["task", "model", "cost"], sort=False):
        row = {"task": task, "model": model, "cost": cost, "status": g["status"].iloc[0],
               "wall_s": (wall_s or {}).get((task, model, cost))}
        for q in ("rmse_traj_mm", "iter", "rrmse_q_pct"):
            hit = g[g["quantity"] == q]
            row[q] = hit["value"].iloc[0] if len(hit) else None
            row[f"study_{q}"] = hit["study_value"].iloc[0] if len(hit) else None
        for m in MUSCLES:
            hit = g[(g["quantity"] == "rrms_fm_pct") & (g["muscle"] == m)]
            row[f"rrms_fm_{m}_pct"] = hit["value"].iloc[0] if len(hit) else None
            row[f"study_rrms_fm_{m}_pct"] = hit["study_value"].iloc[0] if len(hit) else None
        for q in (*sharing.RESPONSES, "shoulder_flexion_by_muscles_pct"):
            hit = g[g["quantity"] == q]
            row[q] = hit["value"].iloc[0] if len(hit) else None
        rows.append(row)
    return pd.DataFrame(rows)


def extremes(long: pd.DataFrame) -> pd.DataFrame:
    """Per task and muscle, the cost with the lowest and the highest rRMS_FM, ours and the study's."""
    forces = long[(long["quantity"] == "rrms_fm_pct") & long["success"]]
    rows = []
    for (task, muscle), g in forces.groupby(["task", "muscle"], sort=False):
        row = {"task": task, "muscle": muscle, "n_costs": len(g)}
        for who, col in (("ours", "value"), ("study", "study_value")):
            values = g.dropna(subset=[col])
            if len(values) < 2:
                row.update({f"{who}_lowest": None, f"{who}_highest": None})
                continue
            row[f"{who}_lowest"] = values.loc[values[col].idxmin(), "cost"]
            row[f"{who}_highest"] = values.loc[values[col].idxmax(), "cost"]
        row["same_lowest"] = row["ours_lowest"] == row["study_lowest"] if row["study_lowest"] else None
        row["same_highest"] = row["ours_highest"] == row["study_highest"] if row["study_highest"] else None
        rows.append(row)
    return pd.DataFrame(rows, columns=EXTREME_COLUMNS)


def statements(long: pd.DataFrame, ext: pd.DataFrame) -> str:
    """The study's comparisons, restated from our numbers (Markdown)."""
    lines = ["# Muscle forces during the functional tasks: the study's comparisons from our numbers", ""]
    for task, g in ext.groupby("task", sort=False):
        low = _by_cost(g, "ours_lowest")
        high = _by_cost(g, "ours_highest")
        agree_low, agree_high = int(g["same_lowest"].fillna(False).sum()), int(g["same_highest"].fillna(False).sum())
        lines.append(f"- **{task}**: lowest rRMS_FM with {low}; highest with {high} "
                     f"(the study's lowest/highest cost per muscle agree for {agree_low}/{len(g)} and "
                     f"{agree_high}/{len(g)} muscles).")
    share = long[long["quantity"] == "antagonist_share_pct"]
    if len(share):
        lines += ["", "Co-contraction (antagonists' share of the total absolute muscle moment about the elbow):", ""]
        for task, g in share.groupby("task", sort=False):
            parts = ", ".join(f"{COST_NAMES.get(c, c)} {v:.1f} %" for c, v in zip(g["cost"], g["value"]))
            lines.append(f"- {task}: {parts}")
        shoulder = long[long["quantity"] == "shoulder_flexion_by_muscles_pct"]
        if len(shoulder):
            lines += ["", "The share of the shoulder's flexion torque (inverse dynamics, RMS) the muscles carry, BIClong "
                      "and TRIlong being the only ones that cross it (where it is large, BIClong works as a shoulder "
                      "flexor and the triceps cancel its elbow moment):", ""]
            for task, g in shoulder.groupby("task", sort=False):
                parts = ", ".join(f"{COST_NAMES.get(c, c)} {v:.1f} %" for c, v in zip(g["cost"], g["value"]))
                lines.append(f"- {task}: {parts}")
    failed = long[~long["success"]].drop_duplicates(["task", "model", "cost"])
    if len(failed):
        lines += ["", "Solves that did not converge (kept, flagged): " + ", ".join(
            f"{t} {m}{'-' + c if c else ''} ({s})" for t, m, c, s in
            zip(failed["task"], failed["model"], failed["cost"], failed["status"]))]
    return "\n".join(lines) + "\n"


def _model_cost(variant: str) -> tuple[str, str]:
    model, cost = parse_variant(variant)
    return model, cost or ""


def _by_cost(g: pd.DataFrame, column: str) -> str:
    parts = []
    for cost, muscles in g.groupby(column, sort=False)["muscle"]:
        parts.append(f"{COST_NAMES.get(cost, cost)} ({', '.join(muscles)})")
    return "; ".join(parts) or "none"


def checks_table(stats: dict[tuple[str, str], dict], checks: list[plausibility.Check]) -> pd.DataFrame:
    """One row per (solve, check that applies to it), sorted like the long table."""
    rows = []
    for (task, variant), s in sorted(stats.items()):
        model, cost = parse_variant(variant)
        for row in plausibility.judge(s, task, cost, checks):
            rows.append({"task": task, "model": model, "cost": cost or "", **row, "status": s["status"],
                         "success": bool(s["success"])})
    return pd.DataFrame(rows, columns=plausibility.COLUMNS)


def check_statements(table: pd.DataFrame) -> list[str]:
    """The solves that fail a stated check, naming the check (Markdown lines)."""
    failed = plausibility.failures(table)
    if not len(table):
        return []
    head = (f"Plausibility ({len(table)} checks of {table.groupby(['task', 'model', 'cost']).ngroups} solves, "
            "config `plausibility`): ")
    if not len(failed):
        return ["", head + "every solve passes every check."]
    lines = ["", head + f"{len(failed)} fail:", ""]
    for r in failed.itertuples(index=False):
        value = "missing" if pd.isna(r.value) else f"{r.value:.3g}"
        lines.append(f"- {r.task} {COST_NAMES.get(r.cost, r.cost)}: {r.check} fails ({value})")
    return lines


def write_summary(stats_paths: dict[tuple[str, str], str], study: str, out_long: str, out_wide: str,
                  out_extremes: str, out_statements: str, out_checks: str,
                  plausibility_cfg: dict | None = None) -> pd.DataFrame:
    stats = {key: read_stats(p) for key, p in stats_paths.items()}
    long = long_table(stats, study)
    ext = extremes(long)
    checks = checks_table(stats, plausibility.checks_from_config(plausibility_cfg or {}))
    wall = {(task, *_model_cost(variant)): s["wall_s"] for (task, variant), s in stats.items()}
    write_table_csv(out_long, long)
    write_table_csv(out_wide, wide_table(long, wall))
    write_table_csv(out_extremes, ext)
    write_table_csv(out_checks, checks)
    Path(out_statements).write_text(statements(long, ext) + "\n".join(check_statements(checks)) + "\n")
    return long
