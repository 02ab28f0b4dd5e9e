"""The `exomuscle` command line: one-off solves outside Snakemake (same library, same outputs), and how an
artifact of the workflow was made (`exomuscle provenance`)."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import yaml

from exomuscle.cli.provenance import add_provenance_parser
from exomuscle.cli.rsm_fit import add_rsm_fit_parser
from exomuscle.core.config import ConfigError, deep_merge, load_config
from exomuscle.core.layout import task_inputs
from exomuscle.core.logs import setup
from exomuscle.core.vocabulary import ARM_ONLY, COSTS, MODELS, TASKS, variant_of
from exomuscle.ocp.results import write_solve
from exomuscle.ocp.study_models import build


def _solve(args: argparse.Namespace) -> int:
    overrides: dict = {}
    for extra in args.configfile or []:
        overrides = deep_merge(overrides, _yaml(extra))
    config = load_config(args.config, overrides)
    study = args.study or config["study"]
    variant = variant_of(args.model, args.cost)
    if variant == ARM_ONLY and args.pMu:
        raise SystemExit("--pMu must be 0 (or left out) for the arm-only model: it has no muscle term")
    inputs = {k: str(v) for k, v in task_inputs(config, study, args.task).items()}
    ocp = build(inputs, variant, config["ocp"], config["muscles"],
                config["recordings"]["lab_up_axis"], config["dynamics"]["gravity_m_s2"])
    sol = ocp.solve({"p_T": args.pT, "p_Q": args.pQ, "p_Mu": args.pMu})
    record = write_solve(ocp, sol, args.out, args.task, {"study": study, "variant": variant})
    summary = {k: record.get(k) for k in ("status", "success", "iter", "wall_s", "build_s", "rmse_traj_mm",
                                      "rrmse_q_pct")}
    print(json.dumps(summary, indent=1))
    return 0 if sol.success else 3


def _yaml(path: str) -> dict:
    return yaml.safe_load(Path(path).read_text()) or {}


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="exomuscle", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("solve", help="solve one optimal control problem and write its outputs into --out")
    s.add_argument("--study", help="study whose kinematics to use (default: the config's study)")
    s.add_argument("--task", required=True, choices=TASKS)
    s.add_argument("--model", required=True, choices=MODELS)
    s.add_argument("--cost", choices=COSTS, default="cr", help="muscle cost of the AMM (ignored for aom)")
    s.add_argument("--pT", type=float, required=True, help="weight of the tracking term (Eq. 4.4)")
    s.add_argument("--pQ", type=float, required=True, help="weight of the joint-torque term (Eq. 4.5)")
    s.add_argument("--pMu", type=float, default=0.0, help="weight of the muscle term (Eq. 4.6)")
    s.add_argument("--out", required=True, help="output folder (states, controls, stats.json)")
    s.add_argument("--config", default="config/config.yaml", help="the study configuration")
    s.add_argument("--configfile", action="append", help="override file(s) merged over --config")
    s.set_defaults(run=_solve)
    add_rsm_fit_parser(sub)
    add_provenance_parser(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    setup(None)
    try:
        return args.run(args)
    except (ConfigError, FileNotFoundError, KeyError, ValueError) as err:
        print(f"exomuscle: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
