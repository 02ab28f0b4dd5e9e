"""The functional-task stage end to end on a tiny config: two tasks, the torque reference and two costs at the
study's weights, its tables and figures, and its partial reruns.
"""
from pathlib import Path

import pandas as pd
import pytest
from exomuscle.core.checksums import checksums, differences
from exomuscle.muscles.definition import MUSCLES
from workflow_copy import planned, run_tiny

pytestmark = pytest.mark.slow
TINY = {"study": "tinytasks", "tasks": ["efe", "es"], "ocp": {"n_intervals": 8},
        "forces": {"weights": "study", "variants": ["aom", "amm-cr", "amm-fo"]}}


def _planned(workdir: Path, override: dict) -> dict[str, int]:
    return planned(workdir, "tasks", override)


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> Path:
    return run_tiny(tmp_path_factory.mktemp("workflow_tasks"), TINY, "tasks")


def test_every_task_and_variant_is_solved_and_tabled(run):
    tasks = run / "results" / "tasks" / "tinytasks"
    for task in ("efe", "es"):
        for variant in ("aom", "amm-cr", "amm-fo"):
            for name in ("stats.json", "states.csv", "controls.csv", "states.sto", "controls.sto"):
                assert (tasks / task / variant / name).exists(), (task, variant, name)
        assert (run / "results" / "figures" / "tinytasks" / "tasks" / f"{task}_elbow_torque_forces.png").exists()
        assert (run / "results" / "figures" / "tinytasks" / "tasks" / f"{task}_wrist_path.png").exists()
    controls = pd.read_csv(tasks / "es" / "amm-cr" / "controls.csv")
    assert set(MUSCLES) <= set(controls.columns) and (controls[list(MUSCLES)] >= -1e-6).all().all()
    long = pd.read_csv(tasks / "summary.csv")
    assert set(long["study"]) == {"tinytasks"} and set(long["task"]) == {"efe", "es"}
    forces = long[long["quantity"] == "rrms_fm_pct"]
    assert len(forces) == 2 * 2 * len(MUSCLES)  # two tasks, two costs
    es_cr = forces[(forces["task"] == "es") & (forces["cost"] == "cr")].set_index("muscle")
    assert es_cr.loc["TRIlong", "study_value"] == 7.2  # Table 4.16
    shares = long[long["quantity"] == "antagonist_share_pct"].set_index(["task", "cost"])["value"]
    assert shares[("efe", "cr")] < shares[("efe", "fo")]  # Forster's cost co-contracts, Crowninshield's does not
    wide = pd.read_csv(tasks / "summary_wide.csv")
    assert len(wide) == 2 * 3 and "study_rrms_fm_BRD_pct" in wide
    assert "Co-contraction" in (tasks / "comparisons.md").read_text()


def test_nothing_to_do_after_the_run(run):
    assert _planned(run, {}) == {}


def test_the_weights_choice_reruns_the_solves_only(run):
    planned = _planned(run, {"ocp": {"study_weights": {"amm-fo": {"p_Mu": 1.0e-3}}}})
    assert planned == {"tasks_solve": 2, "tasks_summary": 1, "tasks_figures": 2, "tasks": 1}


def test_a_variant_the_calibration_does_not_calibrate_is_refused(run):
    with pytest.raises(AssertionError, match=r"forces.variants: amm-fo not calibrated"):
        _planned(run, {"forces": {"weights": "calibration"}, "rsm": {"step2": {"costs": ["cr"]}}})


def test_a_second_clean_run_gives_the_same_numbers(run, tmp_path_factory):
    """Determinism: a second run of the same config in a fresh copy (recordings, calibration, identification,
    inverse dynamics, the solves and their tables) hashes alike, timings aside (exomuscle.core.checksums)."""
    again = run_tiny(tmp_path_factory.mktemp("workflow_tasks_again"), TINY, "tasks")
    first, second = checksums(run / "results"), checksums(again / "results")
    assert len(first) > 40 and differences(first, second) == []
