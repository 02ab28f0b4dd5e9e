"""Contracts of the files the OCP stage passes to later jobs: design tables in, stats.json and responses out.

- design.csv: one row per point, `point_id` and every weight (core.vocabulary.WEIGHTS); written by the stage
  that owns the design (ocp study weights, rsm iterations, ...), read here only (`read_design`).
- stats.json: one solve (ocp.results.write_solve is its only writer); `read_stats` checks what later jobs read.
- responses.csv: one row per solved point (`response_row` makes one from stats, `write_responses` writes
  the table, `read_responses` reads it): the weights, the solver's status, iterations and time, the study's
  responses, how the muscles share the joints' torque (muscles.sharing) and each objective term. A term or response the problem lacks (the arm-only model has no muscle
  term and no rRMSE_Q) is left empty, never 0.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from exomuscle.core.io import write_table_csv
from exomuscle.core.vocabulary import TERM_WEIGHTS, WEIGHTS
from exomuscle.muscles import sharing

DESIGN_COLUMNS = ["point_id", *WEIGHTS]
SOLVER_COLUMNS = ["status", "success", "iter", "wall_s"]
RESPONSES = ["rmse_traj_mm", "rrmse_q_pct", *sharing.RESPONSES]
STATS_KEYS = ("status", "success", "iter", "wall_s", "weights", "objective")


def response_columns(terms: list[str] | tuple[str, ...] = tuple(TERM_WEIGHTS)) -> list[str]:
    """The columns of a responses table: the study's terms (T, Q, Mu) and any further ones, then the total."""
    extra = [t for t in terms if t not in TERM_WEIGHTS]
    return DESIGN_COLUMNS + SOLVER_COLUMNS + RESPONSES + list(TERM_WEIGHTS) + extra + ["objective"]


def read_design(path: str | Path) -> pd.DataFrame:
    design = pd.read_csv(path)
    missing = set(DESIGN_COLUMNS) - set(design.columns)
    if missing:
        raise ValueError(f"{path}: design table lacks columns {sorted(missing)}")
    if design["point_id"].duplicated().any():
        twice = design.loc[design["point_id"].duplicated(), "point_id"].tolist()
        raise ValueError(f"{path}: duplicate point_id {twice}")
    return design


def design_weights(row: pd.Series | dict) -> dict[str, float]:
    """The weights of one design row (every weight column; the solve refuses a non-zero one it has no term for)."""
    return {w: float(row[w]) for w in WEIGHTS}


def read_stats(path: str | Path) -> dict:
    stats = json.loads(Path(path).read_text())
    missing = [k for k in STATS_KEYS if k not in stats]
    if missing:
        raise ValueError(f"{path}: not a solve's stats.json (no {missing})")
    return stats


def response_row(stats: dict, point_id, design_row: dict[str, float]) -> dict:
    """One row of a responses table from a solve's stats and the weights its design row gave."""
    objective = stats["objective"]
    terms = {k: v for k, v in objective.items() if k not in ("weighted", "total")}
    return {"point_id": point_id, **{w: design_row[w] for w in WEIGHTS},
            **{k: stats[k] for k in SOLVER_COLUMNS}, **{r: stats.get(r) for r in RESPONSES},
            **{t: terms.get(t, np.nan) for t in TERM_WEIGHTS},
            **{t: v for t, v in terms.items() if t not in TERM_WEIGHTS},
            "objective": objective["total"]}


def write_responses(path: str | Path, rows: list[dict], terms: list[str] | tuple[str, ...] = tuple(TERM_WEIGHTS)
                    ) -> pd.DataFrame:
    table = pd.DataFrame(rows, columns=response_columns(terms))
    write_table_csv(path, table)
    return table


def read_responses(path: str | Path) -> pd.DataFrame:
    table = pd.read_csv(path)
    missing = [c for c in response_columns() if c not in table]
    if missing:
        raise ValueError(f"{path}: not a responses table (no columns {missing})")
    return table
