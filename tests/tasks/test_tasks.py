"""The functional-task stage (exomuscle.tasks): the muscles' moments against the geometry itself, where the weights
come from, the tables beside the study's, and one real solve."""
import json

import numpy as np
import pandas as pd
import pytest
from conftest import MUSCLES_CFG, SOLVER
from exomuscle.muscles.definition import MUSCLES
from exomuscle.muscles.geometry import MuscleGeometry
from exomuscle.muscles.moments import moments_about
from exomuscle.ocp.results import acting_control
from exomuscle.tasks import summary
from exomuscle.tasks import weights as task_weights
from exomuscle.tasks.stage import solve_task


def test_rrms_fm_hand_computed():
    """Eq. 4.17: a constant 10 % of F_max is 10 %; a sine of amplitude A over whole periods is A/√2 / F_max."""
    from exomuscle.ocp.study_models import rrms_fm_pct

    t = np.linspace(0, 1, 400, endpoint=False)
    forces = np.vstack([np.full_like(t, 62.4), 200.0 * np.abs(np.sin(2 * np.pi * 3 * t))])
    np.testing.assert_allclose(rrms_fm_pct(forces, [624.0, 1000.0]), [10.0, 100 * 200 / np.sqrt(2) / 1000],
                               rtol=1e-12)


# --- the moments from a solve's tables ---------------------------------------------------------------------------
def test_acting_control_collocation_and_interval():
    states = pd.DataFrame({"time": [0.0, 0.1, 0.2, 0.3, 0.4]})
    at_points = pd.DataFrame({"time": [0.1, 0.2, 0.3, 0.4]})
    assert acting_control(states, at_points).tolist() == [0, 0, 1, 2, 3]
    # a Radau interval ends on its last collocation point: the node at 0.2 s is interval 0's
    intervals = pd.DataFrame({"time": [0.1, 0.3], "time_start": [0.0, 0.2], "time_end": [0.2, 0.4]})
    assert acting_control(states, intervals).tolist() == [0, 0, 0, 1, 1]
    assert acting_control(states.assign(time=states["time"] + 1e-12), at_points).tolist() == [0, 0, 1, 2, 3]


def test_the_moments_are_the_moment_arms_times_the_forces(model, sym):
    q = np.tile(model.neutral, (3, 1))
    elbow = model.coordinate_index("elbow_flexion")
    q[:, elbow] = np.deg2rad([20.0, 60.0, 100.0])
    states = pd.DataFrame({"time": [0.0, 0.5, 1.0], **dict(zip(model.coordinate_names, q.T))})
    forces_at_states = pd.DataFrame({"time": [0.0, 0.5, 1.0],
                                     **{mu: [10.0 * (k + 1), 10.0 * (k + 1), 20.0 * (k + 1)] for k, mu in enumerate(MUSCLES)}})
    out = moments_about(model, MUSCLES_CFG, states, forces_at_states)
    geometry = MuscleGeometry(sym, MUSCLES_CFG["variant"], MUSCLES_CFG["conditional_switch_deg"])
    forces = np.array([[10.0 * (k + 1) for k in range(7)], [10.0 * (k + 1) for k in range(7)],
                       [20.0 * (k + 1) for k in range(7)]])
    for i in range(3):
        d = np.asarray(geometry.moment_arms(q[i])).reshape(len(MUSCLES), -1)[:, elbow]
        np.testing.assert_allclose(out.loc[i, list(MUSCLES)], d * forces[i], rtol=1e-12)
        assert out.loc[i, "net"] == pytest.approx(float(d @ forces[i]))
    assert (out[["BIClong", "BICshort", "BRA", "BRD"]] > 0).all().all()  # flexors flex
    assert (out[["TRIlong", "TRIlat", "TRImed"]] < 0).all().all()        # the triceps extends


