"""Speed of the dynamic sizing's trials (exo.sizing, Table 5.1) against the arm alone: each trial solved as its job
solves it (`exomuscle.exo.sizing.solve.solve_trial`: the arm-only model with the customised device, every exo task,
springs free and shared by default), beside the same tasks solved without the device at the sizing's weights and grid,
one run each, same machine. A derived trial (S1, S2) needs its basis' record: it reads results/exo/<study>/sizing/
<basis>.json, so run the sizing first (`make reproduce` or `snakemake exo_sizing`); the active trials need only the
customised device.

    .venv/bin/python benchmarks/exo_sizing.py [--trials control a7 s2] [--kinematics prescribed coupled] [--codegen]
                                              [--json PATH]

--kinematics solves each trial with each way of putting the device in the OCP (exo.sizing.device_kinematics;
default: the config's), one after the other in the same run.

The pipeline's default, exo.sizing.codegen false, evaluates the point functions in CasADi's virtual machine (each trial
being another problem, compiling each costs more than it saves); --codegen compiles them, as ocp_speed.py does.
"""
from __future__ import annotations

import os

os.environ["OMP_NUM_THREADS"] = "1"  # before numpy/casadi load their BLAS
os.environ["OPENBLAS_NUM_THREADS"] = "1"

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import record  # noqa: E402
from exomuscle.core.config import load_config  # noqa: E402
from exomuscle.core.resources import REPO_ROOT  # noqa: E402
from exomuscle.exo.device.definition import Device  # noqa: E402
from exomuscle.exo.device.motors import load_catalogue  # noqa: E402
from exomuscle.exo.inputs import load_tasks  # noqa: E402
from exomuscle.exo.sizing.selection import SelectionSteps, motor_demand, select_motors, select_springs  # noqa: E402
from exomuscle.exo.sizing.solve import SizingSettings, solve_trial  # noqa: E402
from exomuscle.exo.sizing.stage import design  # noqa: E402
from exomuscle.ocp.study_models import prepare_ocp  # noqa: E402
from ocp_speed import study_inputs  # noqa: E402

COLUMNS = [("trial", 8), ("device", 10), ("tasks", 9), ("iterations", 10), ("wall s", 7), ("x arm", 6), ("status", 40)]


def print_row(r: dict) -> None:
    values = [r["trial"], r.get("device_kinematics", "-"), " ".join(r["tasks"]), r["iterations"], f"{r['wall_s']:.1f}",
              "-" if r.get("ratio") is None else f"{r['ratio']:.1f}", " ".join(sorted(set(r["statuses"])))]
    print(" ".join(f"{v!s:>{w}}" for v, (_, w) in zip(values, COLUMNS)), flush=True)


def basis_choices(trial, base_dir, steps, catalogue):
    """A derived trial's motors and springs from its basis' record, as the sizing's job derives them."""
    path = base_dir / f"{trial.basis}.json"
    if not path.exists():
        sys.exit(f"missing {path}: trial {trial.name} derives from {trial.basis}; run `snakemake exo_sizing` first")
    basis = json.loads(path.read_text())
    springs = (select_springs({t: r["springs"] for t, r in basis["tasks"].items()}, steps)
               if basis["springs_free"] else basis["selected_springs"] or None)
    motors = dict(trial.motors)
    if trial.select == "motors":
        motors = {s: m["model"] for s, m in select_motors(motor_demand(basis["tasks"]), catalogue,
                                                          steps.motor_margin).items()}
    if springs:
        springs = {k: {q: v for q, v in s.items() if q != "from_task"} for k, s in springs.items()}
    return motors, springs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", nargs="+", default=["control", "a7"])
    parser.add_argument("--kinematics", nargs="+", choices=["prescribed", "coupled"], default=None,
                        help="exo.sizing.device_kinematics to solve each trial with (default: the config's)")
    parser.add_argument("--codegen", action="store_true", help="compile the point functions (default: as the config)")
    parser.add_argument("--config", default=str(REPO_ROOT / "config" / "config.yaml"))
    record.add_json_option(parser)
    args = parser.parse_args()
    config = load_config(args.config)
    exo, study = config["exo"], config["study"]
    device_json = REPO_ROOT / "results" / "exo" / study / "device.json"
    if not device_json.exists():
        sys.exit(f"missing {device_json}: run `.venv/bin/snakemake --cores 1 results/exo/{study}/device.json`")
    sizing_cfg = exo["sizing"]
    settings = SizingSettings.from_config(sizing_cfg)
    if args.codegen:
        settings = dataclasses.replace(settings, codegen=True)
    inputs = {t: study_inputs(config, t) for t in exo["tasks"]}
    model, tasks = load_tasks(inputs, config["recordings"]["lab_up_axis"], config["dynamics"]["gravity_m_s2"])
    catalogue = load_catalogue()
    base = Device.from_json(device_json)
    trials = design(base, sizing_cfg["trials"], catalogue)
    steps = SelectionSteps.from_config(sizing_cfg.get("selection", {}))
    rows = []
    with record.console(args.json):
        print(f"# The sizing's trials against the arm alone: study {study!r}, weights {dict(settings.weights)}, "
              f"{settings.n_intervals} intervals, springs {'shared' if settings.shared_springs else 'per task'}, "
              f"{'compiled' if settings.codegen else 'virtual machine'}, one run each, linear algebra on 1 thread")
        print(" ".join(f"{name:>{w}}" for name, w in COLUMNS))
        arm = {"trial": "arm", "tasks": sorted(tasks), "iterations": 0, "wall_s": 0.0, "statuses": []}
        start = time.perf_counter()
        arm_weights = {k: v for k, v in settings.weights.items() if k != "p_A"}
        for task in sorted(tasks):
            sol = prepare_ocp(model, tasks[task], settings.ocp_settings()).solve(arm_weights)
            arm["iterations"] += sol.iterations
            arm["statuses"].append(sol.status)
        arm["wall_s"] = time.perf_counter() - start
        rows.append(arm)
        print_row(arm)
        for name in args.trials:
            if name not in trials:
                sys.exit(f"unknown trial {name!r}; exo.sizing.trials: {list(trials)}")
            trial = trials[name]
            motors, springs = dict(trial.motors), None
            if trial.derived:
                motors, springs = basis_choices(trial, REPO_ROOT / "results" / "exo" / study / "sizing", steps,
                                                catalogue)
            for kinematics in args.kinematics or [settings.device_kinematics]:
                start = time.perf_counter()
                rec = solve_trial(model, tasks, base, trial, motors,
                                  dataclasses.replace(settings, device_kinematics=kinematics), catalogue, springs)
                wall = time.perf_counter() - start
                r = {"trial": name, "device_kinematics": kinematics, "tasks": sorted(rec["tasks"]), "wall_s": wall,
                     "ratio": wall / arm["wall_s"], "iterations": sum(t["iterations"] for t in rec["tasks"].values()),
                     "statuses": [t["status"] for t in rec["tasks"].values()],
                     "solve_s": {t: v["wall_s"] for t, v in rec["tasks"].items()}}
                rows.append(r)
                print_row(r)
        print("# wall s: build and solve of every task (a shared-spring trial is one NLP over them); x arm: over the "
              "arm alone's")
    record.write(args.json, "exo_sizing", rows)


if __name__ == "__main__":
    main()
