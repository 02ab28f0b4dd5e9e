"""Speed of the optimal control problem: build once per (task, model, cost), solve the study's weights.

For every (task, model, cost) the NLP is built once, exactly as the pipeline builds it (config/config.yaml,
`exomuscle.ocp.stage.build`), then the study's optimal weights (Table 4.13, config `ocp.study_weights`) are
solved `--repeat` times from the study's initial guess. Linear algebra runs on one thread (OMP_NUM_THREADS=1,
set here before anything is imported) and MUMPS is IPOPT's sequential build, so the numbers are one core's.
It reads the default study's kinematics under results/: run `make reproduce` first. With --json the record's
rows carry more than the table: constraints, every repeat's solve time and status, ms per Hessian and Jacobian
call, the weights.

    .venv/bin/python benchmarks/ocp_speed.py [--tasks efe] [--models aom amm] [--costs cr fo wen]
                                             [--initial-forces floor elbow_sharing] [--ipopt JSON] [--intervals 50]
                                             [--repeat 5] [--cold-cache] [--json PATH]

--ipopt sets IPOPT options over the config's (ocp.ipopt), the way a lever is measured before it becomes a default.
--cold-cache compiles the point functions into a fresh cache (the first build on a machine); by default the
shared cache (~/.cache/exomuscle or $EXOMUSCLE_CACHE) is used, as a pipeline job would.
"""
from __future__ import annotations

import os

os.environ["OMP_NUM_THREADS"] = "1"  # before numpy/casadi load their BLAS
os.environ["OPENBLAS_NUM_THREADS"] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402

import record  # noqa: E402
from exomuscle.core.config import load_config  # noqa: E402
from exomuscle.core.resources import REPO_ROOT  # noqa: E402
from exomuscle.ocp.study_models import build  # noqa: E402

COLUMNS = [("task", 5), ("model", 5), ("cost", 4), ("forces guess", 13), ("intervals", 9), ("variables", 9), ("iterations", 10),
           ("build s", 7), ("solve s", 7), ("s/iteration", 11), ("status", 24)]


def study_inputs(config: dict, task: str) -> dict[str, str]:
    """The files the pipeline's OCP job of `task` reads (workflow/rules/common.smk: ocp_task_inputs)."""
    kin = REPO_ROOT / "results" / "kinematics" / config["study"]
    inputs = {"kinematics": kin / task / "kinematics.csv", "torques": kin / task / "torques.csv",
              "thorax": kin / task / "thorax_pose.csv",
              "model": kin / "calibration" / config["subject"]["id"] / "model.json"}
    missing = [str(p) for p in inputs.values() if not p.exists()]
    if missing:
        sys.exit("missing inputs of the default study: " + ", ".join(missing) + "\nrun `make reproduce` first "
                 "(or `.venv/bin/snakemake --cores 2` for the kinematics only)")
    return {k: str(p) for k, p in inputs.items()}


def variants(models: list[str], costs: list[str]) -> list[tuple[str, str]]:
    """(model, cost) pairs; the arm-only model has no muscle cost."""
    out = []
    for m in models:
        out += [("aom", "-")] if m == "aom" else [(m, c) for c in costs]
    return out


def run(config: dict, task: str, model: str, cost: str, n_intervals: int, repeat: int, guess: str,
        ipopt: dict | None = None) -> dict:
    variant = "aom" if model == "aom" else f"{model}-{cost}"
    solver_cfg = {k: v for k, v in config["ocp"].items() if k not in ("study_weights", "points_per_job")}
    solver_cfg["n_intervals"], solver_cfg["initial_forces"] = n_intervals, guess
    solver_cfg["ipopt"] = {**solver_cfg["ipopt"], **(ipopt or {})}
    ocp = build(study_inputs(config, task), variant, solver_cfg, config["muscles"], config["recordings"]["lab_up_axis"],
                config["dynamics"]["gravity_m_s2"])
    w = config["ocp"]["study_weights"][variant]
    sols = [ocp.solve(w) for _ in range(repeat)]
    walls = [s.wall_s for s in sols]
    stats = sols[-1].solver_stats
    calls = {k: stats.get(f"t_wall_nlp_{k}", 0.0) / max(stats.get(f"n_call_nlp_{k}", 0), 1)
             for k in ("hess_l", "jac_g")}
    solve_s = statistics.median(walls)
    return {"task": task, "model": model, "cost": cost, "initial_forces": guess, "n_intervals": n_intervals, "variables": ocp.nlp_size[0],
            "constraints": ocp.nlp_size[1], "iterations": sols[-1].iterations, "build_s": ocp.build_s,
            "solve_s": solve_s, "s_per_iteration": solve_s / max(sols[-1].iterations, 1),
            "status": sols[-1].status, "statuses": sorted({s.status for s in sols}), "solve_s_all": walls,
            "hessian_ms_per_call": 1e3 * calls["hess_l"], "jacobian_ms_per_call": 1e3 * calls["jac_g"],
            "repeat": repeat, "weights": w, "ipopt": ipopt or {}}


def print_row(row: dict) -> None:
    values = [row["task"], row["model"], row["cost"], row["initial_forces"], row["n_intervals"], row["variables"], row["iterations"],
              f"{row['build_s']:.2f}", f"{row['solve_s']:.2f}", f"{row['s_per_iteration']:.3f}", row["status"]]
    print(" ".join(f"{v!s:>{w}}" for v, (_, w) in zip(values, COLUMNS)), flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", nargs="+", default=["efe"])
    parser.add_argument("--models", nargs="+", default=["aom", "amm"], choices=["aom", "amm"])
    parser.add_argument("--costs", nargs="+", default=["cr", "fo", "wen"], choices=["cr", "fo", "wen"])
    parser.add_argument("--initial-forces", nargs="+", choices=["floor", "elbow_sharing"], default=None,
                        help="the forces' initial guesses to solve from (ocp.initial_forces; default the config's)")
    parser.add_argument("--ipopt", type=json.loads, default={}, metavar="JSON",
                        help="IPOPT options over the config's ocp.ipopt, e.g. '{\"mu_oracle\": \"loqo\"}'")
    parser.add_argument("--intervals", type=int, default=50)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--config", default=str(REPO_ROOT / "config" / "config.yaml"))
    parser.add_argument("--cold-cache", action="store_true", help="compile into a fresh cache (first build)")
    record.add_json_option(parser)
    args = parser.parse_args()
    config = load_config(args.config)
    cold = tempfile.TemporaryDirectory(prefix="exomuscle-cache-") if args.cold_cache else None  # removed at exit
    if cold:
        os.environ["EXOMUSCLE_CACHE"] = cold.name
    rows = []
    with record.console(args.json):
        print(f"# OCP speed: study {config['study']!r}, IPOPT + MUMPS (sequential), linear algebra on 1 thread "
              f"(OMP_NUM_THREADS={os.environ['OMP_NUM_THREADS']}); solve s = median of {args.repeat}, "
              f"{'cold' if args.cold_cache else 'shared'} compile cache")
        print(" ".join(f"{name:>{w}}" for name, w in COLUMNS))
        for task in args.tasks:
            for model, cost in variants(args.models, args.costs):
                for guess in args.initial_forces or [config["ocp"]["initial_forces"]]:
                    rows.append(run(config, task, model, cost, args.intervals, args.repeat, guess, args.ipopt))
                    print_row(rows[-1])
    record.write(args.json, "ocp_speed", rows)


if __name__ == "__main__":
    main()
