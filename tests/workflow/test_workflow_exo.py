"""The exoskeleton stage end to end on a tiny config (snakemake exo): the customisation over a few frames of ES,
its tables and figure, and its partial reruns (an exo setting reruns exo jobs only, the figure's its own)."""
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from workflow_copy import planned, run_tiny

pytestmark = pytest.mark.slow
TINY = {"study": "tinyexo", "tasks": ["es"],
        "exo": {"tasks": ["es"], "customisation": {"frames_per_task": 3}, "figure": {"frames_per_task": 2}}}


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> Path:
    return run_tiny(tmp_path_factory.mktemp("workflow_exo"), TINY, "exo")


def test_the_artifacts(run):
    out = run / "results" / "exo" / "tinyexo"
    dims = pd.read_csv(out / "dimensions.csv").set_index("name")
    assert len(dims) == 15 and dims.loc["upper_arm_brace_distance", "fixed"]
    assert dims.loc["upper_arm_brace_distance", "customised_m"] == dims.loc["upper_arm_brace_distance", "initial_m"]
    assert (dims["customised_m"].dropna() > 0).all()
    closure = pd.read_csv(out / "loop_closure.csv")
    assert set(closure["brace"]) == {"upper_arm_brace", "forearm_brace", "four_bar"}
    assert closure["in_customisation"].sum() == 3 * 3  # three frames, three cuts
    assert closure["error_mm"].max() < 5.70  # below the study's worst
    assembly = pd.read_csv(out / "assembly.csv").set_index("dimensions")
    assert assembly.loc["customised", "max_residual"] < 1e-9
    assert assembly.loc["customised", "frames_not_closed"] == 0
    distances = pd.read_csv(out / "distances.csv")
    exact = distances[(distances["dimensions"] == "customised") & (distances["closure"] == "exact")]
    assert len(exact) == assembly.loc["customised", "frames"]
    assert np.abs(exact[["d6_mm", "d7_mm"]].to_numpy()).max() < 1e-6
    braces = pd.read_csv(out / "braces.csv")
    assert set(braces["brace"]) == {"upper_arm_brace", "forearm_brace"}
    assert braces["force_n"].between(1.0, 100.0).all()  # the device's weight (3.5 kg) shared by the braces
    assert (out / "device_on_arm.png").stat().st_size > 10_000


def test_exact_reruns(run):
    assert planned(run, "exo", {}) == {}
    assert planned(run, "exo", {"exo": {"figure": {"frames_per_task": 3}}}) == {"exo_figure": 1, "exo": 1}
    jobs = planned(run, "exo", {"exo": {"customisation": {"p_dist": 2.0}}})
    assert jobs == {"exo_customise": 1, "exo_braces": 1, "exo_figure": 1, "exo": 1}
