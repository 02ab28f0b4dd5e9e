"""results/weights/<study>/comparison.csv: for each method of choosing (p_T, p_Q), the question the study asked.

One row per method: the optimum weights, the responses solved at them, the number of solves and their wall
time, each response's RSD between the method's own prediction and the solve (Eq. 4.15), and whether that
prediction is confirmed (every RSD below 10 %, the study's criterion). A response-surface method predicts from
its fit; the NSGA-II search predicts nothing (its optimum is a point it solved), so its RSD compares the search's
record with the same point solved again from a fresh build: 0 unless a solve depends on the order of the search.
The study's own rows come from its Tables 4.4 and 4.5 and its reported run times (about one day for the
response-surface calibration, 8.8 days for the genetic algorithm); what it did not print is left empty.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from exomuscle.core.io import write_table_csv
from exomuscle.core.resources import resource
from exomuscle.core.vocabulary import ARM_ONLY
from exomuscle.ga import figures
from exomuscle.rsm.contracts import SIMILAR_RSD_PCT, Final
from exomuscle.rsm.surface import rsd

RESPONSES = ("rmse_traj_mm", "iter", "rrmse_q_pct")
RSD = {"rmse_traj_mm": "rsd_rmse_traj_pct", "iter": "rsd_iter_pct", "rrmse_q_pct": "rsd_rrmse_q_pct"}  # as in
# optimal_weights.csv
COLUMNS = ["method", "p_T", "p_Q", "p_Mu", *RESPONSES, "n_solves", "wall_s", *RSD.values(), "verified", "note"]
DAY_S = 86400.0
STUDY_WALL_S = {"thesis_rsm": 1.0 * DAY_S, "thesis_ga": 8.8 * DAY_S}  # "about one day"; 8.8 days (4.2.1.2)


def rsm_row(method: str, final_json: str | Path, verification_csv: str | Path) -> dict:
    """A calibration's optimum and its verification solve (final.json, verification.csv)."""
    final = Final.read(final_json)
    row = {"method": method, "n_solves": final.n_solves, "wall_s": final.solve_wall_s}
    if final.optimum is None:
        return {**row, "verified": False, "note": f"no optimum: {final.reason}"}
    weights = {**final.optimum.ocp_weights}  # the weights solved (not the ratio factors)
    if final.variant == ARM_ONLY:
        weights["p_Mu"] = np.nan  # the arm-only model has no muscle weight (a design carries it as 0)
    verification = pd.read_csv(verification_csv)
    solved = dict(zip(verification["response"], verification["solved"]))
    if final.verification is not None and final.verification.responses:  # also those the fit did not predict
        solved = {**final.verification.responses, **solved}
    spread = dict(zip(verification["response"], verification["rsd_pct"]))
    ok = final.verification is not None and final.verification.success and len(verification) > 0
    verified = bool(ok and final.verified)
    return {**row, **{w: weights.get(w) for w in ("p_T", "p_Q", "p_Mu")}, **{r: solved.get(r) for r in RESPONSES},
            **{RSD[r]: spread.get(r) for r in RESPONSES}, "verified": verified,
            "note": "" if ok else "the verification solve failed"}


def ga_row(method: str, summary_json: str | Path, optimum_json: str | Path) -> dict:
    summary = json.loads(Path(summary_json).read_text())
    optimum = json.loads(Path(optimum_json).read_text())
    check = optimum["verification"]
    spread = {r: abs(rsd(optimum["responses"][r], check[r])) for r in ("rmse_traj_mm", "iter")}
    return {"method": method, "p_T": optimum["weights"]["p_T"], "p_Q": optimum["weights"]["p_Q"], "p_Mu": np.nan,
            **{r: check.get(r) for r in ("rmse_traj_mm", "iter")}, "rrmse_q_pct": np.nan,
            "n_solves": summary["n_solves"], "wall_s": summary["wall_s"],
            **{RSD[r]: v for r, v in spread.items()}, "rsd_rrmse_q_pct": np.nan,
            "verified": bool(check["success"] and all(v < SIMILAR_RSD_PCT for v in spread.values())),
            "note": f"front point of highest desirability of {optimum['front_unique_points']}; "
                    f"stopped: {summary['stop_reason']}, {summary['generations']} generations"}