# --- where the weights come from ----------------------------------------------------------------------------------
def test_weights_from_the_study_and_from_the_calibration(tmp_path):
    w, source = task_weights.resolve("study", "amm-cr", {"amm-cr": {"p_T": 7.3e3, "p_Q": 1.5e-5, "p_Mu": 8.9e-9}})
    assert w == {"p_T": 7.3e3, "p_Q": 1.5e-5, "p_Mu": 8.9e-9} and "Table 4.13" in source
    csv = tmp_path / "optimal_weights.csv"
    pd.DataFrame([{"model": "aom", "cost": None, "p_T": 1e3, "p_Q": 2e-5, "p_Mu": 0.0, "converged": True},
                  {"model": "amm", "cost": "fo", "p_T": 5e3, "p_Q": 3e-5, "p_Mu": 4e-4, "converged": False}]
                 ).to_csv(csv, index=False)
    assert task_weights.resolve("calibration", "aom", optimal_weights_csv=str(csv))[0] == \
        {"p_T": 1e3, "p_Q": 2e-5, "p_Mu": 0.0}
    w, source = task_weights.resolve("calibration", "amm-fo", optimal_weights_csv=str(csv))
    assert w == {"p_T": 5e3, "p_Q": 3e-5, "p_Mu": 4e-4} and "converged: False" in source
    with pytest.raises(ValueError, match=r"no calibrated weights for amm-wen \(calibrated: aom, amm-fo\)"):
        task_weights.resolve("calibration", "amm-wen", optimal_weights_csv=str(csv))
    with pytest.raises(ValueError, match="forces.weights must be one of"):
        task_weights.resolve("heuristic", "aom")


# --- the tables ----------------------------------------------------------------------------------------------------
def fake_stats(rrms: dict[str, float], status="Solve_Succeeded", share=None):
    return {"status": status, "success": status == "Solve_Succeeded", "rmse_traj_mm": 0.5, "iter": 20,
            "rrmse_q_pct": 4.0, "wall_s": 1.0, "rrms_fm_pct": rrms, "peak_activation": 0.3,
            **({"antagonist_share_pct": share} if share is not None else {})}


def test_tables_beside_the_study_and_its_comparisons(tmp_path):
    low, high = {m: 1.0 for m in MUSCLES}, {m: 9.0 for m in MUSCLES}
    low["BIClong"], high["BIClong"] = 9.0, 1.0  # BIClong lowest with Fo, as the study found on E.FE
    stats = {("efe", "amm-cr"): fake_stats(low, share=0.0), ("efe", "amm-fo"): fake_stats(high, share=12.5),
             ("efe", "aom"): {"status": "Solve_Succeeded", "success": True, "rmse_traj_mm": 0.4, "iter": 5,
                              "wall_s": 0.3}}
    paths = {}
    for (task, variant), s in stats.items():
        p = tmp_path / f"{task}_{variant}.json"
        p.write_text(json.dumps({"task": task, "weights": {}, "objective": {}, "n_intervals": 8, **s}))
        paths[(task, variant)] = str(p)
    out = {k: str(tmp_path / f"{k}.csv") for k in ("long", "wide", "extremes")}
    checks = {"antagonist_share_pct": {"max": 5.0, "costs": ["cr"]}, "peak_activation": {"max": 0.6},
              "reserve_peak_share_pct": {"max": 10.0, "tasks": ["es"]}}
    long = summary.write_summary(paths, "demo", out["long"], out["wide"], out["extremes"], str(tmp_path / "c.md"),
                                 str(tmp_path / "checks.csv"), checks)
    assert list(long.columns) == summary.LONG_COLUMNS
    row = long[(long["cost"] == "cr") & (long["quantity"] == "rrms_fm_pct") & (long["muscle"] == "BRD")].iloc[0]
    assert row["value"] == 1.0 and row["study_value"] == 3.9                   # Table 4.14
    rmse = long[(long["cost"] == "fo") & (long["quantity"] == "rmse_traj_mm")].iloc[0]
    assert rmse["study_value"] == 0.77                                       # Table 4.12's OCP column
    assert long[(long["model"] == "aom") & (long["quantity"] == "rmse_traj_mm")]["study_value"].isna().all()
    ext = pd.read_csv(out["extremes"]).set_index("muscle")
    assert ext.loc["BIClong", "ours_lowest"] == "fo" and ext.loc["BIClong", "study_lowest"] == "fo"
    assert ext.loc["BRA", "ours_lowest"] == "cr" and ext.loc["BRA", "study_highest"] == "fo"
    wide = pd.read_csv(out["wide"]).set_index(["model", "cost"], drop=False)
    assert wide.loc[("amm", "cr"), "study_rrms_fm_TRImed_pct"] == 1.1 and wide.loc[("amm", "fo"), "iter"] == 20
    assert wide.loc[("amm", "fo"), "wall_s"] == 1.0 and "wall_s" not in set(long["quantity"])
    text = (tmp_path / "c.md").read_text()
    assert "Crowninshield 0.0 %, Forster 12.5 %" in text and "lowest rRMS_FM with" in text
    # the antagonist check is Crowninshield's, the reserve check ES's: E.FE's two muscle solves get three checks,
    # and the arm-only solve none (it has no muscles to judge)
    judged = pd.read_csv(tmp_path / "checks.csv")
    assert sorted(zip(judged["cost"], judged["check"])) == [
        ("cr", "antagonist_share_pct <= 5"), ("cr", "peak_activation <= 0.6"), ("fo", "peak_activation <= 0.6")]
    assert judged["passed"].all()
    assert "Plausibility (3 checks of 2 solves, config `plausibility`): every solve passes every check." in text


