"""What removes the chattering of the muscle forces, and what it costs; and the end effect on rRMSE_Q.

Section `smoothing`: for every task and cost at the study's weights (Table 4.13, config `ocp.study_weights`), one
solve per setting of the transcription, on the pipeline's settings otherwise (config/config.yaml, with the
final state fixed unless said):
- `free end`: the transcription before the end fix (fix_final_state off), controls at every collocation point,
  no force-rate term: what the pipeline solved before;
- `collocation`: controls at every collocation point, no force-rate term: the unsmoothed optimum that the
  objective of every other setting is measured against;
- `interval`: the study's controls, constant over each interval (ocp.controls: interval), on the same grid;
- `interval N×3`: constant per interval on three times as many intervals (as many control samples as
  `collocation`; a different grid, so its objective is its own grid's quadrature of the same integrals);
- `rate p_dF`: controls at every collocation point with the force-rate term p_dF·∫ Σ (Ḟ/F_max)² dt over
  neighbouring control samples (ocp.force_rate_weight; one build serves every p_dF: it is an NLP parameter), on
  first or second differences (--rate-order, default ocp.force_rate_order).
Per solve: IPOPT status, iterations, solve time, the study's objective p_T T + p_Q Q + p_Mu Mu (without the
force-rate term) relative to `collocation`'s, RMSE_traj, rRMSE_Q, how many muscles are active (RMS force above 1 %
of F_max), the largest roughness among them (ocp.roughness: RMS of the second difference of the force over its
control samples over the force's RMS) and each muscle's roughness (a muscle below 1 % of F_max in brackets).

Section `end`: rRMSE_Q per task and cost before the end fix, after it, and after it and the default smoothing
(config `ocp`), with the muscles' and inverse dynamics' elbow torques at the last collocation point (t_f).

Point it at any study's kinematics: the default study's under results/ (run `make reproduce` first), or the
real-data study's with `--configfile config/public_data.yaml --results DIR`, DIR the results of a run of the
kinematics stage on it, e.g. in a clone: `git clone . /tmp/h3 && ln -s $PWD/.venv /tmp/h3/.venv && cd /tmp/h3 &&
.venv/bin/snakemake kinematics --cores 1 --configfile config/public_data.yaml --config data_root=<the data>`.

    .venv/bin/python benchmarks/force_smoothing.py [--sections smoothing end] [--tasks efe es zc ar]
        [--costs cr fo wen] [--rates 1e-6 1e-5 1e-4 1e-3] [--rate-order 1|2] [--configfile PATH] [--results DIR]
        [--json PATH]
"""
from __future__ import annotations

import os

os.environ["OMP_NUM_THREADS"] = "1"  # before numpy/casadi load their BLAS
os.environ["OPENBLAS_NUM_THREADS"] = "1"

import argparse  # noqa: E402
from dataclasses import replace  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import record  # noqa: E402
import yaml  # noqa: E402
from exomuscle.core.config import load_config  # noqa: E402
from exomuscle.core.layout import task_inputs  # noqa: E402
from exomuscle.core.resources import REPO_ROOT  # noqa: E402
from exomuscle.model.definition import Model  # noqa: E402
from exomuscle.muscles.definition import MUSCLES  # noqa: E402
from exomuscle.ocp.results import responses  # noqa: E402
from exomuscle.ocp.study_models import ACTIVE_RRMS_FM_PCT, prepare_ocp, solver_settings  # noqa: E402
from exomuscle.ocp.task_data import TaskData  # noqa: E402

STUDY_TERMS = ("T", "Q", "Mu")
ROWS: list[dict] = []


