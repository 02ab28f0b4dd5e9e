"""The exoskeleton's validation end to end on a tiny config (snakemake exo_validation): ES with Crowninshield's cost
at the study's weights, with and without the customised device, its table (Tables 5.2-5.3 beside the study's), its
figure, and its partial reruns (the motor weight reruns the validation solve and what follows, not the
functional-task solve nor Table 5.2's inverse dynamics). Then the misalignment sweep on it (snakemake
exo_misalignment): the elbow axis 20 mm and 10° off, its table, figure and reruns (a new offset solves that offset
alone)."""
import json
import os
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from exomuscle.muscles.definition import MUSCLES
from workflow_copy import REPO, copy_workflow, planned, snakemake

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def run(exo_swept) -> Path:
    """The tiny validation with its sweep (conftest.exo_swept, on EXO_TINY); the tests below go on in it."""
    return exo_swept[0]


def test_the_artifacts(run):
    out = run / "results" / "exo" / "tinyexoval"
    solve = out / "validation" / "es" / "cr"
    for name in ("stats.json", "states.csv", "controls.csv", "elbow_moments.csv", "motors.csv", "braces.csv"):
        assert (solve / name).exists(), name
    table = pd.read_csv(out / "validation.csv")
    assert len(table) == 1
    row = table.iloc[0]
    assert row["task"] == "es" and row["cost"] == "cr" and row["success"]
    assert row["device"] == "results/exo/tinyexoval/device.json"  # the customised device: es is exo.tasks' subject's
    assert row["thesis_c_pct"] == 7.0 and row["thesis_variation_pct"] == 22.9
    # the device's weight raises the user's elbow torque (Table 5.2), the motors relieve the muscles (Table 5.3)
    assert row["rms_qh_elbow_with_nm"] > row["rms_qh_elbow_without_nm"] > 0
    assert 0 <= row["c_pct"] < 100
    assert row["c_pct"] == pytest.approx(100 * row["rms_qm_elbow_with_nm"] / row["rms_qm_elbow_without_nm"])
    assert row["spurious_torque_rms_nm"] < 1e-6  # an aligned device
    # the default rigid braces: the device's kinematics prescribed by the task, checked on the solved motion
    assert row["device_kinematics"] == "prescribed" and row["device_load_error_max_pct"] < 5.0
    assert {f"rrms_fm_{m}_with_pct" for m in MUSCLES} <= set(table.columns)
    motors = pd.read_csv(solve / "motors.csv")
    controls = pd.read_csv(solve / "controls.csv")
    assert np.abs(motors["elbow_flexion_motor_torque_nm"]).max() <= 9.9 + 1e-6  # XH540-W270's stall torque
    assert (controls[list(MUSCLES)] >= -1e-6).all().all()
    braces = pd.read_csv(solve / "braces.csv")
    assert set(braces["brace"]) == {"upper_arm_brace", "forearm_brace"}
    assert (run / "results" / "figures" / "tinyexoval" / "exo" / "validation_es.png").stat().st_size > 10_000


def test_exact_reruns(run):
    assert planned(run, "exo_validation", {}) == {}
    jobs = planned(run, "exo_validation", {"exo": {"validation": {"motor_weight": 1e-5}}})
    assert jobs == {"exo_validation_solve": 1, "exo_validation_table": 1, "exo_validation_figure": 1,
                    "exo_validation": 1}
    assert planned(run, "exo_validation", {"report": {"dpi": 100}}).get("exo_validation_solve") is None


def test_the_misalignment_sweep(run):
    out = run / "results" / "exo" / "tinyexoval"
    table = pd.read_csv(out / "misalignment.csv")
    assert list(zip(table["axis"], table["offset"])) == [("aligned", "aligned"), ("elbow", "t20_r0"),
                                                         ("elbow", "t0_r10")]
    assert (table["task"] == "es").all() and (table["cost"] == "cr").all() and table["success"].all()
    validation = pd.read_csv(out / "validation.csv").iloc[0]
    aligned, moved = table.iloc[0], table.iloc[1]
    assert aligned["c_pct"] == pytest.approx(validation["c_pct"], rel=1e-12)  # the validation's own solve
    assert aligned["spurious_torque_rms_nm"] < 1e-6
    assert moved["offset_mm"] == 20 and moved["offset_deg"] == 0 and moved["line"] == "translation"
    assert moved["brace_force_rms_n"] != pytest.approx(aligned["brace_force_rms_n"], rel=1e-6)
    for offset in ("t20_r0", "t0_r10"):
        assembly = pd.read_csv(out / "misalignment" / "elbow" / offset / "assembly.csv")
        assert assembly["max_residual"].max() < 1e-9 and (assembly["frames_out_of_range"] == 0).all()
    vs = pd.read_csv(out / "misalignment_vs_thesis.csv")
    assert set(vs["line"]) == {"translation", "rotation"} and (vs["thesis_c_pct"] == 7.0).all()
    assert (run / "results" / "figures" / "tinyexoval" / "exo" / "misalignment.png").stat().st_size > 10_000