def test_a_solve_that_fails_a_check_is_named_with_the_check(tmp_path):
    stats = {("es", "amm-cr"): {**fake_stats({m: 1.0 for m in MUSCLES}, share=45.2), "peak_activation": 1.0},
             ("es", "amm-wen"): fake_stats({m: 1.0 for m in MUSCLES})}
    checks = summary.checks_table(stats, [summary.plausibility.Check("antagonist_share_pct", 5.0, ("cr",)),
                                          summary.plausibility.Check("peak_activation", 0.6),
                                          summary.plausibility.Check("reserve_peak_share_pct", 10.0)])
    failed = checks[~checks["passed"]]
    # a response the solve lacks (no reserve share here) fails its check: nothing unmeasured passes
    assert sorted(zip(failed["cost"], failed["check"])) == [
        ("cr", "antagonist_share_pct <= 5"), ("cr", "peak_activation <= 0.6"), ("cr", "reserve_peak_share_pct <= 10"),
        ("wen", "reserve_peak_share_pct <= 10")]
    lines = "\n".join(summary.check_statements(checks))
    assert "- es Crowninshield: antagonist_share_pct <= 5 fails (45.2)" in lines
    assert "- es Wen: reserve_peak_share_pct <= 10 fails (missing)" in lines


def test_a_failed_solve_is_flagged_in_the_tables(tmp_path):
    p = tmp_path / "s.json"
    p.write_text(json.dumps({"task": "es", "weights": {}, "objective": {}, "n_intervals": 8,
                             **fake_stats({m: 1.0 for m in MUSCLES}, status="Maximum_Iterations_Exceeded")}))
    long = summary.long_table({("es", "amm-wen"): json.loads(p.read_text())}, "demo")
    assert not long["success"].any() and set(long["status"]) == {"Maximum_Iterations_Exceeded"}
    assert "es amm-wen (Maximum_Iterations_Exceeded)" in summary.statements(long, summary.extremes(long))