class Study:
    """A study's config and each task's identified motion, as the pipeline's OCP jobs read them."""

    def __init__(self, configfile: str | None, results: str):
        overrides = yaml.safe_load(Path(configfile).read_text()) if configfile else None
        self.config = load_config(REPO_ROOT / "config" / "config.yaml", overrides)
        self.results = Path(results)
        self._data = {}

    def data(self, task: str) -> tuple[Model, TaskData]:
        if task not in self._data:
            files = task_inputs(self.config, self.config["study"], task, root=self.results)
            model = Model.from_json(files["model"])
            data = TaskData.from_files(str(files["kinematics"]), str(files["torques"]), str(files["thorax"]),
                                       model.coordinate_names, self.config["recordings"]["lab_up_axis"],
                                       self.config["dynamics"]["gravity_m_s2"])
            self._data[task] = model, data
        return self._data[task]

    def ocp(self, task: str, cost: str, **changes):
        """The pipeline's OCP of (task, amm-cost) with some settings changed (OCPSettings fields)."""
        s = solver_settings(f"amm-{cost}", self.config["ocp"], self.config["muscles"])
        return prepare_ocp(*self.data(task), replace(s, **changes))

    def weights(self, cost: str) -> dict[str, float]:
        return dict(self.config["ocp"]["study_weights"][f"amm-{cost}"])


def study_objective(sol) -> float:
    """p_T T + p_Q Q + p_Mu Mu: the study's objective, whatever else the NLP minimised."""
    return float(sum(sol.weights[w] * sol.terms[t] for t, w in zip(STUDY_TERMS, ("p_T", "p_Q", "p_Mu"))))


def solve_row(ocp, weights: dict) -> dict:
    sol = ocp.solve(weights)
    r = responses(ocp, sol)
    active = [m for m in MUSCLES if r["rrms_fm_pct"][m] > ACTIVE_RRMS_FM_PCT]
    return {"status": sol.status, "success": sol.success, "iter": sol.iterations, "solve_s": sol.wall_s,
            "objective": study_objective(sol), "rmse_traj_mm": r["rmse_traj_mm"], "rrmse_q_pct": r["rrmse_q_pct"],
            "n_active": len(active), "max_roughness_active": r["force_roughness_max_active"],
            "roughness": r["force_roughness"], "rrms_fm_pct": r["rrms_fm_pct"], "active": active,
            "torque_roughness": r["muscle_elbow_torque_roughness"], "p_dF": sol.weights.get("p_dF", 0.0)}


def print_table(title: str, header: list[str], rows: list[list]) -> None:
    widths = [max(len(str(h)), *(len(str(r[i])) for r in rows)) for i, h in enumerate(header)]
    print(f"\n## {title}")
    print("  ".join(f"{h:>{w}}" for h, w in zip(header, widths)))
    for r in rows:
        print("  ".join(f"{v!s:>{w}}" for v, w in zip(r, widths)), flush=True)


def smoothing(study: Study, args) -> None:
    header = ["task", "cost", "setting", "status", "iter", "solve_s", "obj_rel_pct", "rmse_mm", "rrmse_q_pct",
              "active", "max_rough", *MUSCLES]
    N = study.config["ocp"]["n_intervals"]
    for task in args.tasks:
        lines = []
        for cost in args.costs:
            weights = study.weights(cost)
            results = {}
            plain = study.ocp(task, cost, controls="collocation", force_rate_weight=0.0,
                              force_rate_order=args.rate_order or study.config["ocp"]["force_rate_order"])
            results["collocation"] = solve_row(plain, weights)
            for p in args.rates:
                results[f"rate {p:.0e}"] = solve_row(plain, {**weights, "p_dF": p})
            free = study.ocp(task, cost, controls="collocation", force_rate_weight=0.0, fix_final_state=False)
            results["free end"] = solve_row(free, weights)
            results["interval"] = solve_row(study.ocp(task, cost, controls="interval", force_rate_weight=0.0),
                                            weights)
            results["interval N×3"] = solve_row(study.ocp(task, cost, controls="interval", n_intervals=3 * N,
                                                           force_rate_weight=0.0), weights)
            reference = results["collocation"]["objective"]
            order = ["free end", "collocation", "interval", "interval N×3", *[f"rate {p:.0e}" for p in args.rates]]
            for setting in order:
                r = results[setting]
                rel = 100 * (r["objective"] / reference - 1)
                rough = [f"{r['roughness'][m]:.2f}" if m in r["active"] else f"({r['roughness'][m]:.2f})"
                         for m in MUSCLES]
                peak = r["max_roughness_active"]
                lines.append([task, cost, setting, r["status"], r["iter"], f"{r['solve_s']:.2f}", f"{rel:+.2f}",
                              f"{r['rmse_traj_mm']:.3f}", f"{r['rrmse_q_pct']:.2f}", r["n_active"],
                              "-" if peak is None else f"{peak:.3f}", *rough])
                ROWS.append({"table": "smoothing", "task": task, "cost": cost, "setting": setting,
                             "objective_rel_pct": rel, **{k: v for k, v in r.items()}})
        print_table(f"force smoothing: {study.config['study']} study, task {task}, N={N}, study weights; objective "
                    f"p_T T + p_Q Q + p_Mu Mu relative to `collocation` (%); roughness per muscle, in brackets "
                    f"below {ACTIVE_RRMS_FM_PCT:g} % of F_max", header, lines)


