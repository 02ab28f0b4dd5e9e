"""How the EMG solves' weighting rule (config emg.tracking) and the force-rate term change the loaded box lift.

For every cost and hand load of a finished real-data EMG stage (results/tasks/<study>/emg/), the pipeline's OCP is
solved under five settings: `calibrated` (the calibrated weights as they are), `torque_scaled` (each weight times
the load's torque scale to the power 2 minus its term's degree, the default), `ts, p_T only` (p_T alone scaled,
the rule before), `ts, 1st diff` (the force-rate term on first differences, ocp.force_rate_order 1) and
`ts, no dF` (without the force-rate term). The
calibrated weights are read from the bare arm's solve (load 0, where both rules agree). Per solve: status,
iterations, RMSE_traj, rRMSE_Q, the antagonist share of the elbow moment, the peak activation, the largest
roughness of an active muscle, and Pearson r of each group's summed force against its EMG envelope.

    .venv/bin/python benchmarks/emg_tracking.py [--results results] [--costs cr fo wen] [--loads 0 1.5 3 6]
        [--json PATH]

It needs the EMG stage's outputs: `make reproduce CONFIG=config/public_data.yaml` (or `snakemake emg
--configfile config/public_data.yaml`) first.
"""
from __future__ import annotations

import os

os.environ["OMP_NUM_THREADS"] = "1"  # before numpy/casadi load their BLAS
os.environ["OPENBLAS_NUM_THREADS"] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import pandas as pd  # noqa: E402
import record  # noqa: E402
import yaml  # noqa: E402
from exomuscle.core.config import load_config  # noqa: E402
from exomuscle.core.resources import REPO_ROOT  # noqa: E402
from exomuscle.emg.comparison import ComparisonSettings, group_rows  # noqa: E402
from exomuscle.emg.stage import load_label  # noqa: E402
from exomuscle.emg.tracking import torque_scale, tracked_weights  # noqa: E402
from exomuscle.muscles.definition import MUSCLES, load_parameters  # noqa: E402
from exomuscle.ocp.results import acting_controls, control_table, responses, state_table  # noqa: E402
from exomuscle.ocp.study_models import build, solver_settings  # noqa: E402

# (label, emg.tracking, ocp.force_rate_order or None for the config's, without the force-rate term, p_Mu as
# calibrated: the rule before it kept every term's balance, p_T alone scaled)
SETTINGS = (("calibrated", "calibrated", None, False, False), ("torque_scaled", "torque_scaled", None, False, False),
            ("ts, p_T only", "torque_scaled", None, False, True), ("ts, 1st diff", "torque_scaled", 1, False, False),
            ("ts, no dF", "torque_scaled", None, True, False))
COLUMNS = [("cost", 4), ("load kg", 7), ("setting", 20), ("iter", 4), ("RMSE mm", 7), ("rRMSE_Q %", 9),
           ("antag %", 7), ("peak act", 8), ("rough", 5), ("r biceps", 8), ("r triceps", 9), ("status", 16)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", default=str(REPO_ROOT / "results"))
    parser.add_argument("--costs", nargs="+", default=["cr", "fo", "wen"], choices=["cr", "fo", "wen"])
    parser.add_argument("--loads", nargs="+", type=float, default=[0.0, 1.5, 3.0, 6.0])
    record.add_json_option(parser)
    args = parser.parse_args()
    config = load_config(REPO_ROOT / "config" / "config.yaml",
                         yaml.safe_load((REPO_ROOT / "config" / "public_data.yaml").read_text()))
    emg_dir = Path(args.results) / "tasks" / config["study"] / "emg"
    if not (emg_dir / "envelopes.csv").exists():
        sys.exit(f"{emg_dir}: no EMG stage there; run `make reproduce CONFIG=config/public_data.yaml` first")
    solver = {k: v for k, v in config["ocp"].items() if k not in ("study_weights", "points_per_job")}
    muscles = {k: config["muscles"][k] for k in ("variant", "conditional_switch_deg")}
    emg = pd.read_csv(emg_dir / "envelopes.csv")
    cmp = ComparisonSettings.from_config(config["emg"])
    fmax = {m: p.peak_force for m, p in load_parameters().items()}
    rows = []
    with record.console(args.json):
        print(" ".join(f"{name:>{w}}" for name, w in COLUMNS), flush=True)
        for cost in args.costs:
            calibrated = json.loads((emg_dir / "load_0" / f"amm-{cost}" / "stats.json").read_text())["weights"]
            for load in args.loads:
                folder = emg_dir / f"load_{load_label(load)}"
                inputs = {"kinematics": str(folder / "kinematics.csv"), "torques": str(folder / "torques.csv"),
                          "thorax": str(emg_dir / "kinematics" / "thorax_pose.csv"),
                          "model": str(folder / "model.json")}
                orders = {o or solver["force_rate_order"] for _, _, o, _, _ in SETTINGS}
                ocps = {o: build(inputs, f"amm-{cost}", {**solver, "force_rate_order": o}, muscles,
                                 config["recordings"]["lab_up_axis"], config["dynamics"]["gravity_m_s2"])
                        for o in sorted(orders)}
                scale = torque_scale(inputs["torques"], str(emg_dir / "load_0" / "torques.csv"))
                p_dF = solver_settings(f"amm-{cost}", solver, muscles).force_rate_per_p_mu * calibrated["p_Mu"]
                for label, rule, order, no_rate, calibrated_p_mu in SETTINGS:
                    weights, _ = tracked_weights(calibrated, rule, scale, cost, 0.0 if no_rate else p_dF)
                    if calibrated_p_mu:
                        weights["p_Mu"] = calibrated["p_Mu"]
                    ocp = ocps[order or solver["force_rate_order"]]
                    sol = ocp.solve(weights)
                    stats = responses(ocp, sol)
                    forces = acting_controls(state_table(ocp, sol), control_table(ocp, sol), list(MUSCLES))
                    r = {g["muscle_group"]: g["correlation"] for g in group_rows(emg, forces, fmax, cmp)}
                    row = {"cost": cost, "hand_load_kg": load, "setting": label, "torque_scale": scale,
                           "iter": sol.iterations,
                           "rmse_traj_mm": stats["rmse_traj_mm"], "rrmse_q_pct": stats["rrmse_q_pct"],
                           "antagonist_share_pct": stats["antagonist_share_pct"],
                           "peak_activation": stats["peak_activation"],
                           "force_roughness_max_active": stats["force_roughness_max_active"],
                           "r_biceps": r["biceps"], "r_triceps": r["triceps"], "status": sol.status}
                    rows.append(row)
                    values = [cost, f"{load:g}", label, row["iter"], f"{row['rmse_traj_mm']:.3f}",
                              f"{row['rrmse_q_pct']:.1f}", f"{row['antagonist_share_pct']:.2f}",
                              f"{row['peak_activation']:.2f}", f"{row['force_roughness_max_active'] or 0:.2f}",
                              f"{row['r_biceps']:.2f}", f"{row['r_triceps']:.2f}", row["status"]]
                    print(" ".join(f"{v!s:>{w}}" for v, (_, w) in zip(values, COLUMNS)), flush=True)
    record.write(args.json, "emg_tracking", rows)


if __name__ == "__main__":
    main()