def test_a_new_offset_solves_that_offset_alone(run):
    assert planned(run, "exo_misalignment", {}) == {}
    jobs = planned(run, "exo_misalignment", {"exo": {"misalignment": {"translation_mm": [0, 10, 20]}}})
    assert jobs == {"exo_misaligned_device": 1, "exo_misalignment_solve": 1, "exo_misalignment_table": 1,
                    "exo_misalignment_figure": 1, "exo_misalignment": 1}


def test_compliant_braces_solve_every_point_again_beside_the_rigid_ones(run):
    """exo.misalignment.braces [rigid, bushing]: three bushing solves (the aligned one included), no rigid one again;
    their rows carry their deflections and start their own lines. Last in the module: it changes the sweep's table.
    The bushings are 100 times the measured stiffness, with two continuation steps (×10 and ×3 of that): at the
    measured stiffness each solve takes hundreds of iterations (config/README.md, exo.bushing), which is not what this
    test is about. With the motors playing the designed torques (exo.validation.motor_torques), one step (×10) left
    this tiny study's aligned solve to stop with Error_In_Step_Computation at the last step."""
    stiff = {"translational_stiffness_n_per_m": [370000.0, 225000.0, 315000.0],
             "rotational_stiffness_nm_per_rad": [1060.0, 200.0, 1200.0], "continuation": [10.0, 3.0]}
    both = {"exo": {"misalignment": {"braces": ["rigid", "bushing"]}, "bushing": stiff}}
    assert planned(run, "exo_misalignment", both) == {"exo_misalignment_bushing_solve": 3,
                                                      "exo_misalignment_table": 1, "exo_misalignment_figure": 1,
                                                      "exo_misalignment": 1}
    snakemake(run, "exo_misalignment", "--configfile", "tiny.yaml", "override.yaml")  # planned() wrote `both`
    out = run / "results" / "exo" / "tinyexoval"
    table = pd.read_csv(out / "misalignment.csv")
    assert list(table["braces"]) == ["rigid"] * 3 + ["bushing"] * 3 and table["success"].all()
    rigid, bushing = table[table["braces"] == "rigid"], table[table["braces"] == "bushing"]
    assert list(bushing["offset"]) == list(rigid["offset"])
    for brace in ("upper_arm_brace", "forearm_brace"):
        assert (bushing[f"{brace}_deflection_rms_mm"] > 0).all() and rigid[f"{brace}_deflection_rms_mm"].isna().all()
    aligned_solve = out / "misalignment" / "bushing" / "aligned" / "aligned" / "es" / "cr"
    stats = json.loads((aligned_solve / "stats.json").read_text())
    assert stats["braces"] == "bushing" and stats["started_from"]["from"] == "rigid braces"
    # the continuation: ×10, ×3, then exo.bushing's stiffness, the solve's constant
    assert [s["stiffness_factor"] for s in stats["started_from"]["continuation"]] == [10.0, 3.0, 1.0]
    assert stats["constants"]["bushing_stiffness"] == pytest.approx(
        2 * (stiff["translational_stiffness_n_per_m"] + stiff["rotational_stiffness_nm_per_rad"]))
    braces = pd.read_csv(aligned_solve / "braces.csv")
    assert {"deflection_mm", "rotation_deg"} <= set(braces.columns)
    vs = pd.read_csv(out / "misalignment_vs_thesis.csv")
    assert sorted(set(vs["braces"])) == ["bushing", "rigid"]
    aligned = vs.drop_duplicates("braces").set_index("braces")["c_aligned_pct"]
    assert aligned["bushing"] == pytest.approx(bushing.iloc[0]["c_pct"])
    # the cross-starts: each point solved again from the three first-round solutions (the aligned point shares the
    # elbow group), keeping the lowest objective; no first-round solve again, and the table waits for the kept
    # ones. Run for the aligned point alone: a start from another device's solution costs a solve of its own
    # (136-501 iterations each at these stiff bushings), and the aligned point's two are the cheapest
    crossed = {"exo": {"misalignment": {"braces": ["rigid", "bushing"], "cross_starts": True}, "bushing": stiff}}
    assert planned(run, "exo_misalignment", crossed) == {"exo_misalignment_bushing_crossed": 3,
                                                         "exo_misalignment_table": 1, "exo_misalignment_figure": 1,
                                                         "exo_misalignment": 1}
    kept_solve = out / "misalignment" / "bushing_crossed" / "aligned" / "aligned" / "es" / "cr"
    snakemake(run, str(kept_solve.relative_to(run)), "--configfile", "tiny.yaml", "override.yaml")
    first = json.loads((aligned_solve / "stats.json").read_text())
    stats = json.loads((kept_solve / "stats.json").read_text())
    tried = stats["started_from"]["starts"]
    assert stats["started_from"]["from"] == "cross-starts" and stats["success"]
    assert [t["start"] for t in tried] == ["aligned/aligned", "elbow/t20_r0", "elbow/t0_r10"]
    best = min(t["objective"] for t in tried if t["success"])
    assert stats["objective"]["total"] == pytest.approx(best, rel=1e-12)
    assert stats["started_from"]["kept"] == next(t["start"] for t in tried if t["objective"] == best)
    assert tried[0]["iterations"] <= 2  # from its own solution it stays put
    assert tried[0]["objective"] == pytest.approx(first["objective"]["total"], rel=1e-6)
    assert best <= first["objective"]["total"] * (1 + 1e-6)
    assert (kept_solve / "solution.npz").exists() and (kept_solve / "braces.csv").exists()


