"""Where a solve of one built OCP starts from, when its declared initial guess is not enough: a start carried over
from a related problem's solution, continuation over the problem's constants, and the best of several starts.

Why: with muscles the force sharing is flat and has local optima, so where IPOPT ends depends on where it starts
(the compliant braces of exo.device.compliant are the case that needed all three). The constants are NLP parameters
(ocp.parts.Constant), so a continuation's steps and every start reuse the one build.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from exomuscle.ocp.engine import OCP, Solution
from exomuscle.ocp.results import objective


def record(sol: Solution) -> dict:
    """What a strategy records of each solve it makes."""
    return {"status": sol.status, "iterations": sol.iterations, "wall_s": sol.wall_s, "success": sol.success}


def start_from(ocp: OCP, solution: Solution, rows: Mapping[str, Sequence[int]] | None = None) -> dict:
    """A primal start for `ocp` from `solution` of a related problem: every block the two share by name, restricted
    to `rows` of the solution's block where given (block name -> row indices), the others at `ocp`'s declared
    guess."""
    rows = rows or {}
    guess = ocp.unpack(ocp.initial_guess())
    source = solution.trajectory
    for kind in ("nodes", "points", "controls", "parameters"):
        mine, theirs = getattr(guess, kind), getattr(source, kind)
        for name in mine:
            if name in theirs:
                mine[name][:] = theirs[name][rows[name]] if name in rows else theirs[name]
    return {"x": ocp.pack(guess)}


def continuation(ocp: OCP, weights: Mapping[str, float], steps: Sequence[Mapping[str, Any]], start: dict | None = None,
                 primal_dual: bool = True) -> tuple[Solution, list[dict]]:
    """`ocp` solved at each of `steps` (its constants, in order: the last is the problem wanted), the first from
    `start` (None: the declared guess), each next one from the last that converged (`primal_dual`: with its
    multipliers and IPOPT's warm-start options, else its primal values only). Returns the last solution and one
    record per step."""
    records = []
    for constants in steps:
        sol = ocp.solve(weights, warm_start=start, constants=constants)
        records.append(record(sol))
        if sol.success:
            start = sol.primal_dual if primal_dual else {"x": sol.w}
    return sol, records


def best_of(ocp: OCP, weights: Mapping[str, float], starts: Mapping[str, Mapping[str, np.ndarray]],
            constants: Mapping[str, Any] | None = None) -> tuple[Solution, str, list[dict]]:
    """`ocp` solved from each of `starts` (label -> a primal-dual solution of a problem with the same layout),
    keeping the converged solution of lowest objective (none converged: the lowest of all, flagged by its status).
    Returns the kept solution, its label and one record per start (with its label and objective)."""
    if not starts:
        raise ValueError("best of several starts: no start solution given")
    n = ocp.initial_guess().size
    tried = []
    for label, start in starts.items():
        if np.asarray(start["x"]).size != n:
            raise ValueError(f"start {label!r}: its solution has {np.asarray(start['x']).size} variables, this "
                             f"problem {n} (not the same layout)")
        sol = ocp.solve(weights, warm_start=dict(start), constants=constants)
        tried.append((label, sol, {"start": label, **record(sol), "objective": objective(sol)["total"]}))
    pool = [t for t in tried if t[1].success] or tried
    label, sol, _ = min(pool, key=lambda t: t[2]["objective"])
    return sol, label, [t[2] for t in tried]
