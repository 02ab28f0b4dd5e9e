"""The workflow end to end on a tiny config, and exact partial reruns from the per-section params.

One real run of the kinematics stage (E.FE only) in a copy of the workflow, then dry runs with one setting
changed at a time: only the jobs that read that setting, and their downstream jobs, are planned.
"""
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from exomuscle.core import provenance
from exomuscle.core.checksums import checksums
from exomuscle.core.io import read_mot
from golden.baseline import check, tolerance
from workflow_copy import SNAKEMAKE, copy_workflow, job_counts, local_env
from workflow_copy import snakemake as _snakemake

pytestmark = pytest.mark.slow
TARGETS = ("kinematics", "muscles")  # the optimal control stage has tests of its own


def _planned(workdir: Path, override: dict) -> dict[str, int]:
    """Jobs a dry run plans (rule -> count) with `override` merged over the tiny config."""
    extra = workdir / "override.yaml"
    extra.write_text(yaml.safe_dump(override))
    out = _snakemake(workdir, *TARGETS, "-n", "--configfile", "tiny.yaml", str(extra))
    return job_counts(out)


@pytest.fixture(scope="module")
def workflow_run(tmp_path_factory) -> Path:
    work = tmp_path_factory.mktemp("workflow")
    copy_workflow(work)
    (work / "tiny.yaml").write_text(yaml.safe_dump({"study": "tiny", "tasks": ["efe"]}))
    _snakemake(work, *TARGETS, "--configfile", "tiny.yaml")  # --configfile takes every value after it
    return work


def test_kinematics_stage_end_to_end(workflow_run):
    kin = workflow_run / "results" / "kinematics" / "tiny"
    summary = pd.read_csv(kin / "summary.csv")
    assert list(summary.columns) == ["study", "task", "coordinate", "rmse_vs_truth_deg", "range_deg",
                                     "marker_rms_mm"]
    assert len(summary) == 12 and set(summary["task"]) == {"efe"}
    by = summary.set_index("coordinate")
    assert by.loc["elbow_flexion", "rmse_vs_truth_deg"] < 1.0
    assert by.loc["pro_sup", "rmse_vs_truth_deg"] < 1.0
    assert (summary["rmse_vs_truth_deg"] < 3.0).all()
    assert (summary["marker_rms_mm"] < 2.0).all()
    assert by.loc["elbow_flexion", "range_deg"] == pytest.approx(125.0, abs=3.0)
    mot, header = read_mot(kin / "efe" / "q.mot")
    assert header["inDegrees"] is True and "elbow_flexion" in mot
    sto, _ = read_mot(kin / "efe" / "torques.sto")
    assert "elbow_flexion_moment" in sto and len(sto) == len(mot)
    figures = workflow_run / "results" / "figures" / "tiny" / "kinematics"
    assert (figures / "efe_angles.png").stat().st_size > 10_000
    for log in ("calibrate_s01", "ik_efe", "id_efe"):
        assert (workflow_run / "logs" / "tiny" / "kinematics" / f"{log}.log").exists()


