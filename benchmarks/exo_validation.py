"""Speed of one validation solve (the arm-and-muscles OCP with the exoskeleton attached) against the same solve
without the device: same task, cost, weights (the study's Table 4.13, ocp.study_weights), grid and machine, one run
each, with rigid braces the ways the pipeline can solve them: `--kinematics` prescribed (the device's kinematics solved
once along the task, with the prescription error of the solution; the default) and coupled (the device's coordinates in
the NLP: an order of magnitude slower), and `--motor-torques` designed (the motors play the torques designed on the task
by exo.validation.design, whose solve gets its own row; the default, exo.validation.motor_torques) and optimised (the
motors optimised with the muscles at exo.validation.motor_weight). With --bushing, one more row per stiffness scale (1
by default: exo.bushing's stiffness; `--bushing 1 10 100` multiplies it) with compliant braces (exo.device.compliant) in
place of the rigid body cuts, each started from the coupled rigid braces' solution (solved for it if not asked for)
through exo.bushing's continuation as the pipeline's solves are, and the figures that compare them (C, the muscles'
elbow torque, the braces' deflection).

Both NLPs are built as the pipeline builds them (`exomuscle.ocp.study_models.build`,
`exomuscle.exo.validation.solve.build` with the customised device of results/exo/<study>/device.json and exo.validation's motors and p_A). Linear algebra
runs on one thread (OMP_NUM_THREADS=1, set before anything is imported). It reads the default study's kinematics and
customised device: run `snakemake results/exo/<study>/device.json` first (or `make reproduce`).

    .venv/bin/python benchmarks/exo_validation.py [--task es] [--cost cr] [--intervals 50] [--no-codegen]
                                                  [--kinematics prescribed coupled] [--motor-torques designed optimised]
                                                  [--bushing [SCALE ...]] [--device JSON] [--json PATH]

--no-codegen evaluates both NLPs' point functions in CasADi's virtual machine (exo.validation.codegen: false); by
default both are compiled into the shared compile cache, as the pipeline's jobs do.
"""
from __future__ import annotations

import os

os.environ["OMP_NUM_THREADS"] = "1"  # before numpy/casadi load their BLAS
os.environ["OPENBLAS_NUM_THREADS"] = "1"

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import record  # noqa: E402
from exomuscle.core.config import load_config  # noqa: E402
from exomuscle.core.resources import REPO_ROOT  # noqa: E402
from exomuscle.exo.device.compliant import Bushing  # noqa: E402
from exomuscle.exo.device.definition import Device  # noqa: E402
from exomuscle.exo.device.motors import load_catalogue  # noqa: E402
from exomuscle.exo.validation.design import DesignedTorques, design_settings, play  # noqa: E402
from exomuscle.exo.sizing.solve import solve_task  # noqa: E402
from exomuscle.exo.validation.solve import build as build_with_device  # noqa: E402
from exomuscle.exo.validation.solve import load_task, rms, with_motors  # noqa: E402
from exomuscle.ocp.study_models import prepare_ocp, solver_settings  # noqa: E402
from ocp_speed import study_inputs  # noqa: E402

COLUMNS = [("task", 5), ("cost", 4), ("device", 20), ("intervals", 9), ("variables", 9), ("constraints", 11),
           ("iterations", 10), ("build s", 7), ("solve s", 8), ("s/iteration", 11), ("status", 24)]


def row(label: str, task: str, cost: str, n_intervals: int, ocp, sol) -> dict:
    return {"task": task, "cost": cost, "device": label, "n_intervals": n_intervals, "variables": ocp.nlp_size[0],
            "constraints": ocp.nlp_size[1], "iterations": sol.iterations, "build_s": ocp.build_s,
            "solve_s": sol.wall_s, "s_per_iteration": sol.wall_s / max(sol.iterations, 1), "status": sol.status,
            "weights": dict(sol.weights), "solution": sol}


