"""GA stage: the study's NSGA-II weight search (4.1.2.1.2) on one task's OCP, its optimum and Table 4.5 beside ours.

One rule runs the whole search: every individual is one OCP solve on a process pool of the rule's threads (or
a Dask cluster), through a store of solved points (a point is never solved twice, across generations, reruns
and resumed runs) and a checkpoint per generation. Neither is a rule output: Snakemake deletes the outputs of a
failed job, and these are what a killed run resumes from. Both are keyed by what produced them (the search
settings, the OCP settings and the content of the task's files), so a changed setting starts afresh and never
reads a stale solve.

The search's optimum is the front's point of highest overall desirability (Derringer-Suich, each response
scaled over the range of the search's converged evaluations, with the calibration's shapes and weights): the study picked the front point
that "minimized both response variables"; with a true trade-off no point does, and this is the calibration's
own rule for one. It is then solved again from a fresh build, as `exomuscle solve` would, and its responses
must be the recorded ones.
"""
from __future__ import annotations

import hashlib
import json
import logging
from pathlib import Path

import numpy as np
import pandas as pd

from exomuscle.core.io import write_table_csv, write_text_atomic
from exomuscle.core.resources import resource
from exomuscle.ga.evaluation import OBJECTIVES, CachedEvaluator, OcpSolver, SerialEvaluator
from exomuscle.ga.outputs import write_outputs
from exomuscle.ga.parallel import DaskEvaluator, PoolEvaluator
from exomuscle.ga.search import run_search
from exomuscle.ga.settings import GASettings
from exomuscle.ga.store import SolveStore, settings_key
from exomuscle.ocp.pool import solve_record
from exomuscle.ocp.study_models import build
from exomuscle.rsm.surface import Desirability

log = logging.getLogger(__name__)
INPUT_KEYS = ("kinematics", "torques", "thorax", "model")


def build_arguments(inputs: dict, variant: str, build_params: dict) -> tuple:
    """The arguments of `exomuscle.ocp.study_models.build` for the searched variant (picklable)."""
    return ({k: str(inputs[k]) for k in INPUT_KEYS}, variant, build_params["solver"], build_params["muscles"],
            build_params["lab_up_axis"], build_params["gravity"])


def solve_key(inputs: dict, task: str, variant: str, build_params: dict) -> str:
    """What a solve depends on: the task's files (by content), the variant and the OCP settings."""
    digests = {k: hashlib.sha256(Path(inputs[k]).read_bytes()).hexdigest() for k in INPUT_KEYS}
    return settings_key({"task": task, "variant": variant, "files": digests, **build_params})


def make_evaluator(runner: dict, args: tuple, task: str, threads: int):
    """A process pool of `threads` workers (one: in this process), or Dask (runner.kind 'dask')."""
    if runner["kind"] == "dask":
        dask = runner.get("dask") or {}
        return DaskEvaluator.connect(OcpSolver(build, args, task=task), address=dask.get("address"),
                                     slurm=dask.get("slurm"), n_workers=max(1, threads))
    if threads <= 1:
        return SerialEvaluator(OcpSolver(build, args, task=task))
    return PoolEvaluator(build, args, processes=threads, task=task)


