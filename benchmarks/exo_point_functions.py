"""Size of the point functions the validation's NLP evaluates: SX instructions of the point residual, Jacobian and
Lagrangian Hessian (what compile_cache compiles and IPOPT calls at every collocation point of every iteration), for
the arm alone, the arm with the rigid device and the arm with compliant braces.

Why a count: a validation solve's time goes into these functions, not into IPOPT's linear algebra (run
benchmarks/exo_validation.py with IPOPT's print_timing_statistics to see the split), and their size decides both the
compile and the evaluation time. The counts are exact and machine-independent, so two commits compare without a
side-by-side run. It reads the default study's task data and customised device, as benchmarks/exo_validation.py does.

    .venv/bin/python benchmarks/exo_point_functions.py [--task es] [--cost cr] [--json PATH]
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import record
from exomuscle.core.config import load_config
from exomuscle.core.resources import REPO_ROOT
from exomuscle.exo.device.compliant import Bushing
from exomuscle.exo.device.definition import Device
from exomuscle.exo.validation.solve import build as build_with_device
from exomuscle.exo.validation.solve import load_task, with_motors
from exomuscle.ocp.study_models import prepare_ocp, solver_settings
from ocp_speed import study_inputs

COLUMNS = [("problem", 16), ("variables/point", 15), ("rows/point", 10), ("residual", 9), ("jacobian", 9),
           ("hessian", 9), ("hessian nnz", 11)]


def sizes(label: str, ocp) -> dict:
    fns = ocp.collocation.point_derivatives()
    hess = fns["hess"]
    return {"problem": label, "variables_per_point": ocp.point_functions.ny, "rows_per_point": ocp.point_functions.n_rows,
            "residual": fns["residual"].n_instructions(), "jacobian": fns["jac"].n_instructions(),
            "hessian": hess.n_instructions(), "hessian_nnz": hess.sparsity_out(0).nnz()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="es")
    parser.add_argument("--cost", default="cr", choices=["cr", "fo", "wen"])
    parser.add_argument("--config", default=str(REPO_ROOT / "config" / "config.yaml"))
    record.add_json_option(parser)
    args = parser.parse_args()
    config = load_config(args.config)
    device_json = REPO_ROOT / "results" / "exo" / config["study"] / "device.json"
    if not device_json.exists():
        sys.exit(f"missing {device_json}: run `.venv/bin/snakemake --cores 1 {device_json.relative_to(REPO_ROOT)}` first")
    solver_cfg = {k: v for k, v in config["ocp"].items() if k not in ("study_weights", "points_per_job")}
    common = (solver_cfg, config["muscles"], config["recordings"]["lab_up_axis"], config["dynamics"]["gravity_m_s2"])
    inputs = study_inputs(config, args.task)
    device = with_motors(Device.from_json(Path(device_json)), config["exo"]["validation"]["motors"])
    rows = []
    with record.console(args.json):
        print(f"# Point functions of {args.task} {args.cost} (study {config['study']!r}), SX instructions")
        print(" ".join(f"{name:>{w}}" for name, w in COLUMNS))
        model, data = load_task(inputs, *common[2:])
        settings = dataclasses.replace(solver_settings(f"amm-{args.cost}", *common[:2]), codegen=False)
        builds = [("arm", prepare_ocp(model, data, settings))]
        for label, bushing in (("rigid braces", None), ("compliant braces", Bushing.from_config(config["exo"]["bushing"]))):
            builds.append((label, build_with_device(inputs, device, args.cost, *common, codegen=False,
                                                    bushing=bushing)[0]))
        for label, ocp in builds:
            rows.append(sizes(label, ocp))
            print(" ".join(f"{v!s:>{w}}" for v, (_, w) in zip(rows[-1].values(), COLUMNS)), flush=True)
        for r in rows[1:]:
            print(f"# {r['problem']}: Hessian {r['hessian'] / rows[0]['hessian']:.1f}x the arm's, "
                  f"Jacobian {r['jacobian'] / rows[0]['jacobian']:.1f}x")
    record.write(args.json, "exo_point_functions", rows)


if __name__ == "__main__":
    main()
