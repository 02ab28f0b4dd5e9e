"""OpenSim Moco's MocoInverse against our Crowninshield solve on the same motion: wall time, iterations, and what
its convergence tolerance and the elbow reserve's optimal force do to the forces.

One run each, same machine, one thread each (ours: OMP_NUM_THREADS=1, MUMPS; Moco: OPENSIM_MOCO_PARALLEL=0).
Ours: the AMM-Cr OCP built and solved at the study's weights (Table 4.13) on the default study's E.FE, as the
functional-task stage does. Moco: `exomuscle.moco` with the config's `moco` section (its model exported with
moco.gravity), one row per (convergence tolerance = constraint tolerance, elbow reserve optimal force); the other
coordinates' reserves keep moco.reserves.optimal_force_nm. Columns: status, iterations, wall times (Moco: the
whole subprocess, MocoInverse.solve, and Moco's solver alone; ours: build and solve), the elbow reserve's
share of the required elbow torque at the peak of inverse dynamics, the largest peak triceps force, and the
largest RMS(F_moco - F_ours)/F_max over the muscles (interior times, as moco_comparison.csv).
`--shoulder-reserves R...` adds runs at the default tolerance with the three glenohumeral coordinates' reserves at R
(the biceps and triceps long heads cross the shoulder: how much of its torque they take moves the biceps split).
`--uniform-reserve R` adds a run with every reserve at R N·m (at R = 1 the scapula's and wrist's torques, which
no muscle crosses, cost 1e2 times a muscle at F_max: IPOPT stopped with Error_In_Step_Computation after 506
iterations, 236 s, the triceps at F_max).
It reads the default study's kinematics under results/ (make reproduce, or snakemake results/kinematics/...).

    .venv/bin/python benchmarks/moco_inverse.py [--tolerances 1e-3 1e-6] [--elbow-reserves 1 100]
                                                [--shoulder-reserves 10 1e4] [--uniform-reserve 1] [--json PATH]
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import tempfile
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import record  # noqa: E402
from exomuscle.core.config import load_config  # noqa: E402
from exomuscle.core.layout import task_inputs  # noqa: E402
from exomuscle.core.resources import REPO_ROOT  # noqa: E402
from exomuscle.export.osim import write_osim  # noqa: E402
from exomuscle.model.definition import Model  # noqa: E402
from exomuscle.moco.comparison import rms  # noqa: E402
from exomuscle.moco.inverse import MocoSettings, build_request, run  # noqa: E402
from exomuscle.moco.sides import inverse_dynamics_at, moco_side, ours_side  # noqa: E402
from exomuscle.moco.stage import model_gravity  # noqa: E402
from exomuscle.muscles.definition import MUSCLES, load_parameters  # noqa: E402
from exomuscle.ocp.results import write_solve  # noqa: E402
from exomuscle.ocp.study_models import build  # noqa: E402

E = "elbow_flexion"
TRICEPS = [MUSCLES.index(m) for m in ("TRIlong", "TRIlat", "TRImed")]
BIC_LONG = MUSCLES.index("BIClong")
SHOULDER = ("shoulder_flexion", "shoulder_abduction", "shoulder_rotation")


def ours(config, inputs, task, out_dir):
    variant = config["moco"]["variant"]
    weights = config["ocp"]["study_weights"][variant]
    ocp = build({k: str(v) for k, v in inputs.items()}, variant, config["ocp"], config["muscles"],
                config["recordings"]["lab_up_axis"], config["dynamics"]["gravity_m_s2"])
    sol = ocp.solve(weights)
    write_solve(ocp, sol, out_dir, task, {"variant": variant})
    return ocp, sol


def main(tolerances, elbow_reserves, shoulder, uniform, json_path):
    config = load_config(REPO_ROOT / "config" / "config.yaml")
    moco_cfg, task = config["moco"], config["moco"]["task"]
    inputs = task_inputs(config, config["study"], task, root=REPO_ROOT / "results")
    motion = inputs["kinematics"].parent / "q.mot"
    model = Model.from_json(inputs["model"])
    fmax = np.array([load_parameters()[m].peak_force for m in MUSCLES])
    base = MocoSettings.from_config(moco_cfg)
    rows = []
    with tempfile.TemporaryDirectory(prefix="moco_bench_") as tmp:
        tmp = Path(tmp)
        ocp, sol = ours(config, inputs, task, tmp / "ours")
        gravity = model_gravity(moco_cfg["gravity"], inputs["thorax"], config["recordings"]["lab_up_axis"],
                                config["dynamics"]["gravity_m_s2"])
        osim = write_osim(model, tmp / "model.osim", variant=config["muscles"]["variant"], gravity=gravity)
        window = (float(ocp.data.time[0]), float(ocp.data.time[-1]))
        r_elbow, r_other = base.reserve_overrides_nm.get(E, base.reserve_optimal_force_nm), base.reserve_optimal_force_nm
        runs = [(tol, er, r_other, r_other) for tol in tolerances for er in elbow_reserves]
        runs += [(base.convergence_tolerance, r_elbow, r_other, rs) for rs in shoulder]
        runs += [(base.convergence_tolerance, uniform, uniform, uniform)] if uniform else []
        mine = None
        print(f"# MocoInverse vs our {moco_cfg['variant']} on {config['study']} {task}, window {window[0]:.2f}-"
              f"{window[1]:.2f} s, {base.mesh_intervals} intervals, gravity {moco_cfg['gravity']}; one run each")
        header = (f"{'solver':>6} {'tol':>7} {'R_elbow':>7} {'R_should':>8} {'R_other':>7} {'status':>26} {'iter':>5} "
                  f"{'total_s':>7} {'solve_s':>7} {'solver_s':>8} {'res_share_%':>11} {'tri_peak_N':>10} "
                  f"{'max_rms_dF_%':>12} {'BIClong_peak_N':>14}")
        print(header)
        r = {"solver": "ours", "tol": config["ocp"]["ipopt"]["tol"], "R_elbow": "-", "R_shoulder": "-", "R_other": "-",
             "status": sol.status, "iter": sol.iterations, "total_s": ocp.build_s + sol.wall_s, "solve_s": sol.wall_s,
             "solver_s": sol.wall_s}
        for tol, r_elbow, r_other, r_shoulder in runs:
            overrides = {E: r_elbow, **{c: r_shoulder for c in SHOULDER}}
            settings = dataclasses.replace(base, convergence_tolerance=tol, constraint_tolerance=tol,
                                           reserve_optimal_force_nm=r_other, reserve_overrides_nm=overrides)
            result = run(build_request(osim, motion, model.coordinate_names, window, settings,
                                       moment_arm_coordinates=[E]))
            side = moco_side(result, [E])
            if mine is None:  # ours on Moco's times (the same for every run: the grid depends on N only)
                mine = ours_side(tmp / "ours", inputs["model"], config["muscles"], result.time, [E])
                tau = inverse_dynamics_at(inputs["torques"], result.time, [E])[E]
                peak = 1 + int(np.argmax(np.abs(tau[1:-1])))
                share = 100 * mine.residual[E][peak] / (mine.muscle_moment[E][peak] + mine.residual[E][peak])
                r.update({"res_share_%": share, "tri_peak_N": mine.forces[:, TRICEPS].max(), "max_rms_dF_%": 0.0,
                          "BIClong_peak_N": mine.forces[1:-1, BIC_LONG].max()})
                rows.append(r)
                print_row(r)
            inner = slice(1, -1)
            d = max(100 * rms(side.forces[inner, k] - mine.forces[inner, k]) / fmax[k] for k in range(len(MUSCLES)))
            res, mm = side.residual[E][peak], side.muscle_moment[E][peak]
            row = {"solver": "moco", "tol": tol, "R_elbow": r_elbow, "R_shoulder": r_shoulder, "R_other": r_other,
                   "status": result.record["status"], "iter": result.record["iterations"],
                   "total_s": result.record["process_s"], "solve_s": result.record["solve_s"],
                   "solver_s": result.record["solver_s"], "res_share_%": 100 * res / (res + mm),
                   "tri_peak_N": side.forces[:, TRICEPS].max(), "max_rms_dF_%": d,
                   "BIClong_peak_N": side.forces[inner, BIC_LONG].max()}
            rows.append(row)
            print_row(row)
    print("# total_s: ours build + solve; Moco the whole subprocess (interpreter, OpenSim import, model processing, "
          "solve, outputs). solve_s: ours IPOPT's solve; Moco MocoInverse.solve(). solver_s: Moco's own "
          "solver duration. res_share_%: elbow residual (our Q_H, Moco's reserve) over the required elbow torque at "
          "the peak of |inverse dynamics|. max_rms_dF_%: largest RMS(F - F_ours)/F_max over the muscles.")
    record.write(json_path, "moco_inverse", rows)
    return rows


def print_row(r):
    def f(v, spec):
        return f"{v:{spec}}" if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v)
    print(f"{r['solver']:>6} {f(r['tol'], '7.0e'):>7} {f(r['R_elbow'], '7g'):>7} {f(r['R_shoulder'], '8g'):>8} "
          f"{f(r['R_other'], '7g'):>7} "
          f"{r['status']:>26} {r['iter']:>5} {r['total_s']:7.2f} {r['solve_s']:7.2f} {r['solver_s']:8.2f} "
          f"{r['res_share_%']:11.3f} {r['tri_peak_N']:10.3g} {r['max_rms_dF_%']:12.3f} {r['BIClong_peak_N']:14.1f}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tolerances", type=float, nargs="+", default=[1e-3, 1e-6])
    ap.add_argument("--elbow-reserves", type=float, nargs="+", default=[1.0, 100.0])
    ap.add_argument("--shoulder-reserves", type=float, nargs="*", default=[10.0, 1e4],
                    help="runs with the glenohumeral reserves at these optimal forces (N·m)")
    ap.add_argument("--uniform-reserve", type=float, default=None,
                    help="also run with every reserve at this optimal force (N·m); 1 takes ~5 min")
    record.add_json_option(ap)
    args = ap.parse_args()
    with record.console(args.json):
        main(args.tolerances, args.elbow_reserves, args.shoulder_reserves, args.uniform_reserve, args.json)