def test_every_artifact_says_how_it_was_made(workflow_run):
    """Each job left its provenance record (exomuscle.core.provenance), and `exomuscle provenance` reads it."""
    results = workflow_run / "results"
    artifacts = [p for p in results.rglob("*") if p.is_file() and ".provenance" not in p.parts]
    assert len(artifacts) > 10
    rules = {p.relative_to(workflow_run).as_posix(): provenance.find_record(p)[1]["rule"] for p in artifacts}
    assert rules["results/kinematics/tiny/efe/q_raw.csv"] == "inverse_kinematics"
    assert rules["results/kinematics/tiny/calibration/s01/model.json"] == "calibrate_subject"
    record = json.loads((results / "kinematics/tiny/efe/.provenance/q_raw.csv.json").read_text())
    config = yaml.safe_load((workflow_run / "config" / "config.yaml").read_text())
    assert record["wildcards"] == {"task": "efe"} and record["params"]["ik"] == config["kinematics"]["ik"]
    assert {e["path"] for e in record["inputs"]} >= {"results/kinematics/tiny/calibration/s01/model.json"}
    assert not [path for path in checksums(results) if ".provenance" in Path(path).parts]
    command = [sys.executable, "-m", "exomuscle.cli", "provenance", "results/kinematics/tiny/efe/q_raw.csv"]
    proc = subprocess.run(command, cwd=workflow_run, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "made by rule inverse_kinematics, wildcards: task=efe" in proc.stdout and "STALE" not in proc.stdout
    model = next(line for line in proc.stdout.splitlines() if "calibration/s01/model.json" in line)
    assert "unchanged; made by rule calibrate_subject" in model


def _golden_table(name: str, table: pd.DataFrame, keys: list[str], tol: dict, about: str) -> None:
    """One baseline case per row (keyed by `keys`), every numeric column a quantity with tolerance tol."""
    for _, row in table.iterrows():
        values = {c: (None if pd.isna(row[c]) else float(row[c])) for c in table.columns
                  if c not in keys and pd.api.types.is_numeric_dtype(table[c])}
        check(name, "/".join(str(row[k]) for k in keys), values, {c: tol for c in values}, about)


def test_golden_kinematics_summary(workflow_run):
    summary = pd.read_csv(workflow_run / "results" / "kinematics" / "tiny" / "summary.csv")
    _golden_table("kinematics_summary", summary, ["task", "coordinate"], tolerance(rel=1e-6, abs=1e-9),
                  "results/kinematics/<study>/summary.csv of the tiny study (synthetic E.FE, the default settings)")


def test_golden_muscle_validation(workflow_run):
    table = pd.read_csv(workflow_run / "results" / "muscles" / "tiny" / "validation.csv")
    _golden_table("muscle_validation", table, ["variant", "reference", "muscle"], tolerance(rel=1e-7, abs=1e-10),
                  "results/muscles/<study>/validation.csv of the tiny study (its E.FE subject's calibrated model)")


def test_nothing_to_do_after_a_run(workflow_run):
    assert _planned(workflow_run, {}) == {}


def test_filter_change_reruns_dynamics_not_identification(workflow_run):
    jobs = _planned(workflow_run, {"kinematics": {"filter": {"cutoff_hz": 5.0}}})
    assert jobs.get("inverse_dynamics") == 1 and "kinematics_summary" in jobs
    assert not {"synthetic_recording", "calibrate_subject", "inverse_kinematics"} & set(jobs)


def test_ik_change_reruns_ik_and_downstream_only(workflow_run):
    jobs = _planned(workflow_run, {"kinematics": {"ik": {"max_iterations": 50}}})
    assert {"inverse_kinematics", "inverse_dynamics", "kinematics_summary"} <= set(jobs)
    assert not {"synthetic_recording", "calibrate_subject"} & set(jobs)


def test_report_setting_plans_no_kinematics_job(workflow_run):
    jobs = _planned(workflow_run, {"report": {"dpi": 80}})
    assert jobs and set(jobs) <= {"plot_kinematics_task", "plot_kinematics_summary", "muscle_validation", "kinematics",
                                  "muscles", "shoulder_muscle_validation"}


def test_recording_change_reruns_everything_downstream(workflow_run):
    jobs = _planned(workflow_run, {"recordings": {"synthetic": {"noise_mm": 0.5}}})
    assert jobs.get("synthetic_recording") == 3  # static, functional, efe
    assert {"calibrate_subject", "inverse_kinematics", "inverse_dynamics"} <= set(jobs)


def test_invalid_config_stops_before_any_job(workflow_run):
    extra = workflow_run / "bad.yaml"
    extra.write_text(yaml.safe_dump({"kinematics": {"filter": {"cutoff_hz": -1}}}))
    proc = subprocess.run([*SNAKEMAKE, "-n", "--cores", "1", "--configfile", "tiny.yaml", str(extra)],
                          cwd=workflow_run, capture_output=True, text=True, env=local_env())
    assert proc.returncode != 0
    assert "kinematics.filter.cutoff_hz" in proc.stdout + proc.stderr


def test_cli_solves_one_point(workflow_run):
    """`exomuscle solve` on the tiny study's kinematics writes the outputs and stats of one solve."""
    (workflow_run / "coarse.yaml").write_text(yaml.safe_dump({"ocp": {"n_intervals": 8}}))
    out = workflow_run / "one_solve"
    script = Path(sys.executable).parent / "exomuscle"
    command = [str(script)] if script.exists() else [sys.executable, "-m", "exomuscle.cli"]
    proc = subprocess.run([*command, "solve", "--study", "tiny", "--task", "efe", "--model", "amm", "--cost", "cr",
                           "--pT", "7.3e3", "--pQ", "1.5e-5", "--pMu", "8.9e-9", "--out", str(out),
                           "--configfile", "tiny.yaml", "--configfile", "coarse.yaml"],
                          cwd=workflow_run, capture_output=True, text=True)
    assert proc.returncode in (0, 3), proc.stderr[-2000:]
    stats = json.loads((out / "stats.json").read_text())
    assert stats["success"] == (proc.returncode == 0)
    assert stats["n_intervals"] == 8 and stats["weights"]["p_Mu"] == pytest.approx(8.9e-9)
    for key in ("status", "iter", "wall_s", "rmse_traj_mm", "rrmse_q_pct", "rrms_fm_pct", "objective"):
        assert key in stats
    assert set(stats["rrms_fm_pct"]) == {"BIClong", "BICshort", "BRA", "BRD", "TRIlong", "TRIlat", "TRImed"}
    controls = pd.read_csv(out / "controls.csv")
    # controls at every collocation point (3 per interval); IPOPT relaxes bounds by ~1e-8
    assert len(controls) == 8 * 3 and (controls["BRA"] >= -1e-6).all()
    assert read_mot(out / "states.sto")[0].shape[0] > 8


def test_cli_reports_missing_kinematics(workflow_run):
    proc = subprocess.run([sys.executable, "-m", "exomuscle.cli", "solve", "--study", "nosuchstudy", "--task", "efe",
                           "--model", "aom", "--pT", "1", "--pQ", "1", "--out", "x"], cwd=workflow_run,
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "nosuchstudy" in proc.stderr and "kinematics" in proc.stderr


# Both parametrisations (the default rsm.parametrisation): the study's, and the ratio one on its 5 levels.
RSM_TINY = {"ocp": {"n_intervals": 8, "points_per_job": 8},
            "rsm": {"n_center": 3, "max_iterations": 2, "step2": {"costs": ["cr"], "compare_box_behnken": False}}}
STUDY_DESIGN = re.compile(r"rsm-(it\d+|verify|bbd)")  # the OCP designs of the study's parametrisation


def _rsm_jobs(workdir: Path, override: dict) -> list[dict]:
    """Jobs a dry run of the calibration plans, each as its wildcards plus the rule."""
    extra = workdir / "rsm_override.yaml"
    extra.write_text(yaml.safe_dump(override))
    out = _snakemake(workdir, "rsm", "-n", "--configfile", "tiny.yaml", "rsm_tiny.yaml", str(extra))
    jobs = []
    for block in re.split(r"\n(?=(?:local)?rule \w+:)", out):
        rule = re.match(r"(?:local)?rule (\w+):", block)
        wildcards = re.search(r"wildcards: (.*)", block)
        if rule:
            jobs.append({"rule": rule.group(1), **dict(kv.split("=", 1) for kv in
                                                       (wildcards.group(1).split(", ") if wildcards else []))})
    return jobs


@pytest.fixture(scope="module")
def rsm_run(workflow_run) -> Path:
    """The whole calibration (step 1 and step 2 with Crowninshield) on a coarse grid of the tiny study."""
    (workflow_run / "rsm_tiny.yaml").write_text(yaml.safe_dump(RSM_TINY))
    _snakemake(workflow_run, "rsm", "--configfile", "tiny.yaml", "rsm_tiny.yaml")
    return workflow_run


def test_calibration_end_to_end(rsm_run):
    weights = pd.read_csv(rsm_run / "results" / "rsm" / "tiny" / "optimal_weights.csv")
    assert list(weights.columns[:9]) == ["model", "cost", "p_T", "p_Q", "p_Mu", "desirability", "rsd_rmse_traj_pct",
                                         "rsd_iter_pct", "rsd_rrmse_q_pct"]
    assert list(weights["model"]) == ["aom", "amm"] and weights["cost"].fillna("").tolist() == ["", "cr"]
    rsm_dir = rsm_run / "results" / "rsm" / "tiny" / "weights"
    for variant, factors in (("aom", 2), ("amm-cr", 3)):
        final = json.loads((rsm_dir / variant / "final.json").read_text())
        assert 1 <= final["iterations"] <= 2
        history = pd.read_csv(rsm_dir / variant / "history.csv")
        assert len(history) == final["iterations"]
        for i in range(final["iterations"]):
            design = pd.read_csv(rsm_dir / variant / f"it{i}" / "design.csv")
            assert len(design) == 2 ** factors + 2 * factors + 3  # cube, axial, centre points
            solved = pd.read_csv(rsm_run / "results" / "ocp" / "tiny" / "efe" / variant / f"rsm-it{i}" /
                                 "responses.csv")
            assert len(solved) == len(design) - 2  # the centre replicates are copies
            decision = json.loads((rsm_dir / variant / f"it{i}" / "decision.json").read_text())
            assert decision["final"] == (i == final["iterations"] - 1)
        # the weights inside the final space, the verification solved at them
        row = weights.iloc[0 if variant == "aom" else 1]
        for f in ("p_T", "p_Q"):
            low, high = final["final_space"][f]
            assert low <= row[f] <= high
        assert final["verification"]["success"]
    bound = pd.read_csv(rsm_dir / "amm-cr" / "pmu_bound.csv")
    assert bound["reached"].iloc[-1] and not bound["reached"].iloc[:-1].any()
    assert json.loads((rsm_dir / "amm-cr" / "final.json").read_text())["final_space"]["p_Mu"][1] == \
        pytest.approx(bound["p_Mu"].iloc[-1])


def test_golden_calibration(rsm_run):
    """The tiny calibration's weights and every solved point of its designs."""
    weights = pd.read_csv(rsm_run / "results" / "rsm" / "tiny" / "optimal_weights.csv")
    weights["variant"] = [m if pd.isna(c) else f"{m}-{c}" for m, c in zip(weights["model"], weights["cost"])]
    _golden_table("calibration_tiny", weights.drop(columns=["model", "cost", "study"]), ["variant"],
                  tolerance(rel=1e-6, abs=1e-12), "results/rsm/<study>/optimal_weights.csv of the tiny calibration")
    for variant in ("aom", "amm-cr"):
        designs = sorted((rsm_run / "results" / "ocp" / "tiny" / "efe" / variant).glob("rsm-*"))
        for design in [d for d in designs if STUDY_DESIGN.fullmatch(d.name)]:
            solved = pd.read_csv(design / "responses.csv").drop(columns=["wall_s", "status"])
            solved["case"] = f"{variant}/{design.name}/" + solved["point_id"].astype(str)
            solved["iter"] = solved["iter"].astype(float)
            _golden_table("calibration_tiny_solves", solved.drop(columns=["point_id"]), ["case"],
                          tolerance(rel=1e-6, abs=1e-12), "responses.csv of every design the tiny calibration solved")


def test_ratio_calibration_end_to_end(rsm_run):
    """The ratio parametrisation beside the study's: its own folders and OCP designs, a one-factor step 1, a
    two-factor step 2, a confirmation of an inside optimum or the verification, and both side by side in
    parametrisation_comparison.csv."""
    rsm_dir = rsm_run / "results" / "rsm" / "tiny" / "ratio"
    ocp_dir = rsm_run / "results" / "ocp" / "tiny" / "efe"
    for variant, factors, runs in (("aom", ["r_Q"], 4 + 3), ("amm-cr", ["r_Q", "r_Mu"], 8 + 3)):
        final = json.loads((rsm_dir / variant / "final.json").read_text())
        assert final["parametrisation"] == "ratio" and 1 <= final["iterations"] <= 2
        assert list(final["final_space"]) == factors
        for i in range(final["iterations"]):
            design = pd.read_csv(rsm_dir / variant / f"it{i}" / "design.csv")
            decision = json.loads((rsm_dir / variant / f"it{i}" / "decision.json").read_text())
            confirming = decision["kind"] == "confirm"  # the previous optimum alone
            assert len(design) == (1 if confirming else runs)
            assert confirming == (i > 0 and json.loads(
                (rsm_dir / variant / f"it{i - 1}" / "decision.json").read_text()).get("confirm_next", False))
            assert np.log10(design["p_Q"] / design["p_T"]).to_numpy() == pytest.approx(design["r_Q"].to_numpy())
            assert (design["p_T"] == 1.0e3).all()
            solved = pd.read_csv(ocp_dir / variant / f"rsm-ratio-it{i}" / "responses.csv")
            # the replicates are copies, and a point an earlier iteration solved is taken from it
            assert len(solved) == decision["n_solved"] == len(design) - (0 if confirming else 2) - decision["n_reused"]
            taken = design[design["reused_from"].notna()]
            for _, row in taken.iterrows():
                j, point = row["reused_from"].removeprefix("it").split(" point ")
                source = pd.read_csv(ocp_dir / variant / f"rsm-ratio-it{j}" / "responses.csv").set_index("point_id")
                assert source.loc[int(point), "p_Q"] == row["p_Q"]  # the same weights, to the digit
            assert decision["n_reused"] == (0 if i == 0 else len(taken))
            if decision.get("optimum"):
                assert decision["scales"]["rmse_traj_mm"] == "log10"
                assert (rsm_dir / variant / f"it{i}" / "fit" / "scales.csv").exists() != confirming  # nothing fitted
        assert final["verification"]["success"]
        last = final["iterations"] - 1
        if json.loads((rsm_dir / variant / f"it{last}" / "decision.json").read_text())["kind"] == "confirm":
            verify = pd.read_csv(rsm_dir / variant / f"it{last}" / "design.csv")  # its solve is the verification
            assert not (ocp_dir / variant / "rsm-ratio-verify").exists()
        else:
            verify = pd.read_csv(ocp_dir / variant / "rsm-ratio-verify" / "design.csv")
        assert verify.iloc[0]["p_Q"] == pytest.approx(final["optimum"]["weights"]["p_Q"])
        assert not (rsm_dir / variant / "final_design_vs_thesis.csv").exists()
    assert json.loads((rsm_dir / "amm-cr" / "pmu_bound.json").read_text())["p_T"] == 1.0e3
    table = pd.read_csv(rsm_run / "results" / "rsm" / "tiny" / "parametrisation_comparison.csv")
    assert list(zip(table["variant"], table["parametrisation"])) == [
        ("aom", "weights"), ("aom", "ratio"), ("amm-cr", "weights"), ("amm-cr", "ratio")]
    for column in ("p_T", "p_Q", "p_Mu", "r_Q", "predicted_rmse_traj_mm", "solved_rmse_traj_mm",
                   "rsd_rmse_traj_mm_pct", "verified", "n_solves", "solve_wall_s"):
        assert column in table, column
    assert (table["n_solves"] > 0).all() and table["verified"].dtype == bool


def test_calibration_reruns_nothing_when_unchanged(rsm_run):
    assert [j for j in _rsm_jobs(rsm_run, {}) if j["rule"] != "rsm"] == []


def test_a_step2_setting_reruns_nothing_of_step1(rsm_run):
    jobs = _rsm_jobs(rsm_run, {"rsm": {"step2": {"pmu_search": {"first_exponent": -11}}}})
    assert any(j["rule"] == "rsm_pmu_bound" for j in jobs)
    assert not [j for j in jobs if j.get("variant") == "aom"]


def test_a_step1_setting_reruns_step1(rsm_run):
    jobs = _rsm_jobs(rsm_run, {"rsm": {"step1": {"p_T": [2.0, 2.0e+2]}}})
    assert any(j["rule"] == "rsm_design" and j.get("variant") == "aom" for j in jobs)
    assert not [j for j in jobs if "ratio" in j["rule"]]  # the study's step 1 is not the ratio search's


def _writes_of_the_study_parametrisation(jobs: list[dict]) -> dict[str, str]:
    """The planned jobs' paths that belong to the study's parametrisation (its folder, its OCP designs, the
    calibrated weights)."""
    def ours(path: str) -> bool:
        parts = Path(path).parts
        return ("weights" in parts[:4] and parts[:3] == ("results", "rsm", "tiny")
                or any(STUDY_DESIGN.fullmatch(p) for p in parts)
                or Path(path).name in ("optimal_weights.csv", "calibration_vs_thesis.csv"))
    return {j["rule"]: p for j in jobs for p in j["paths"] if ours(p)}


@pytest.mark.parametrize("ratio", [{"p_T": 2.0e+3}, {"r_Q": [-9.0, -5.0]}, {"scales": {"iter": "log10"}}])
def test_a_ratio_setting_reruns_nothing_of_the_study_parametrisation(rsm_run, ratio):
    extra = rsm_run / "ratio_override.yaml"
    extra.write_text(yaml.safe_dump({"rsm": {"ratio": ratio}}))
    jobs = [j for j in _plan(rsm_run, ("rsm",), "tiny.yaml", "rsm_tiny.yaml", str(extra)) if j["rule"] != "rsm"]
    assert any(j["rule"] in ("rsm_ratio_design", "rsm_fit", "rsm_ratio_summary") for j in jobs), jobs
    assert not _writes_of_the_study_parametrisation(jobs)


def _plan(workdir: Path, targets: tuple[str, ...], *configfiles: str) -> list[dict]:
    """Jobs a dry run plans, each as its rule and the paths it would write (outputs, log, benchmark)."""
    out = _snakemake(workdir, *targets, "-n", "--configfile", *configfiles)
    jobs = []
    for block in re.split(r"\n(?=(?:local)?(?:rule|checkpoint) \w+:)", out):
        rule = re.match(r"(?:local)?(?:rule|checkpoint) (\w+):", block)
        if rule:
            written = re.findall(r"^\s+(?:output|log|benchmark): (.*)$", block, re.M)
            jobs.append({"rule": rule.group(1), "paths": [p for line in written for p in line.split(", ")]})
    return jobs


def test_a_second_study_plans_only_its_own_jobs(rsm_run):
    """Every artifact sits under its study: a second study with the same settings writes nothing of the first
    (shared are only the Holzbaur reference curves, already there), and the first still plans nothing."""
    (rsm_run / "tiny2.yaml").write_text(yaml.safe_dump({"study": "tiny2"}))
    targets = (*TARGETS, "rsm")
    jobs = _plan(rsm_run, targets, "tiny.yaml", "rsm_tiny.yaml", "tiny2.yaml")
    assert {"synthetic_recording", "calibrate_subject", "muscle_validation", "rsm_design"} <= {j["rule"] for j in jobs}
    foreign = {j["rule"]: p for j in jobs for p in j["paths"] if "/tiny2/" not in f"/{p}"}
    assert not foreign, f"jobs of study tiny2 writing outside it: {foreign}"
    again = [j for j in _plan(rsm_run, targets, "tiny.yaml", "rsm_tiny.yaml") if j["rule"] not in targets]
    assert again == []


def test_an_override_repeating_the_defaults_reruns_nothing(rsm_run):
    """The config's keys come in the schema's order whatever files set them (params are compared by repr)."""
    assert [j for j in _rsm_jobs(rsm_run, {"ocp": {"ipopt": {"tol": 1.0e-6}}}) if j["rule"] != "rsm"] == []


STUDY_WEIGHTS = {"ocp": {"study_weights": {"aom": {"p_T": 1.0e+3, "p_Q": 1.0e-5, "p_Mu": 0.0}}}}


def test_the_study_weights_rerun_nothing_of_the_calibration(rsm_run):
    assert [j for j in _rsm_jobs(rsm_run, STUDY_WEIGHTS) if j["rule"] != "rsm"] == []


def test_every_rule_that_builds_an_ocp_takes_the_same_build_params(rsm_run):
    """The solves of a design and the p_Mu bound search take their build params from one function (common.smk,
    ocp_build_params), which holds neither the study's weights nor the batching. Each dry run allows one rule
    only, so that what it reads is tested, not what the jobs before it do (a rerun of step 1's checkpoints would
    hide the bound search behind them)."""
    targets = {"ocp_solve_batch": "results/ocp/tiny/efe/aom/rsm-it0/batch_0",  # upstream: step 1's design only
               "rsm_pmu_bound": "results/rsm/tiny/weights/amm-cr/pmu_bound.json"}
    for override, rerun in (({"ocp": {"points_per_job": 4}}, {"ocp_solve_batch"}),  # the batches, not a build
                            ({"ocp": {"ipopt": {"tol": 1.0e-7}}}, set(targets))):
        extra = rsm_run / "build_override.yaml"
        extra.write_text(yaml.safe_dump(override))
        planned = {rule for rule, target in targets.items()
                   if f"rule {rule}:" in _snakemake(rsm_run, target, "-n", "--allowed-rules", rule, "--configfile",
                                                    "tiny.yaml", "rsm_tiny.yaml", str(extra))}
        assert planned == rerun, override


# --- the reproduction summary and the HTML report, opened in a real browser -------------------------------------
REPORT_TINY = {"ga": {"enabled": False}, "forces": {"enabled": False}}  # the summary of the stages run above


def _chromium() -> str | None:
    import shutil

    return next((p for p in map(shutil.which, ("chromium", "chromium-browser", "google-chrome")) if p), None)


@pytest.fixture(scope="module")
def report_run(rsm_run) -> Path:
    """The summary and Snakemake's report of the tiny study's calibration (make reproduce's last two steps)."""
    (rsm_run / "report_tiny.yaml").write_text(yaml.safe_dump(REPORT_TINY))
    configs = ("--configfile", "tiny.yaml", "rsm_tiny.yaml", "report_tiny.yaml")
    _snakemake(rsm_run, "results/report/tiny/summary.md", *configs)
    _snakemake(rsm_run, *configs, "--report", "results/report/tiny/report.html")
    return rsm_run


def test_the_summary_puts_each_stage_beside_the_study(report_run):
    summary = pd.read_csv(report_run / "results" / "report" / "tiny" / "summary.csv")
    assert {"Table 3.2", "Table 3.3", "Table 4.4", "Table 4.12", "Table 4.13", "Table 4.11"} <= set(summary["item"])
    off = summary[summary["agrees"] == False]  # noqa: E712
    assert len(off) and off["reason"].str.len().gt(0).all()
    ours = pd.read_csv(report_run / "results" / "ocp" / "tiny" / "study_weights_vs_thesis.csv").set_index("variant")
    row = summary[(summary["item"] == "Table 4.4") & (summary["quantity"] == "iter") & (summary["case"] == "aom")]
    assert row["ours"].item() == ours.loc["aom", "iter"] and row["study"].item() == ours.loc["aom", "thesis_iter"]
    md = (report_run / "results" / "report" / "tiny" / "summary.md").read_text()
    for link in re.findall(r"!\[[^]]*\]\(([^)]+)\)", md):
        assert (report_run / "results" / "report" / "tiny" / link).resolve().is_file(), link


def test_the_report_opens_on_the_summary_in_a_browser(report_run, tmp_path):
    """Chromium (Debian's package; CI installs it) loads report.html, runs its scripts, and shows the summary
    table on the first page; every figure the summary links is a file of the run and is in the report."""
    browser = _chromium()
    if browser is None:
        pytest.skip("no Chromium: apt-get install chromium (CI's .ci/run does) to open the report in a browser")
    report = report_run / "results" / "report" / "tiny" / "report.html"
    proc = subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", f"--user-data-dir={tmp_path}",
                           "--virtual-time-budget=20000", "--dump-dom", report.as_uri()],
                          capture_output=True, text=True, timeout=300)
    dom = proc.stdout
    assert proc.returncode == 0 and dom, proc.stderr[-2000:]
    # rendered by the report's scripts, not the JSON it embeds (there the quotes are escaped)
    assert '<h1 class="title">Reproduction summary: study tiny' in dom
    assert re.search(r'<table border="1" class="summary-table[^"]*">\s*<caption>The study\'s tables beside ours',
                     dom)
    assert "Table 4.13" in dom and "optimal weights of the calibration" in dom
    linked = set(re.findall(r"href=\"javascript:app\.showResultInfo\('([^']+)'\)", dom))
    assert linked, "the summary links no figure"
    html = report.read_text()
    for path in linked:
        assert (report_run / path).is_file() and path in html, path