# --- one real solve -------------------------------------------------------------------------------------------------
def test_a_crowninshield_solve_writes_its_files_and_has_no_cocontraction(task_files, tmp_path):
    weights = {"p_T": 7.3e3, "p_Q": 1.5e-5, "p_Mu": 8.9e-9}
    rec = solve_task(task_files, "efe", "amm-cr", SOLVER, MUSCLES_CFG, "y", 9.81, weights, "the test's", str(tmp_path))
    assert rec["success"] and rec["weights_source"] == "the test's"
    assert rec["weights"] == pytest.approx({**weights, "p_dF": 1e-3}, rel=1e-12)  # ocp.force_rate_weight
    for name in ("stats.json", "states.csv", "controls.csv", "states.sto", "controls.sto", "elbow_moments.csv",
                 "motion.mot", "muscle_forces.sto"):
        assert (tmp_path / name).exists(), name
    stats = json.loads((tmp_path / "stats.json").read_text())
    # Crowninshield's cost pays for every newton and nothing asks for an opposing one
    assert stats["antagonist_share_pct"] < 0.5
    assert stats["generalised_forces"]["elbow_flexion"] == {"role": "reserve", "optimal_force_nm": 1000**-0.5}
    assert stats["generalised_forces"]["shoulder_flexion"] == {"role": "residual", "optimal_force_nm": 1.0}
    m = pd.read_csv(tmp_path / "elbow_moments.csv")
    tau = pd.read_csv(task_files["torques"])
    # the muscles carry the inverse-dynamics elbow torque (rRMSE_Q of a few %), at the collocation points
    reference = np.interp(m["time"][1:], tau["time"], tau["elbow_flexion"])
    assert np.sqrt(np.mean((m["net"][1:] - reference) ** 2)) / np.sqrt(np.mean(reference**2)) < 0.1


def test_crowninshields_cocontraction_where_the_shoulder_residual_is_dear_is_shoulder_work(task_files, tmp_path):
    """At the default study's calibrated weights (p_Q/p_Mu 52 times the study's) the residual shoulder torque costs
    more than muscle force: BIClong carries much of the shoulder's flexion torque and the triceps cancel its elbow
    moment. The force-rate weight follows p_Mu there (an absolute one was once blamed; it is not the cause:
    without it the share is the same). Pricing the residuals ten times weaker in optimal torque (a hundredth of the
    price) takes the co-contraction away, as p_Q/100 does, while the elbow's reserve keeps its price."""
    calibrated = {"p_T": 58.42, "p_Q": 4.456e-5, "p_Mu": 5.05e-10}
    cheap = {**SOLVER, "generalised_forces": {"pricing": "optimal_force", "reserves": ["elbow_flexion"],
                                              "optimal_force_nm": {"reserve": 1000**-0.5, "residual": 10.0}}}
    rec = {}
    for name, weights, solver in (("calibrated", calibrated, SOLVER), ("no_rate", {**calibrated, "p_dF": 0.0}, SOLVER),
                                  ("cheap_p_Q", {**calibrated, "p_Q": calibrated["p_Q"] / 100}, SOLVER),
                                  ("weak_residuals", calibrated, cheap)):
        rec[name] = solve_task(task_files, "efe", "amm-cr", solver, MUSCLES_CFG, "y", 9.81, weights, "the test's",
                               str(tmp_path / name))
        assert rec[name]["success"], (name, rec[name]["status"])
    assert rec["calibrated"]["weights"]["p_dF"] == pytest.approx(1e-3 * calibrated["p_Mu"] / 8.9e-9, rel=1e-12)
    share = {name: r["antagonist_share_pct"] for name, r in rec.items()}
    assert share["calibrated"] > 10
    assert share["no_rate"] == pytest.approx(share["calibrated"], abs=5)
    assert share["cheap_p_Q"] < 2 and share["weak_residuals"] < 2
    shoulder = {name: r["cocontraction"]["shoulder_flexion_by_muscles_pct"] for name, r in rec.items()}
    assert shoulder["calibrated"] > 2 * shoulder["cheap_p_Q"]
    assert rec["calibrated"]["residual_muscle_share_pct"] > 2 * rec["weak_residuals"]["residual_muscle_share_pct"]
    # the reserve keeps its price: the muscles still carry the elbow, where p_Q/100 lets the reserve take more
    assert rec["weak_residuals"]["reserve_peak_share_pct"] < rec["cheap_p_Q"]["reserve_peak_share_pct"]
