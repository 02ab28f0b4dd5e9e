"""The NSGA-II stage and the weight-selection comparison end to end on a tiny config, and their partial reruns.

A copy of the workflow runs `snakemake weights` on a tiny study (E.FE only, a coarse grid, a population of 6
for 3 generations): the search, its optimum solved again, Table 4.5 beside its front, and the comparison of the
study's calibration, the ratio calibration and the search.
"""
import json
from pathlib import Path

import pandas as pd
import pytest
import yaml
from workflow_copy import planned, run_tiny, snakemake

pytestmark = pytest.mark.slow
TINY = {"study": "tinyga", "tasks": ["efe"], "ocp": {"n_intervals": 8, "points_per_job": 8},
        "rsm": {"n_center": 3, "max_iterations": 2, "step2": {"costs": ["cr"], "compare_box_behnken": False}},
        "ga": {"runner": {"threads": 2}, "search": {"pop_size": 6, "max_generations": 3}}}


def _planned(workdir: Path, override: dict) -> dict[str, int]:
    return planned(workdir, "weights", override)


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> Path:
    return run_tiny(tmp_path_factory.mktemp("workflow_ga"), TINY, "weights")


def test_the_search_and_its_files(run):
    ga = run / "results" / "ga" / "tinyga"
    evaluations = pd.read_csv(ga / "evaluations.csv")
    assert len(evaluations) == 6 * 4 and sorted(evaluations["generation"].unique()) == [0, 1, 2, 3]
    for column in ("p_T", "p_Q", "rmse_traj_mm", "iter", "status", "wall_s", "cache_hit", "f_iter"):
        assert column in evaluations
    assert evaluations["p_T"].between(1.0, 1e9).all() and evaluations["p_Q"].between(1e-6, 1.0).all()
    summary = json.loads((ga / "summary.json").read_text())
    assert summary["generations"] == 3 and summary["stop_reason"] == "generations" and summary["seed"] == 1
    assert summary["n_solves"] + summary["n_cache_hits"] == len(evaluations) and summary["space"] == "log10"
    pareto = pd.read_csv(ga / "pareto.csv")
    assert len(pareto) >= 1 and pareto["success"].all()
    optimum = json.loads((ga / "optimum.json").read_text())
    assert optimum["verification"]["identical"]  # solved again from a fresh build: the same responses
    assert (optimum["weights"]["p_T"], optimum["weights"]["p_Q"]) in set(zip(pareto["p_T"], pareto["p_Q"]))
    beside = pd.read_csv(ga / "pareto_vs_thesis.csv")
    assert set(beside["source"]) == {"ours", "thesis_table_4_5"}
    assert (run / "logs" / "tinyga" / "ga" / "search.log").read_text().count("generation ") >= 4


def test_the_comparison_of_the_methods(run):
    table = pd.read_csv(run / "results" / "weights" / "tinyga" / "comparison.csv")
    assert list(table["method"]) == ["rsm_study", "rsm_ratio", "nsga2", "thesis_rsm", "thesis_ga"]
    assert list(table.columns[:9]) == ["method", "p_T", "p_Q", "p_Mu", "rmse_traj_mm", "iter", "rrmse_q_pct",
                                       "n_solves", "wall_s"]
    ours = table.set_index("method")
    assert ours.loc["nsga2", "n_solves"] <= 24 and ours.loc["nsga2", "rsd_iter_pct"] == 0.0
    # the ratio calibration's row holds the weights it solved (p_T fixed), not its log-ratio factors
    assert ours.loc["rsm_ratio", "p_T"] == 1e3 and 0 < ours.loc["rsm_ratio", "p_Q"] < 1
    assert ours[["p_Mu"]].isna().all().all()  # the arm-only model has no muscle weight
    for figure in ("objective_plane.png", "ga_convergence.png"):
        assert (run / "results" / "figures" / "tinyga" / "weights" / figure).stat().st_size > 10_000


def test_nothing_to_do_after_the_run(run):
    assert _planned(run, {}) == {}


def test_a_search_setting_reruns_the_search_and_the_comparison_only(run):
    jobs = _planned(run, {"ga": {"search": {"seed": 2}}})
    assert set(jobs) - {"weights"} == {"ga_search", "weights_comparison"}


def test_a_longer_search_reuses_every_solve_of_the_shorter_one(run):
    """Same seed, one more generation: the first four generations are the same points, answered by the store."""
    (run / "longer.yaml").write_text(yaml.safe_dump({"ga": {"search": {"max_generations": 4}}}))
    snakemake(run, "weights", "--configfile", "tiny.yaml", "longer.yaml")
    evaluations = pd.read_csv(run / "results" / "ga" / "tinyga" / "evaluations.csv")
    assert len(evaluations) == 6 * 5
    assert evaluations.loc[evaluations["generation"] <= 3, "cache_hit"].all()