SHARED = Path(os.environ.get("EXOMUSCLE_DATA_ROOT", REPO.parent / "shared"))


@pytest.mark.shared
@pytest.mark.skipif(not (SHARED / "motion").is_dir(), reason=f"the shared recordings are not at {SHARED}")
def test_a_task_of_another_subject_is_validated_with_the_device_refitted_to_that_subject(tmp_path):
    """The real-data study: ES and ZC are SLT_RD's (the device is customised on them), AR is ADL007's. A dry run of
    its validation plans one refit, to ADL007 over AR, and its figure, and AR's solves and inverse dynamics read that
    device; ES's and ZC's read the customised one."""
    copy_workflow(tmp_path)
    (tmp_path / "root.yaml").write_text(f"data_root: {SHARED}\n")
    out = snakemake(tmp_path, "exo_validation", "-n", "--configfile", "config/public_data.yaml", "root.yaml")
    jobs = []
    for block in re.split(r"\n(?=(?:local)?(?:rule|checkpoint) \w+:)", out):
        rule = re.match(r"(?:local)?(?:rule|checkpoint) (\w+):", block)
        if rule:
            fields = dict(re.findall(r"^\s+(input|output|wildcards): (.*)$", block, re.M))
            jobs.append({"rule": rule.group(1), **{k: v.split(", ") for k, v in fields.items()}})
    refits = [j for j in jobs if j["rule"] == "exo_customise_user"]
    assert len(refits) == 1
    assert "results/exo/public/users/ADL007/device.json" in refits[0]["output"]
    assert "results/kinematics/public/calibration/ADL007/model.json" in refits[0]["input"]
    assert not any("/es/" in p or "/zc/" in p for p in refits[0]["input"])  # over ADL007's task alone
    (figure,) = [j for j in jobs if j["rule"] == "exo_figure_user"]  # the refitted device on ADL007's arm
    assert figure["output"] == ["results/exo/public/users/ADL007/device_on_arm.png"]
    users = {"results/exo/public/device.json": set(), "results/exo/public/users/ADL007/device.json": set()}
    for job in jobs:
        if job["rule"] in ("exo_validation_solve", "exo_validation_id"):
            task = dict(w.split("=") for w in job["wildcards"])["task"]
            (device,) = [p for p in job["input"] if p.endswith("device.json")]
            users[device].add(task)
    assert users == {"results/exo/public/device.json": {"es", "zc"},
                     "results/exo/public/users/ADL007/device.json": {"ar"}}
