"""What makes the muscles co-contract at a calibration's weights: the residual shoulder torque's price.

Only BIClong and TRIlong cross the shoulder; the model has no shoulder muscles, so its shoulder torques are the
residual actuators Q_H, priced by p_Q against the muscles' p_Mu. Where p_Q/p_Mu is large the solver buys shoulder
flexion torque with BIClong and cancels BIClong's elbow moment with the triceps. This script solves each task
with each cost (the functional-task stage's solve, exomuscle.tasks.stage.solve_task) at:
- `study`: the study's weights (Table 4.13, config ocp.study_weights);
- `calibration`: the calibration's optimum (results/rsm/<study>/optimal_weights.csv), the stage's default;
- `calibration p_dF 0`: the same without the force-rate term (is the smoothing the cause? it is not);
- `calibration p_Q/10`, `calibration p_Q/100`: a cheaper torque term;
- `study optimal_force`, `calibration optimal_force`: the same weights with the generalised forces priced by their
  role (ocp.generalised_forces pricing optimal_force: a weak elbow reserve, residuals elsewhere, at the config's
  optimal torques) instead of Eq. 4.5.
Per solve: status, iterations, RMSE_traj, rRMSE_Q, the sharing responses (muscles.sharing: the antagonists' share
of the elbow moment, the muscles' share of the residual coordinates' torque, the reserve's peak share, the peak
activation), the share of the shoulder's flexion torque (inverse dynamics, RMS) the muscles carry (tasks.metrics),
and BIClong's and TRIlat's RMS force.

    .venv/bin/python benchmarks/cocontraction_weights.py [--tasks efe es zc ar] [--costs cr fo wen]
        [--configfile PATH] [--results DIR] [--json PATH]

Run `make reproduce` (or the calibration and kinematics stages) first; with the real-data config point --results
at its run.
"""
from __future__ import annotations

import os

os.environ["OMP_NUM_THREADS"] = "1"  # before numpy/casadi load their BLAS
os.environ["OPENBLAS_NUM_THREADS"] = "1"

import argparse  # noqa: E402
import logging  # noqa: E402
import tempfile  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import record  # noqa: E402
import yaml  # noqa: E402
from exomuscle.core.config import load_config  # noqa: E402
from exomuscle.core.layout import task_inputs  # noqa: E402
from exomuscle.core.resources import REPO_ROOT  # noqa: E402
from exomuscle.muscles import sharing  # noqa: E402
from exomuscle.tasks.stage import solve_task  # noqa: E402

ROWS: list[dict] = []


def calibrated_weights(results: Path, study: str, cost: str) -> dict[str, float]:
    table = pd.read_csv(results / "rsm" / study / "optimal_weights.csv")
    row = table[(table["model"] == "amm") & (table["cost"] == cost)]
    if row.empty:
        raise SystemExit(f"{results / 'rsm' / study / 'optimal_weights.csv'} has no amm {cost} row: run the "
                         "calibration first")
    return {k: float(row[k].iloc[0]) for k in ("p_T", "p_Q", "p_Mu")}


STUDY_PRICING = {"pricing": "study"}
ROLE_PRICING = {"pricing": "optimal_force"}


def cases(config: dict, results: Path, cost: str) -> dict[str, tuple[dict[str, float], dict]]:
    """name -> (weights, the generalised forces' pricing over the config's ocp.generalised_forces)."""
    study = {k: float(v) for k, v in config["ocp"]["study_weights"][f"amm-{cost}"].items()}
    cal = calibrated_weights(results, config["study"], cost)
    return {"study": (study, STUDY_PRICING), "calibration": (cal, STUDY_PRICING),
            "calibration p_dF 0": ({**cal, "p_dF": 0.0}, STUDY_PRICING),
            "calibration p_Q/10": ({**cal, "p_Q": cal["p_Q"] / 10}, STUDY_PRICING),
            "calibration p_Q/100": ({**cal, "p_Q": cal["p_Q"] / 100}, STUDY_PRICING),
            "study optimal_force": (study, ROLE_PRICING), "calibration optimal_force": (cal, ROLE_PRICING)}


def rms(x) -> float:
    return float(np.sqrt(np.mean(np.asarray(x, float) ** 2)))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", nargs="+", default=["efe", "es", "zc", "ar"])
    parser.add_argument("--costs", nargs="+", default=["cr", "fo", "wen"])
    parser.add_argument("--configfile")
    parser.add_argument("--results", default=str(REPO_ROOT / "results"))
    record.add_json_option(parser)
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    overrides = yaml.safe_load(Path(args.configfile).read_text()) if args.configfile else None
    config = load_config(REPO_ROOT / "config" / "config.yaml", overrides)
    results = Path(args.results)
    solver = {k: v for k, v in config["ocp"].items() if k not in ("study_weights", "points_per_job")}
    with record.console(args.json), tempfile.TemporaryDirectory() as tmp:
        print(f"{'task':4s} {'cost':4s} {'weights':20s} {'status':22s} {'iter':>5s} {'RMSE mm':>8s} "
              f"{'rRMSE_Q %':>9s} {'antag %':>8s} {'resid %':>8s} {'reserve %':>9s} {'peak act':>8s} "
              f"{'shoulder %':>10s} {'BIClong N':>9s} {'TRIlat N':>9s}")
        for task in args.tasks:
            inputs = {k: str(v) for k, v in task_inputs(config, config["study"], task, root=results).items()}
            for cost in args.costs:
                for name, (weights, pricing) in cases(config, results, cost).items():
                    out = Path(tmp) / f"{task}_{cost}_{len(ROWS)}"
                    priced = {**solver, "generalised_forces": {**solver["generalised_forces"], **pricing}}
                    rec = solve_task(inputs, task, f"amm-{cost}", priced, config["muscles"],
                                     config["recordings"]["lab_up_axis"], config["dynamics"]["gravity_m_s2"],
                                     weights, name, str(out))
                    forces = pd.read_csv(out / "controls.csv")
                    co = rec["cocontraction"]
                    row = {"task": task, "cost": cost, "weights": name, **weights, **pricing,
                           "status": rec["status"], "iter": rec["iter"], "rmse_traj_mm": rec["rmse_traj_mm"],
                           "rrmse_q_pct": rec["rrmse_q_pct"], **{r: rec[r] for r in sharing.RESPONSES},
                           "shoulder_flexion_by_muscles_pct": co["shoulder_flexion_by_muscles_pct"],
                           "biclong_rms_n": rms(forces["BIClong"]), "trilat_rms_n": rms(forces["TRIlat"])}
                    ROWS.append(row)
                    print(f"{task:4s} {cost:4s} {name:20s} {rec['status'][:22]:22s} {rec['iter']:5d} "
                          f"{row['rmse_traj_mm']:8.3f} {row['rrmse_q_pct']:9.2f} {row['antagonist_share_pct']:8.2f} "
                          f"{row['residual_muscle_share_pct']:8.1f} {row['reserve_peak_share_pct']:9.2f} "
                          f"{row['peak_activation']:8.2f} {row['shoulder_flexion_by_muscles_pct']:10.1f} {row['biclong_rms_n']:9.1f} "
                          f"{row['trilat_rms_n']:9.1f}", flush=True)
    record.write(args.json, "cocontraction_weights", ROWS)


if __name__ == "__main__":
    main()