def study_rows() -> list[dict]:
    """The study's printed results: Table 4.4 (its RSM optimum, the arm-only model) and Table 4.5 (its GA front's
    point of fewest iterations, which it retained)."""
    calibration = pd.read_csv(resource("ocp", "thesis_calibration.csv")).set_index("variant").loc["aom"]
    verification = pd.read_csv(resource("thesis", "thesis_table_4_4_4_12.csv"), comment="#")
    v = verification[verification["model"] == "aom"].set_index("response")
    front = pd.read_csv(resource("thesis", "thesis_table_4_5.csv"), comment="#")
    best = front.loc[front["iter"].idxmin()]
    return [{"method": "thesis_rsm", "p_T": calibration["p_T"], "p_Q": calibration["p_Q"], "p_Mu": np.nan,
             "rmse_traj_mm": v.loc["rmse_traj_mm", "ocp"], "iter": v.loc["iter", "ocp"], "rrmse_q_pct": np.nan,
             "n_solves": np.nan, "wall_s": STUDY_WALL_S["thesis_rsm"],
             "rsd_rmse_traj_pct": v.loc["rmse_traj_mm", "rsd_pct"], "rsd_iter_pct": v.loc["iter", "rsd_pct"],
             "rsd_rrmse_q_pct": np.nan, "verified": bool((v["rsd_pct"].abs() < SIMILAR_RSD_PCT).all()),
             "note": "Table 4.4; run time 'about one day'"},
            {"method": "thesis_ga", "p_T": best["p_T"], "p_Q": best["p_Q"], "p_Mu": np.nan,
             "rmse_traj_mm": best["rmse_traj_mm"], "iter": best["iter"], "rrmse_q_pct": np.nan, "n_solves": np.nan,
             "wall_s": STUDY_WALL_S["thesis_ga"], "verified": np.nan,
             "note": f"Table 4.5, the front point of fewest iterations of {len(front)}; run time 8.8 days"}]


def compare(rsm_methods: dict[str, tuple[str, str]], ga: tuple[str, str] | None, out_csv: str) -> pd.DataFrame:
    """rsm_methods: method -> (final.json, verification.csv) of the arm-only calibration; ga: (summary.json,
    optimum.json) of the NSGA-II search."""
    rows = [rsm_row(m, *paths) for m, paths in rsm_methods.items()]
    if ga:
        rows.append(ga_row("nsga2", *ga))
    table = pd.DataFrame(rows + study_rows(), columns=COLUMNS)
    write_table_csv(out_csv, table)
    return table


def compare_and_plot(rsm_methods: dict[str, tuple[str, str]], ga: dict[str, str] | None, out_csv: str,
                     out_plane: str, out_convergence: str, dpi: int = 120) -> pd.DataFrame:
    """The comparison table; the objective plane of the search with every method's optimum (solved) and the
    study's front; the search's convergence. Without a search (ga.enabled false) the figures say so."""
    table = compare(rsm_methods, (ga["summary"], ga["optimum"]) if ga else None, out_csv)
    markers = {"rsm_study": "s", "rsm_ratio": "D", "nsga2": "*", "thesis_rsm": "^", "thesis_ga": "v"}
    others = {f"{r.method} (solved at its optimum)" if not r.method.startswith("thesis") else
              f"{r.method} (the study's own data)": {"rmse_traj_mm": r.rmse_traj_mm, "iter": r.iter,
                                                    "marker": markers.get(r.method, "o")}
              for r in table.itertuples() if pd.notna(r.rmse_traj_mm) and pd.notna(r.iter)}
    if ga:
        figures.objective_plane(pd.read_csv(ga["evaluations"]), pd.read_csv(ga["pareto"]), others, out_plane, dpi)
        figures.convergence(pd.read_csv(ga["convergence"]), out_convergence, dpi)
    else:
        for out in (out_plane, out_convergence):
            figures.placeholder("the NSGA-II search is disabled (ga.enabled: false)", out, dpi)
    return table
