"""The exoskeleton stage end to end on a tiny config (snakemake exo): the customisation over a few frames of ES,
its tables and figure, and its partial reruns (an exo setting reruns exo jobs only, the figure's its own)."""
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from workflow_copy import planned, run_tiny

pytestmark = pytest.mark.slow
TINY = {"study": "tinyexo", "tasks": ["es"], "moco": {"enabled": False},  # Moco's task is E.FE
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
    assert closure["error_mm"].max() < 5.70  # below the study's worst, on every frame
    record = json.loads((out / "customisation.json").read_text())
    assert record["frames_over_cap"] == 0 and record["rounds"][-1]["brace_error_max_mm"] < 5.70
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


def test_the_opensim_model_holds_the_customised_device(run):
    """model_with_device.osim: the subject's bodies, then the device's links carrying the customised device's
    mass, and the cuts as constraints (OpenSim's own assembly of it is tests/export/test_osim_device.py)."""
    import xml.etree.ElementTree as ET

    from exomuscle.exo.device.definition import Device

    out = run / "results" / "exo" / "tinyexo"
    device = Device.from_json(out / "device.json")
    model = ET.parse(out / "model_with_device.osim").getroot().find("Model")
    bodies = {b.get("name"): b for b in model.find("BodySet/objects")}
    links = [name for name in bodies if name.startswith("exo_")]
    assert len(links) == len(device.links) and "thorax" in bodies and "humerus" in bodies
    assert sum(float(bodies[n].find("mass").text) for n in links) == pytest.approx(device.mass, rel=1e-9)
    assert [c.tag for c in model.find("ConstraintSet/objects")] == ["WeldConstraint", "WeldConstraint",
                                                                     "PointConstraint"]


def test_exact_reruns(run):
    assert planned(run, "exo", {}) == {}
    assert planned(run, "exo", {"exo": {"figure": {"frames_per_task": 3}}}) == {"exo_figure": 1, "exo": 1}
    jobs = planned(run, "exo", {"exo": {"customisation": {"p_dist": 2.0}}})
    assert jobs == {"exo_customise": 1, "exo_braces": 1, "exo_figure": 1, "exo_osim": 1, "exo": 1}


SIZING = {"run": ["control", "elbow", "elbow_s1", "elbow_s2"], "n_intervals": 3, "codegen": False,
          "trials": {"elbow": {"motors": {"elbow_flexion": "XH540-W270", "pro_sup": "XM430-W350"},
                               "springs": ["elbow_spring"]},
                     "elbow_s1": {"select": "springs", "basis": "elbow"},
                     "elbow_s2": {"select": "motors", "basis": "elbow_s1"}}}


@pytest.fixture(scope="module")
def sized(tmp_path_factory) -> Path:
    return run_tiny(tmp_path_factory.mktemp("workflow_exo_sizing"),
                    {**TINY, "exo": {**TINY["exo"], "sizing": SIZING}}, "exo_sizing")


def test_the_sizing_table(sized):
    """One row per trial; the elbow trials lower the elbow's RMS torque against the Control; S1 fixes the spring at
    the elbow trial's optimum rounded down; S2 mounts the catalogue's motors its demand selects."""
    import json

    out = sized / "results" / "exo" / "tinyexo"
    table = pd.read_csv(out / "sizing.csv").set_index("trial")
    assert list(table.index) == SIZING["run"]
    assert table["statuses"].str.startswith("es:").all() and table["converged"].all()
    assert not table.loc["control", "success"] and pd.isna(table.loc["control", "motors"])
    for trial in ("elbow", "elbow_s1", "elbow_s2"):
        assert table.loc[trial, "elbow_flexion_reduction_pct"] > 50
        assert table.loc[trial, "motor_elbow_flexion_peak_usage"] <= 1 + 1e-6
        assert table.loc[trial, "success"] == (table.loc[trial, ["lowers_user_torque", "motors_below_nominal",
                                                                 "motors_inside_limit", "converged"]].all())
    assert table.loc["control", "device_mass_kg"] < table.loc["elbow", "device_mass_kg"]
    elbow = json.loads((out / "sizing" / "elbow.json").read_text())
    s1 = json.loads((out / "sizing" / "elbow_s1.json").read_text())
    s2 = json.loads((out / "sizing" / "elbow_s2.json").read_text())
    k = elbow["tasks"]["es"]["springs"]["elbow_spring_stiffness"]
    assert elbow["springs_free"] and not s1["springs_free"]
    assert s1["selected_springs"]["elbow_spring"]["stiffness"] == pytest.approx(np.floor(k / 0.05 + 1e-9) * 0.05)
    assert s1["tasks"]["es"]["springs"]["elbow_spring_stiffness"] == s1["selected_springs"]["elbow_spring"]["stiffness"]
    assert s2["selected_springs"] == s1["selected_springs"]
    assert s2["motors"] == {slot: s["model"] for slot, s in s2["motor_selection"].items()}
    tasks = pd.read_csv(out / "sizing_tasks.csv")
    assert len(tasks) == len(SIZING["run"]) and set(tasks["task"]) == {"es"}


def test_sizing_reruns_follow_the_trial_chain(sized):
    assert planned(sized, "exo_sizing", {}) == {}
    changed = {**SIZING, "trials": {**SIZING["trials"], "elbow": {"motors": {"elbow_flexion": "XM540-W270"},
                                                                  "springs": ["elbow_spring"]}}}
    jobs = planned(sized, "exo_sizing", {"exo": {"sizing": changed}})
    assert jobs == {"exo_sizing_trial": 3, "exo_sizing": 1}  # the elbow chain, not the control