def search_weights(inputs: dict, task: str, ga_cfg: dict, build_params: dict, desirability_cfg: dict,
                   threads: int, out_dir: str, state_dir: str, store_path: str) -> dict:
    """The search (resumed from its checkpoint if one exists), its tables, its optimum (optimum.json) and the
    study's Table 4.5 beside our front (pareto_vs_thesis.csv); returns the summary."""
    settings = GASettings.from_mapping(ga_cfg["search"])
    variant = ga_cfg["variant"]
    args = build_arguments(inputs, variant, build_params)
    key = solve_key(inputs, task, variant, build_params)
    run_key = settings_key({"solves": key, "search": settings.as_dict()})
    checkpoint = Path(state_dir) / f"checkpoint_{run_key[:16]}.pkl"
    log.info("NSGA-II over %s (%s space) on %s %s: population %d, at most %d generations, %d workers (%s); "
             "store %s, checkpoint %s", list(settings.bounds), settings.space, task, variant, settings.pop_size,
             settings.max_generations, threads, ga_cfg["runner"]["kind"], store_path, checkpoint)
    evaluator = make_evaluator(ga_cfg["runner"], args, task, threads)
    try:
        with SolveStore(store_path, key) as store:
            result = run_search(CachedEvaluator(evaluator, store), settings, checkpoint,
                                summary_extra={"task": task, "variant": variant, "settings_key": key,
                                               "workers": threads, "runner": ga_cfg["runner"]["kind"]})
    finally:
        evaluator.close()
    write_outputs(out_dir, result)
    optimum = choose_optimum(result.pareto, result.evaluations, list(settings.bounds), desirability_cfg)
    optimum["verification"] = verify(optimum, args, task, settings.fixed_weights)
    write_text_atomic(Path(out_dir) / "optimum.json", json.dumps(optimum, indent=1) + "\n")
    beside_thesis(result.pareto, list(settings.bounds), Path(out_dir) / "pareto_vs_thesis.csv")
    log.info("search ended (%s) after %d generations, %d solves, %d cache hits, %.0f s; optimum %s: %s",
             result.summary["stop_reason"], result.summary["generations"], result.summary["n_solves"],
             result.summary["n_cache_hits"], result.summary["wall_s"], optimum["weights"], optimum["responses"])
    return result.summary


def choose_optimum(pareto: pd.DataFrame, evaluations: pd.DataFrame, weights: list[str], desirability_cfg: dict
                   ) -> dict:
    """The converged front point of highest overall desirability, each response scaled over the range of every
    converged evaluation of the search (as the calibration scales over its design; over the front alone, each
    end would be 0 in one response). Ties: the first in pareto.csv's order."""
    front = pareto[pareto["success"].astype(bool)].drop_duplicates(weights).reset_index(drop=True)
    if front.empty:
        raise ValueError("the search's front has no converged solve: no optimum (see evaluations.csv)")
    observed = evaluations[evaluations["success"].astype(bool)]
    D = np.ones(len(front))
    total_weight = 0.0
    for r in OBJECTIVES:
        c = desirability_cfg["responses"][r]
        seen = observed[r].to_numpy(float)
        if np.ptp(seen) == 0:
            continue  # a response equal everywhere does not choose
        d = Desirability(low=c.get("low"), high=c.get("high"), s=c["shape"], weight=c["weight"]).resolved(seen)
        D *= d(front[r].to_numpy(float)) ** d.weight
        total_weight += d.weight
    D = D ** (1.0 / total_weight) if total_weight else D
    best = int(np.argmax(D))
    row = front.iloc[best]
    return {"rule": "highest overall desirability on the front (responses scaled over every converged evaluation)",
            "weights": {w: float(row[w]) for w in weights}, "desirability": float(D[best]),
            "responses": {r: float(row[r]) for r in OBJECTIVES}, "status": str(row["status"]),
            "front_unique_points": len(front)}


def verify(optimum: dict, args: tuple, task: str, fixed_weights: dict) -> dict:
    """The optimum solved again from a fresh build: its responses must be the search's (no order effect)."""
    record = solve_record(build(*args), {**optimum["weights"], **fixed_weights}, task)
    same = all(record[r] == optimum["responses"][r] for r in OBJECTIVES)
    if not same:
        log.error("the optimum solved again gives %s, the search recorded %s",
                  {r: record[r] for r in OBJECTIVES}, optimum["responses"])
    return {"status": record["status"], "success": record["success"], **{r: record[r] for r in OBJECTIVES},
            "identical": bool(same)}


def beside_thesis(pareto: pd.DataFrame, weights: list[str], out_csv: str | Path) -> pd.DataFrame:
    """Our front's distinct points and the study's Table 4.5, one block under the other (source column)."""
    study = pd.read_csv(resource("thesis", "thesis_table_4_5.csv"), comment="#")
    ours = pareto.drop_duplicates(weights)[[*weights, *OBJECTIVES, "status"]].assign(source="ours")
    table = pd.concat([ours, study.assign(source="thesis_table_4_5", status="")], ignore_index=True)
    table = table[["source", *weights, *OBJECTIVES, "status"]]
    write_table_csv(out_csv, table)
    return table
