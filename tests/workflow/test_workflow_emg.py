"""The EMG stage end to end on the real box lift, tiny: one cost, one hand load, a coarse grid, the study's
weights; its tables, figure and sentence, and what a change reruns. Skipped without the shared recording."""
from pathlib import Path

import pandas as pd
import pytest
import yaml
from workflow_copy import REPO, copy_workflow, job_counts, snakemake

DATA_ROOT = REPO.parent / "shared"
BOX_LIFT = DATA_ROOT / "motion" / "pyomeca_box_lift" / "markers_analogs.c3d"
pytestmark = [pytest.mark.slow, pytest.mark.shared,
              pytest.mark.skipif(not BOX_LIFT.is_file(), reason=f"no box-lift recording under {DATA_ROOT}")]
TINY = {"study": "tinyemg", "data_root": str(DATA_ROOT), "ocp": {"n_intervals": 10},
        "emg": {"enabled": True, "hand_loads_kg": [3.0], "costs": ["fo"], "weights": "study"}}


def _planned(workdir: Path, override: dict) -> dict[str, int]:
    (workdir / "override.yaml").write_text(yaml.safe_dump(override))
    return job_counts(snakemake(workdir, "emg", "-n", "--configfile", "config/public_data.yaml", "tiny.yaml",
                                "override.yaml"))


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> Path:
    work = copy_workflow(tmp_path_factory.mktemp("workflow_emg"))
    (work / "tiny.yaml").write_text(yaml.safe_dump(TINY))
    snakemake(work, "emg", "--configfile", "config/public_data.yaml", "tiny.yaml")
    return work


def test_the_comparison_is_written_for_the_real_recording(run):
    emg = run / "results" / "tasks" / "tinyemg" / "emg"
    table = pd.read_csv(emg / "comparison.csv")
    assert list(table.columns[:6]) == ["cost", "hand_load_kg", "muscle_group", "correlation", "lag_s",
                                       "onset_error_s"]
    assert list(table["muscle_group"]) == ["biceps", "triceps"] and set(table["cost"]) == {"fo"}
    assert (table["hand_load_kg"] == 3.0).all() and table["solve_success"].all()
    assert (table["n_samples"] == 250).all()  # 1.56-4.05 s at 100 Hz
    peaks = table.set_index("muscle_group")["emg_peak_mV"]
    assert peaks["biceps"] == pytest.approx(0.183, abs=0.005) and peaks["triceps"] == pytest.approx(0.065, abs=0.005)
    biceps = table.set_index("muscle_group").loc["biceps"]
    assert biceps["emg_onset_s"] == pytest.approx(1.665, abs=0.01)  # the biceps burst as the box is drawn in
    assert -1 <= biceps["correlation"] <= 1 and abs(biceps["lag_s"]) <= 0.3
    assert (emg / "load_3" / "amm-fo" / "stats.json").exists() and (emg / "load_3" / "model.json").exists()
    assert (run / "results" / "figures" / "tinyemg" / "emg" / "fo_envelopes_forces.png").exists()
    md = (emg / "comparison.md").read_text()
    assert ("follow the EMG best" in md or "No cost follows the EMG" in md) and "co-contract" in md.lower()
    assert len(pd.read_csv(emg / "cocontraction.csv")) == 2  # the EMG and the one solve


def test_nothing_to_do_after_the_run(run):
    assert _planned(run, {}) == {}


def test_a_comparison_setting_reruns_the_comparison_only(run):
    planned = _planned(run, {"emg": {"max_lag_s": 0.2}})
    assert planned == {"emg_compare": 1, "emg_figure": 1, "emg": 1}


def test_a_new_hand_load_solves_only_that_load(run):
    planned = _planned(run, {"emg": {"hand_loads_kg": [3.0, 1.5]}})
    assert planned == {"emg_load_model": 1, "emg_dynamics": 1, "emg_solve": 1, "emg_compare": 1, "emg_figure": 1,
                       "emg": 1}
    # the bare arm's inverse dynamics is there already: the 3-kg solve's tracking is scaled against it
    planned = _planned(run, {"emg": {"hand_loads_kg": [3.0, 0.0]}})
    assert planned == {"emg_solve": 1, "emg_compare": 1, "emg_figure": 1, "emg": 1}


def test_the_tracking_rule_reruns_the_solves(run):
    stats = (run / "results" / "tasks" / "tinyemg" / "emg" / "load_3" / "amm-fo" / "stats.json").read_text()
    assert '"rule": "torque_scaled"' in stats and '"p_T_factor"' in stats
    planned = _planned(run, {"emg": {"tracking": "calibrated"}})
    assert planned == {"emg_solve": 1, "emg_compare": 1, "emg_figure": 1, "emg": 1}


def test_the_default_study_refuses_by_name(run):
    with pytest.raises(AssertionError, match="recordings.files.subjects"):
        snakemake(run, "emg", "-n")
