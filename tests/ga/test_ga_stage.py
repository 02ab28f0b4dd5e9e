"""The GA stage's own decisions: which front point is the optimum, the study's Table 4.5 beside ours, and the
weight-selection comparison rows built from a search's files."""
import json

import numpy as np
import pandas as pd
import pytest

from exomuscle.ga.stage import beside_thesis, choose_optimum
from exomuscle.rsm.contracts import Final, Optimum, Verification
from exomuscle.weights.stage import COLUMNS, ga_row, rsm_row, study_rows

DESIRABILITY = {"responses": {r: {"low": None, "high": None, "shape": 1.0, "weight": 1.0}
                              for r in ("rmse_traj_mm", "iter", "rrmse_q_pct")}}


def records(rows):
    return pd.DataFrame([{"p_T": pt, "p_Q": pq, "rmse_traj_mm": r, "iter": i, "status": s, "success": s == "ok"}
                         for pt, pq, r, i, s in rows])


def test_the_optimum_is_the_front_point_of_highest_desirability():
    # evaluations span rmse 0..10 and iter 0..100; front: (1, 50), (4, 10), (9, 2)
    evaluations = records([(1, 1, 0.0, 100, "ok"), (2, 2, 10.0, 0, "ok"), (3, 3, 1.0, 50, "ok"),
                           (4, 4, 4.0, 10, "ok"), (5, 5, 9.0, 2, "ok"), (6, 6, 0.5, 3, "failed")])
    front = evaluations.iloc[2:5]
    # d = (1 - rmse/10)(1 - iter/100): 0.45, 0.54, 0.098 -> D = sqrt: the middle point
    best = choose_optimum(front, evaluations, ["p_T", "p_Q"], DESIRABILITY)
    assert best["weights"] == {"p_T": 4.0, "p_Q": 4.0}
    assert best["desirability"] == pytest.approx(np.sqrt(0.6 * 0.9))
    # a failed solve never is the optimum, and its responses do not set the ranges
    with pytest.raises(ValueError, match="no converged solve"):
        choose_optimum(evaluations.iloc[5:], evaluations, ["p_T", "p_Q"], DESIRABILITY)


def test_table_4_5_beside_our_front(tmp_path):
    front = records([(1e4, 1e-5, 0.1, 5, "ok"), (1e4, 1e-5, 0.1, 5, "ok"), (1e6, 1e-4, 0.05, 7, "ok")])
    table = beside_thesis(front, ["p_T", "p_Q"], tmp_path / "t.csv")
    assert list(table["source"]) == ["ours", "ours"] + ["thesis_table_4_5"] * 3  # duplicates counted once
    study = table[table["source"] == "thesis_table_4_5"]
    assert study["p_T"].tolist() == [6.3e7] * 3 and study["iter"].tolist() == [137, 125, 138]


def test_comparison_rows_from_a_search_and_the_study(tmp_path):
    (tmp_path / "summary.json").write_text(json.dumps({"n_solves": 40, "wall_s": 12.5, "stop_reason": "stall",
                                                       "generations": 7}))
    optimum = {"weights": {"p_T": 1e5, "p_Q": 2e-6}, "responses": {"rmse_traj_mm": 0.5, "iter": 6.0},
               "front_unique_points": 3,
               "verification": {"success": True, "status": "Solve_Succeeded", "rmse_traj_mm": 0.5, "iter": 6}}
    (tmp_path / "optimum.json").write_text(json.dumps(optimum))
    row = ga_row("nsga2", tmp_path / "summary.json", tmp_path / "optimum.json")
    assert set(row) <= set(COLUMNS)
    assert row["verified"] and row["rsd_iter_pct"] == 0.0 and row["n_solves"] == 40
    optimum["verification"]["iter"] = 8  # the point solved again took other iterations: an order effect
    (tmp_path / "optimum.json").write_text(json.dumps(optimum))
    row = ga_row("nsga2", tmp_path / "summary.json", tmp_path / "optimum.json")
    assert row["rsd_iter_pct"] == pytest.approx(100 * np.std([6, 8], ddof=1) / 7) and not row["verified"]
    thesis = {r["method"]: r for r in study_rows()}
    assert thesis["thesis_rsm"]["iter"] == 100 and thesis["thesis_rsm"]["rsd_iter_pct"] == 7.4
    assert thesis["thesis_ga"]["p_Q"] == 1.9e-4 and thesis["thesis_ga"]["wall_s"] == pytest.approx(8.8 * 86400)


def test_a_calibration_row_has_every_response_its_verification_solve_gave(tmp_path):
    """The arm-only ratio search's iterations are 4 at every run: not fitted, so not in verification.csv, but the
    solve at the optimum still gave them."""
    optimum = Optimum(coded={"x_rQ": 0.0}, actual={"r_Q": -7.0}, desirability=1.0, predicted={"rmse_traj_mm": 0.0891},
                      at_bound={"x_rQ": None}, space_min_desirability=0.5,
                      weights={"p_T": 1e3, "p_Q": 1e-4, "p_Mu": 0.0})
    Final(variant="aom", iterations=4, converged=True, reason="holds", final_space={"r_Q": (-7.5, -6.5)},
          optimum=optimum, lowest_pQ_Q=1e-3, n_solves=8, solve_wall_s=9.5,
          verification=Verification("Solve_Succeeded", True, 1.2, {"rmse_traj_mm": 0.0893, "iter": 4.0}),
          rsd_pct={"rmse_traj_mm": 0.15}, parametrisation="ratio").write(tmp_path / "final.json")
    pd.DataFrame([{"response": "rmse_traj_mm", "predicted": 0.0891, "solved": 0.0893, "rsd_pct": 0.15,
                   "similar": True}]).to_csv(tmp_path / "verification.csv", index=False)
    row = rsm_row("rsm_ratio", tmp_path / "final.json", tmp_path / "verification.csv")
    assert (row["rmse_traj_mm"], row["iter"], row["n_solves"]) == (0.0893, 4.0, 8)
    assert row["verified"] and row["rsd_iter_pct"] is None and np.isnan(row["p_Mu"])