def end_effect(study: Study, args) -> None:
    """rRMSE_Q before the end fix, after it, and after it and the configured smoothing."""
    header = ["task", "cost", "rrmse_free_end", "rrmse_fixed_end", "rrmse_fixed_end_smoothed", "tau_muscles_tf_free",
              "tau_muscles_tf_fixed", "tau_muscles_tf_smoothed", "tau_id_tf", "max_rough_free", "max_rough_smoothed"]
    ocp_cfg = study.config["ocp"]
    lines = []
    for task in args.tasks:
        for cost in args.costs:
            weights = study.weights(cost)
            cases = {"free": {"fix_final_state": False, "force_rate_weight": 0.0, "controls": "collocation"},
                     "fixed": {"force_rate_weight": 0.0, "controls": "collocation"},
                     "smoothed": {}}
            out = {}
            for name, changes in cases.items():
                ocp = study.ocp(task, cost, **changes)
                sol = ocp.solve(weights)
                r = responses(ocp, sol)
                arm = ocp.problem.context
                tau, _ = arm.muscle_elbow_torque(sol)
                out[name] = {"rrmse": r["rrmse_q_pct"], "tau_tf": float(tau[-1]), "status": sol.status,
                             "rough": r["force_roughness_max_active"],
                             "tau_id_tf": float(ocp.sample["tau"][-1, arm.elbow])}
            lines.append([task, cost, *(f"{out[c]['rrmse']:.2f}" for c in cases),
                          *(f"{out[c]['tau_tf']:.2f}" for c in cases), f"{out['fixed']['tau_id_tf']:.2f}",
                          f"{out['free']['rough']:.3f}", f"{out['smoothed']['rough']:.3f}"])
            ROWS.append({"table": "end", "task": task, "cost": cost, **{f"{c}_{k}": v for c in out
                                                                        for k, v in out[c].items()}})
    print_table(f"end effect: {study.config['study']} study, N={ocp_cfg['n_intervals']}, study weights; rRMSE_Q (%) "
                f"with the final state free, fixed, and fixed with the configured smoothing (controls "
                f"{ocp_cfg['controls']}, p_dF {ocp_cfg['force_rate_weight']:g}); elbow torques at t_f (N·m)",
                header, lines)


SECTIONS = {"smoothing": smoothing, "end": end_effect}

if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sections", nargs="+", default=list(SECTIONS), choices=list(SECTIONS))
    parser.add_argument("--tasks", nargs="+", default=["efe", "es", "zc", "ar"])
    parser.add_argument("--costs", nargs="+", default=["cr", "fo", "wen"], choices=["cr", "fo", "wen"])
    parser.add_argument("--rate-order", type=int, choices=[1, 2], default=None,
                        help="differences of the force-rate term (ocp.force_rate_order; default the config's)")
    parser.add_argument("--rates", nargs="+", type=float, default=[1e-6, 1e-5, 1e-4, 1e-3],
                        help="force-rate weights p_dF of the smoothing section")
    parser.add_argument("--configfile", help="a study's config merged over config/config.yaml (as Snakemake's)")
    parser.add_argument("--results", default=str(REPO_ROOT / "results"), help="the results folder to read")
    record.add_json_option(parser)
    args = parser.parse_args()
    with record.console(args.json):
        study = Study(args.configfile, args.results)
        for section in args.sections:
            SECTIONS[section](study, args)
    record.write(args.json, "force_smoothing", ROWS)
