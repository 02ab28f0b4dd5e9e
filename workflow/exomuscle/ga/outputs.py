"""The files the GA stage writes from a SearchResult, one writer each:

    evaluations.csv   every individual evaluated: generation (0 = the initial population), individual (its
                      place in its generation), the weights, the raw responses and status (rmse_traj_mm, iter,
                      status, success, wall_s, cache_hit), penalised (whether the selection saw a penalty), and
                      the objectives the selection saw (f_rmse_traj_mm, f_iter)
    pareto.csv        the final population's rank-0 front, same columns, by f_rmse_traj_mm then f_iter
    convergence.csv   per generation: front size (and unique points), hypervolume of the front's penalised
                      objectives against summary.json's hv_reference, gamultiobj's spread, best value of each
                      objective on the front, solves and cache hits so far, elapsed seconds
    summary.json      wall_s, n_evaluations, n_solves, n_cache_hits, n_failed, generations, stop_reason, seed,
                      space, settings, hv_reference, front size, sessions (1 + times resumed), the caller's extras

Numbers are written with the project's fixed format (%.10g), except the weights, written with all the digits
that read back to the same double (repr), so a point of pareto.csv can be solved again exactly (pandas' read_csv reads
them back to the same doubles).
"""
from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from exomuscle.core.io import write_table_csv, write_text_atomic
from exomuscle.ga.search import SearchResult


def write_evaluations(path: str | Path, result: SearchResult) -> None:
    _csv(path, result.evaluations, _weights(result))


def write_pareto(path: str | Path, result: SearchResult) -> None:
    _csv(path, result.pareto, _weights(result))


def write_convergence(path: str | Path, result: SearchResult) -> None:
    _csv(path, result.convergence)


def write_summary(path: str | Path, result: SearchResult) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(path, json.dumps(result.summary, indent=1, allow_nan=False, default=_plain) + "\n")


def write_outputs(out_dir: str | Path, result: SearchResult) -> dict[str, Path]:
    """All four files under `out_dir`; returns their paths by name."""
    out = Path(out_dir)
    paths = {name: out / name for name in ("evaluations.csv", "pareto.csv", "convergence.csv", "summary.json")}
    write_evaluations(paths["evaluations.csv"], result)
    write_pareto(paths["pareto.csv"], result)
    write_convergence(paths["convergence.csv"], result)
    write_summary(paths["summary.json"], result)
    return paths


def _weights(result: SearchResult) -> list[str]:
    settings = result.summary["settings"]
    return [*settings["bounds"], *settings["fixed_weights"]]


def _csv(path: str | Path, table: pd.DataFrame, exact: list[str] = ()) -> None:
    table = table.copy()
    for column in exact:
        table[column] = table[column].map(lambda v: repr(float(v)))
    write_table_csv(path, table)


def _plain(value):
    if hasattr(value, "item"):  # numpy scalars
        return value.item()
    raise TypeError(f"summary.json: {type(value).__name__} is not JSON")
