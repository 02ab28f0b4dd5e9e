"""A real IPOPT solve stopped by max_iter is kept with its status, as rule ocp_solve_batch writes it: its files,
stats.json and its row of responses.csv, flagged success false (the RSM fit then leaves it out and names it,
tests/rsm/test_rsm_stage.py::test_a_failed_solve_is_kept_flagged_and_left_out_of_the_fit)."""
from __future__ import annotations

import json

import pandas as pd
from conftest import MUSCLES_CFG, SOLVER
from exomuscle.ocp.stage import gather, solve_batch, study_design

STUDY_CR = {"p_T": 7.3e3, "p_Q": 1.5e-5, "p_Mu": 8.9e-9}  # Table 4.13


def test_a_solve_hitting_max_iter_is_kept_and_flagged(task_files, tmp_path):
    design = tmp_path / "design.csv"
    study_design(STUDY_CR, str(design))
    solver = dict(SOLVER, ipopt={"tol": 1e-6, "max_iter": 3})
    batch = tmp_path / "batch_0"
    solve_batch(str(design), 0, 1, task_files, "amm-cr", solver, MUSCLES_CFG, "y", 9.81, "efe", str(batch))
    stats = json.loads((batch / "point_0" / "stats.json").read_text())
    assert stats["status"] == "Maximum_Iterations_Exceeded" and stats["success"] is False and stats["iter"] == 3
    assert (batch / "point_0" / "states.csv").stat().st_size > 0  # the last iterate is kept, not dropped
    table = gather([str(batch)], str(tmp_path / "responses.csv"))
    row = pd.read_csv(tmp_path / "responses.csv").iloc[0]
    assert len(table) == 1 and row["status"] == "Maximum_Iterations_Exceeded" and not row["success"]
    assert row["iter"] == 3 and row["p_T"] == STUDY_CR["p_T"]
