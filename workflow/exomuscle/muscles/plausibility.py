"""The stated checks a solve's forces must pass before anyone believes them (config `plausibility`).

A converged solve can still share the torque in a way no physiologist would accept; each check names one response
of the solve's stats.json (muscles.sharing, ocp.study_models), its upper limit and, optionally, the costs and tasks
it applies to (Crowninshield's cost pays for no opposing force, so only its antagonist share has a limit; the peak
activation's limit is for the light daily tasks). A response the solve lacks fails its check: a solve without
muscles has no check to pass, so every check applies to solves with muscles only.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import pandas as pd

COLUMNS = ["task", "model", "cost", "check", "value", "limit", "passed", "status", "success"]


@dataclass(frozen=True)
class Check:
    """`response` at most `limit`, for the solves of `costs` on `tasks` (None: every cost or task)."""

    response: str
    limit: float
    costs: tuple[str, ...] | None = None
    tasks: tuple[str, ...] | None = None

    def applies(self, task: str, cost: str | None) -> bool:
        return (cost is not None and (self.costs is None or cost in self.costs)
                and (self.tasks is None or task in self.tasks))

    @property
    def name(self) -> str:
        return f"{self.response} <= {self.limit:g}"


def checks_from_config(cfg: Mapping) -> list[Check]:
    """The config's `plausibility`: {response: {max, costs?, tasks?}}."""
    return [Check(response, float(c["max"]), tuple(c["costs"]) if c.get("costs") else None,
                  tuple(c["tasks"]) if c.get("tasks") else None) for response, c in cfg.items()]


def judge(stats: Mapping, task: str, cost: str | None, checks: list[Check]) -> list[dict]:
    """One row per check that applies to this solve: its value, the limit and whether it passed."""
    rows = []
    for check in checks:
        if not check.applies(task, cost):
            continue
        value = stats.get(check.response)
        rows.append({"check": check.name, "value": None if value is None else float(value), "limit": check.limit,
                     "passed": value is not None and float(value) <= check.limit})
    return rows


def failures(table: pd.DataFrame) -> pd.DataFrame:
    """The rows of a checks table whose check failed."""
    return table[~table["passed"].astype(bool)] if len(table) else table