def print_row(r: dict) -> None:
    values = [r["task"], r["cost"], r["device"], r["n_intervals"], r["variables"], r["constraints"], r["iterations"],
              f"{r['build_s']:.2f}", f"{r['solve_s']:.2f}", f"{r['s_per_iteration']:.3f}", r["status"]]
    print(" ".join(f"{v!s:>{w}}" for v, (_, w) in zip(values, COLUMNS)), flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="es")
    parser.add_argument("--cost", default="cr", choices=["cr", "fo", "wen"])
    parser.add_argument("--intervals", type=int, default=None, help="default: the config's ocp.n_intervals")
    parser.add_argument("--no-codegen", action="store_true", help="CasADi's virtual machine, no C compile")
    parser.add_argument("--kinematics", nargs="+", choices=["prescribed", "coupled"], default=["prescribed"],
                        help="the rigid braces' device kinematics to solve (exo.validation.device_kinematics)")
    parser.add_argument("--motor-torques", nargs="+", choices=["designed", "optimised"], default=None,
                        help="what the motors do (exo.validation.motor_torques; default the config's)")
    parser.add_argument("--bushing", type=float, nargs="*", default=None, metavar="SCALE",
                        help="also solve with compliant braces, exo.bushing's stiffness times each SCALE (default 1)")
    parser.add_argument("--config", default=str(REPO_ROOT / "config" / "config.yaml"))
    parser.add_argument("--device", default=None, help="the device's JSON (default: results/exo/<study>/device.json; "
                        "a misalignment sweep's misalignment/<group>/<offset>/device.json for a misaligned one)")
    record.add_json_option(parser)
    args = parser.parse_args()
    config = load_config(args.config)
    device_json = Path(args.device) if args.device else REPO_ROOT / "results" / "exo" / config["study"] / "device.json"
    if not device_json.exists():
        sys.exit(f"missing {device_json}: run `.venv/bin/snakemake --cores 1 results/exo/{config['study']}/device.json` "
                 "(or the sweep's exo_misaligned_device job)")
    solver_cfg = {k: v for k, v in config["ocp"].items() if k not in ("study_weights", "points_per_job")}
    if args.intervals:
        solver_cfg["n_intervals"] = args.intervals
    inputs = study_inputs(config, args.task)
    common = (solver_cfg, config["muscles"], config["recordings"]["lab_up_axis"], config["dynamics"]["gravity_m_s2"])
    weights = config["ocp"]["study_weights"][f"amm-{args.cost}"]
    weights = {k: float(weights.get(k) or 0.0) for k in ("p_T", "p_Q", "p_Mu")}
    validation = config["exo"]["validation"]
    rows = []
    with record.console(args.json):
        print(f"# One validation solve against one without the device: study {config['study']!r}, the study's "
              f"weights {weights}, p_A {validation['motor_weight']:g}, one run each, linear algebra on 1 thread, "
              f"{'virtual machine' if args.no_codegen else 'compiled point functions'}")
        print(" ".join(f"{name:>{w}}" for name, w in COLUMNS))
        model, data = load_task(inputs, *common[2:])
        settings = dataclasses.replace(solver_settings(f"amm-{args.cost}", *common[:2]), codegen=not args.no_codegen)
        ocp = prepare_ocp(model, data, settings)
        rows.append(row("none", args.task, args.cost, solver_cfg["n_intervals"], ocp, ocp.solve(weights)))
        print_row(rows[-1])
        device = with_motors(Device.from_json(device_json), validation["motors"])
        muscle_torque = {"none": rms(ocp.problem.context.muscle_elbow_torque(rows[-1]["solution"])[0])}
        modes = args.motor_torques or [validation["motor_torques"]]
        designed = None
        if "designed" in modes:  # the design's AOM solve, once, as rule exo_validation_design solves it
            settings = design_settings(config["exo"]["sizing"], solver_cfg, not args.no_codegen, "prescribed")
            design_ocp, design = solve_task(model, data, device, settings, False, load_catalogue())
            rows.append(row("design", args.task, "-", solver_cfg["n_intervals"], design_ocp, design))
            print_row(rows[-1])
            tau = design.trajectory.controls["Q_A"]
            designed = DesignedTorques(design_ocp.grid.control_times, tau, tuple(m.name for m in device.motors),
                                       design.status, design.success, "benchmark")
        kinematics = list(args.kinematics) + (["coupled"] if args.bushing is not None and "coupled" not in
                                              args.kinematics else [])
        device_weights = {**weights, "p_A": validation["motor_weight"]}
        rigid = {}
        for mode in modes:
            for kind in kinematics:
                label = f"{'exo' if kind == 'coupled' else kind}/{mode}"
                ocp, arm, _, _, prescribed = build_with_device(inputs, device, args.cost, *common,
                                                               codegen=not args.no_codegen, kinematics=kind,
                                                               motor_limits=mode == "optimised")
                if mode == "designed":
                    play(ocp, designed)
                sol = ocp.solve(device_weights)
                rigid[(kind, mode)] = sol
                rows.append(row(label, args.task, args.cost, solver_cfg["n_intervals"], ocp, sol))
                print_row(rows[-1])
                if prescribed is not None:
                    rows[-1]["prescription_error"] = prescribed.prescription_error(sol)
                    print("#   prescription error: " + ", ".join(f"{k} {v:.3g}"
                                                               for k, v in rows[-1]["prescription_error"].items()))
                muscle_torque[label] = rms(arm.muscle_elbow_torque(sol)[0])
            measured = Bushing.from_config(config["exo"]["bushing"])
            for scale in ([] if args.bushing is None else args.bushing or [1.0]):
                label = f"bushing×{scale:g}/{mode}"
                bushing = dataclasses.replace(measured.scaled(scale), continuation=measured.continuation)
                ocp, arm, _, compliant, _ = build_with_device(inputs, device, args.cost, *common,
                                                              codegen=not args.no_codegen, bushing=bushing,
                                                              motor_limits=mode == "optimised")
                if mode == "designed":
                    play(ocp, designed)
                sol, steps = compliant.solve(ocp, device_weights, rigid[("coupled", mode)])
                rows.append(row(label, args.task, args.cost, solver_cfg["n_intervals"], ocp, sol))
                print_row(rows[-1])
                muscle_torque[label] = rms(arm.muscle_elbow_torque(sol)[0])
                rows[-1].update(compliant.deflection_responses(sol), continuation=steps)
                print("#   continuation: " + ", ".join(f"×{s['stiffness_factor']:g} {s['iterations']} it "
                                                        f"{s['wall_s']:.1f} s {s['status']}" for s in steps))
        for r in rows[1:]:
            r["solve_ratio"] = r["solve_s"] / rows[0]["solve_s"]
            print(f"# {r['device']}: {r['solve_ratio']:.1f}x the solve time without the device, "
                  f"{r['build_s'] / rows[0]['build_s']:.1f}x the build time")
        for r in rows[1:]:
            if r["device"] == "design":
                continue
            r["c_pct"] = 100.0 * muscle_torque[r["device"]] / muscle_torque["none"]
            print(f"# {r['device']}: C = {r['c_pct']:.3g} % (muscles' elbow torque RMS {muscle_torque[r['device']]:.4g} "
                  f"against {muscle_torque['none']:.4g} N·m without the device)")
            if "brace_deflection_rms_mm" in r:
                print(f"#   RMS deflection " + ", ".join(f"{b} {r['brace_deflection_rms_mm'][b]:.2f} mm / "
                                                       f"{r['brace_rotation_rms_deg'][b]:.2f}°"
                                                       for b in r["brace_deflection_rms_mm"]))
        for r in rows:
            r.pop("solution", None)
    record.write(args.json, "exo_validation", rows)


if __name__ == "__main__":
    main()
