"""The weight-calibration stage (exomuscle.rsm.stage) on responses whose optimum is known.

Responses are made from known quadratics of the coded weights, so the fit, the desirability optimum and the
study's update rule (keep / x10 / /10) have exact expected outcomes; the p_Mu bound search runs on a stand-in
OCP whose muscle term is known.
"""
import json
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from exomuscle.muscles.sharing import RESPONSES as SHARING
from exomuscle.rsm import doe, stage, thesis
from exomuscle.rsm import surface
from exomuscle.rsm.contracts import Final, Optimum, PmuBound

# low 0: the desirability rises up to the responses' true minimum (with the observed minimum as low, every
# point predicted below it has d = 1: a plateau)
CFG = {"n_center": 5, "max_iterations": 4, "coding": "linear", "step1": {"p_T": [1.0, 1e2], "p_Q": [1e-6, 1e-4]},
       "step2": {"design": "fcd"},
       "desirability": {"threshold": 0.9, "scope": "space",
                        "responses": {r: {"low": 0.0, "high": None, "shape": 1.0, "weight": 1.0}
                                      for r in stage.MUSCLE_RESPONSES}}}


def designed(tmp_path, variant="aom", space=None, kind="fcd"):
    space = space or {"p_T": (1.0, 1e2), "p_Q": (1e-6, 1e-4)}
    paths = {k: str(tmp_path / f"{k}.{ext}") for k, ext in (("full", "csv"), ("ocp", "csv"), ("space", "json"))}
    table = stage.write_design(space, kind, 5, variant, paths["full"], paths["ocp"], paths["space"], {})
    return table, paths


def solved(ocp_csv, response_fns, fail=()):
    """Responses of the design's solved points from functions of the coded factors."""
    points = pd.read_csv(ocp_csv)
    full = pd.read_csv(ocp_csv.replace("ocp.csv", "full.csv")).set_index("point_id")
    coded = full.loc[points["point_id"], [c for c in full if c.startswith("x_")]].to_numpy()
    out = points.assign(status="Solve_Succeeded", success=True, wall_s=0.5, T=1.0, Q=np.linspace(1, 2, len(points)),
                        Mu=0.0, objective=1.0, rrmse_q_pct=np.nan, **dict.fromkeys(SHARING, 1.0))
    for name, fn in response_fns.items():
        out[name] = fn(coded)
    for pid in fail:
        out.loc[out["point_id"] == pid, ["status", "success"]] = ["Maximum_Iterations_Exceeded", False]
    return out


def fit(tmp_path, paths, responses, variant="aom", iteration=0, fail=(), cfg=CFG):
    table = solved(paths["ocp"], responses, fail)
    responses_csv = tmp_path / "responses.csv"
    table.to_csv(responses_csv, index=False)
    return stage.fit_iteration(paths["full"], str(responses_csv), paths["space"], variant, iteration, cfg,
                               str(tmp_path / "fit"), str(tmp_path / "decision.json"))


def test_design_solves_the_centre_once_and_keeps_the_replicates(tmp_path):
    table, paths = designed(tmp_path)
    to_solve = pd.read_csv(paths["ocp"])
    assert len(table) == 13 and len(to_solve) == 9 == stage.solved_points("fcd", 2)
    assert list(to_solve.columns) == ["point_id", "p_T", "p_Q", "p_Mu"] and (to_solve["p_Mu"] == 0).all()
    assert stage.solved_points("fcd", 3) == 15 and stage.solved_points("bbd", 3) == 13
    centre = table[table["type"] == "center"]
    assert centre["p_T"].iloc[0] == pytest.approx(50.5)  # Eq. 4.10: linear between the bounds
    assert centre["replicate_of"].notna().sum() == 4


def test_replicates_take_the_responses_of_the_point_they_copy(tmp_path):
    table, paths = designed(tmp_path)
    responses = solved(paths["ocp"], {"rmse_traj_mm": lambda x: 1 + x[:, 0], "iter": lambda x: 10 + x[:, 1]})
    full = stage.with_responses(table, responses)
    centre = full[full["type"] == "center"]
    assert len(centre) == 5 and centre["rmse_traj_mm"].nunique() == 1
    with pytest.raises(ValueError, match="no solve for design points"):
        stage.with_responses(table, responses.iloc[1:])


def test_interior_optimum_keeps_the_space_and_converges(tmp_path):
    _, paths = designed(tmp_path)
    # minimum of both at coded (0.3, -0.4): exactly quadratic, so the fit is exact
    d = fit(tmp_path, paths, {"rmse_traj_mm": lambda x: 0.5 + (x[:, 0] - 0.3) ** 2 + (x[:, 1] + 0.4) ** 2,
                              "iter": lambda x: 20 + 5 * (x[:, 0] - 0.3) ** 2 + 5 * (x[:, 1] + 0.4) ** 2})
    assert d["converged"] and d["final"] and d["next_space"] is None
    assert d["optimum"]["coded"]["x_pT"] == pytest.approx(0.3, abs=0.01)
    assert d["optimum"]["coded"]["x_pQ"] == pytest.approx(-0.4, abs=0.01)
    assert d["optimum"]["actual"]["p_T"] == pytest.approx(doe.code_to_actual(0.3, 1, 1e2), rel=0.01)
    assert d["fit"]["rmse_traj_mm"]["r2"] == pytest.approx(1.0)
    saved = json.loads((tmp_path / "decision.json").read_text())
    assert saved["converged"] is True
    for name in ("coefficients.csv", "anova.csv", "fit.json", "design_responses.csv", "optimum.csv",
                 "profiles.png", "residuals.png", "full_vs_reduced.csv"):
        assert (tmp_path / "fit" / name).exists(), name


def test_optimum_at_the_upper_bound_multiplies_that_factor_by_ten(tmp_path):
    _, paths = designed(tmp_path)
    # both decrease with p_T (optimum at its upper bound), p_Q's optimum inside
    d = fit(tmp_path, paths, {"rmse_traj_mm": lambda x: 2 - x[:, 0] + (x[:, 1] - 0.2) ** 2,
                              "iter": lambda x: 30 - 5 * x[:, 0] + 4 * (x[:, 1] - 0.2) ** 2})
    assert not d["converged"] and not d["final"]
    assert d["next_space"]["p_T"] == pytest.approx([10.0, 1e3])
    assert d["next_space"]["p_Q"] == pytest.approx([1e-6, 1e-4])
    assert "multiplied by 10" in d["reasons"]["p_T"] and "kept" in d["reasons"]["p_Q"]


def test_the_last_iteration_stops_unconverged(tmp_path):
    _, paths = designed(tmp_path)
    d = fit(tmp_path, paths, {"rmse_traj_mm": lambda x: 2 - x[:, 0], "iter": lambda x: 30 - 5 * x[:, 0]},
            iteration=CFG["max_iterations"] - 1)
    assert d["final"] and not d["converged"] and "max_iterations" in d["reason"]


QUADRATIC = {"rmse_traj_mm": lambda x: 1 + (x[:, 0] - 0.2) ** 2 + 0.5 * x[:, 1] ** 2,
             "iter": lambda x: 10 + 2 * (x[:, 1] + 0.3) ** 2 + x[:, 0]}


def test_a_failed_solve_is_kept_flagged_and_left_out_of_the_fit(tmp_path):
    """One corner's solve hits max_iter, another's restoration fails: both rows stay in design_responses.csv with
    their status and reason, the fit and optimum are those of the 11 runs left, and the decision names them."""
    _, paths = designed(tmp_path)
    table = solved(paths["ocp"], QUADRATIC)
    table.loc[table["point_id"] == 2, ["status", "success"]] = ["Maximum_Iterations_Exceeded", False]
    table.loc[table["point_id"] == 4, ["status", "success", "rmse_traj_mm"]] = ["Restoration_Failed", False, 1e3]
    table.to_csv(tmp_path / "responses.csv", index=False)
    d = stage.fit_iteration(paths["full"], str(tmp_path / "responses.csv"), paths["space"], "aom", 0, CFG,
                            str(tmp_path / "fit"), str(tmp_path / "decision.json"))
    assert d["excluded"] == {"2": "Maximum_Iterations_Exceeded", "4": "Restoration_Failed"}
    assert "excluded from the fit: point 2 (Maximum_Iterations_Exceeded), point 4 (Restoration_Failed)" in d["reason"]
    kept = pd.read_csv(tmp_path / "fit" / "design_responses.csv")
    assert len(kept) == 13 and kept["excluded"].sum() == 2
    assert set(kept.loc[kept["excluded"], "point_id"]) == {2, 4}
    assert kept.loc[kept["point_id"] == 4, "exclusion_reason"].item() == "its solve did not converge (Restoration_Failed)"
    # the fit is the one of the runs left: the true quadratic exactly, whatever the failed iterate said
    clean = kept[~kept["excluded"]]
    refit = surface.fit_quadratic(clean, ["x_pT", "x_pQ"], "rmse_traj_mm")
    assert d["fit"]["rmse_traj_mm"]["r2"] == pytest.approx(refit.r2) == pytest.approx(1.0)
    at = np.array([[d["optimum"]["coded"]["x_pT"], d["optimum"]["coded"]["x_pQ"]]])
    for r, truth in QUADRATIC.items():
        assert d["optimum"]["predicted"][r] == pytest.approx(truth(at)[0], rel=1e-9)


def test_a_failed_centre_point_takes_its_replicates_out_of_the_fit(tmp_path):
    _, paths = designed(tmp_path)
    centre = pd.read_csv(paths["full"]).query("type == 'center'")["point_id"].iloc[0]
    d = fit(tmp_path, paths, QUADRATIC, fail=(int(centre),))
    kept = pd.read_csv(tmp_path / "fit" / "design_responses.csv")
    assert kept["excluded"].sum() == 5 and d["optimum"] is not None and d["excluded"] == {
        str(centre): "Maximum_Iterations_Exceeded"}
    assert kept["exclusion_reason"].str.startswith(f"replicate of point {centre}").sum() == 4


def test_failures_that_leave_the_quadratic_undetermined_stop_the_search(tmp_path):
    """Without the four corners the interaction x1·x2 is not estimable: the search stops, naming them."""
    _, paths = designed(tmp_path)
    corners = pd.read_csv(paths["full"]).query("type == 'cube'")["point_id"].astype(int).tolist()
    d = fit(tmp_path, paths, QUADRATIC, fail=tuple(corners))
    assert d["final"] and not d["converged"] and d.get("optimum") is None
    assert "point %d (Maximum_Iterations_Exceeded)" % corners[0] in d["reason"]
    assert "determine only 5 of the quadratic's 6 terms" in d["reason"]
    assert set(d["excluded"]) == {str(c) for c in corners}
    with pytest.raises(ValueError, match="without an optimum"):
        stage.write_verification_design(str(tmp_path / "decision.json"), str(tmp_path / "v.csv"))


def test_a_constant_response_is_left_out_of_the_desirability(tmp_path):
    _, paths = designed(tmp_path)
    d = fit(tmp_path, paths, {"rmse_traj_mm": lambda x: 0.5 + (x[:, 0] - 0.3) ** 2 + x[:, 1] ** 2,
                              "iter": lambda x: np.full(len(x), 6.0)})
    assert "iter" in d["skipped_responses"] and set(d["optimum"]["predicted"]) == {"rmse_traj_mm"}


def verification_at_the_optimum(tmp_path, **solved) -> str:
    """An aom design whose fit has its optimum at coded (0.3, -0.4), RMSE_traj 0.5 and iter 20 predicted there,
    and the verification solve of that optimum with the responses `solved` (v.csv, its path)."""
    _, paths = designed(tmp_path)
    fit(tmp_path, paths, {"rmse_traj_mm": lambda x: 0.5 + (x[:, 0] - 0.3) ** 2 + (x[:, 1] + 0.4) ** 2,
                          "iter": lambda x: 20 + 5 * (x[:, 0] - 0.3) ** 2 + 5 * (x[:, 1] + 0.4) ** 2})
    stage.write_verification_design(str(tmp_path / "decision.json"), str(tmp_path / "verify.csv"))
    point = pd.read_csv(tmp_path / "verify.csv")
    assert len(point) == 1 and point["p_Mu"].iloc[0] == 0
    point.assign(**solved).to_csv(tmp_path / "v.csv", index=False)
    return str(tmp_path / "v.csv")


def test_summary_and_verification_rsd(tmp_path):
    solved = verification_at_the_optimum(tmp_path, status="Solve_Succeeded", success=True, wall_s=0.4,
                                         rmse_traj_mm=0.6, iter=20)
    final = stage.summarise([str(tmp_path / "decision.json")], solved, "aom",
                            str(tmp_path / "final.json"), str(tmp_path / "history.csv"), str(tmp_path / "ver.csv"))
    # Eq. 4.15: RSD of (predicted 0.5, solved 0.6) = std([0.5, 0.6], ddof=1) / 0.55
    assert final["rsd_pct"]["rmse_traj_mm"] == pytest.approx(100 * np.std([0.5, 0.6], ddof=1) / 0.55, rel=1e-3)
    assert final["rsd_pct"]["iter"] == pytest.approx(0.0, abs=1e-6)
    assert final["n_solves"] == 10 and final["converged"]
    assert len(pd.read_csv(tmp_path / "history.csv")) == 1


def test_a_verification_agrees_within_ten_percent_or_where_both_meet_the_target(tmp_path):
    """The rmse prediction misses by 12 % RSD: the verification fails without a target, and holds with a 1 mm
    target that prediction (0.5) and solve (0.6) both meet; a target only one of them meets does not help."""
    verification_at_the_optimum(tmp_path, status="Solve_Succeeded", success=True, wall_s=0.4, rmse_traj_mm=0.6,
                                iter=20)
    verdicts = {}
    for name, targets in (("none", None), ("met", {"rmse_traj_mm": 1.0}), ("missed", {"rmse_traj_mm": 0.55})):
        stage.summarise([str(tmp_path / "decision.json")], str(tmp_path / "v.csv"), "aom", str(tmp_path / "f.json"),
                        str(tmp_path / "h.csv"), str(tmp_path / "ver.csv"), targets=targets)
        final, table = Final.read(tmp_path / "f.json"), pd.read_csv(tmp_path / "ver.csv").set_index("response")
        assert final.rsd_pct["rmse_traj_mm"] == pytest.approx(100 * np.std([0.5, 0.6], ddof=1) / 0.55, rel=1e-3)
        assert final.similar == table["similar"].to_dict()
        verdicts[name] = final.verified
    assert verdicts == {"none": False, "met": True, "missed": False}
    assert stage.agreement(0.3, 0.1, 5.0) == (pytest.approx(100 * np.std([0.3, 0.1], ddof=1) / 0.2), True)
    assert stage.agreement(0.3, 0.1, None)[1] is False and stage.agreement(6.0, 0.1, 5.0)[1] is False


def test_the_sharing_responses_are_judged_against_their_targets():
    """Step 2 fits the study's three responses and the four of force sharing, each with the config's target; the
    ratio search's own targets override them."""
    assert stage.responses_of("amm-cr") == (*stage.STUDY_RESPONSES, *SHARING)
    assert stage.responses_of("aom") == ("rmse_traj_mm", "iter")
    cfg = {"desirability": {"responses": {**{r: {} for r in stage.STUDY_RESPONSES},
                                          "antagonist_share_pct": {"target": 5.0},
                                          "residual_muscle_share_pct": {"target": 20.0},
                                          "peak_activation": {"target": 0.6},
                                          "reserve_peak_share_pct": {"target": 10.0}}},
           "ratio": {"targets": {"rmse_traj_mm": 0.1, "iter": None, "rrmse_q_pct": 1.0}}}
    assert stage.response_targets("amm-cr", cfg) == {"rmse_traj_mm": None, "iter": None, "rrmse_q_pct": None,
                                                     "antagonist_share_pct": 5.0, "residual_muscle_share_pct": 20.0,
                                                     "peak_activation": 0.6, "reserve_peak_share_pct": 10.0}
    by_ratio = stage.response_targets("amm-cr", cfg, "ratio")
    assert by_ratio["rmse_traj_mm"] == 0.1 and by_ratio["rrmse_q_pct"] == 1.0 and by_ratio["peak_activation"] == 0.6
    assert stage.response_targets("aom", cfg, "ratio") == {"rmse_traj_mm": 0.1, "iter": None}


def test_a_sharing_response_above_its_target_moves_the_optimum(tmp_path):
    """RMSE_traj = 1 - 0.4 x_pQ falls towards the upper p_Q bound; the antagonist share 5 + 20 (x_pQ + 0.5) rises
    there past its 5 % target. Alone, RMSE_traj puts the optimum at the bound. With the share: d_rmse = 0.4 (1 + x)
    / 1.4 (low 0, high the observed 1.4) and d_share = (35 - share)/30 = 2 (1 - x)/3 above x = -0.5 (1 below), so D²
    ∝ 1 - x² and the optimum is x_pQ = 0, where the share is 15 %: the calibration trades tracking for sharing."""
    _, paths = designed(tmp_path, variant="amm-cr", space={"p_T": (1.0, 1e2), "p_Q": (1e-6, 1e-4),
                                                           "p_Mu": (1e-10, 1e-8)})
    flat = {"iter": lambda x: 20 + 0 * x[:, 0], "rrmse_q_pct": lambda x: 2.0 + 0 * x[:, 0]}
    rmse = {"rmse_traj_mm": lambda x: 1.0 - 0.4 * x[:, 1], **flat}
    cfg = {**CFG, "desirability": {**CFG["desirability"], "responses": {
        **CFG["desirability"]["responses"],
        "antagonist_share_pct": {"low": 0.0, "high": None, "shape": 1.0, "weight": 1.0, "target": 5.0}}}}
    free = fit(tmp_path, paths, rmse, variant="amm-cr", cfg=cfg)
    shared = fit(tmp_path, paths, {**rmse, "antagonist_share_pct": lambda x: 5.0 + 20.0 * (x[:, 1] + 0.5)},
                 variant="amm-cr", cfg=cfg)
    assert free["optimum"]["coded"]["x_pQ"] == pytest.approx(1.0)
    assert "antagonist_share_pct" in free["skipped_responses"]
    assert shared["optimum"]["coded"]["x_pQ"] == pytest.approx(0.0, abs=0.01)
    assert shared["optimum"]["predicted"]["antagonist_share_pct"] == pytest.approx(15.0, abs=0.2)


class StandInOCP:
    """Mu = `mu` whatever p_Mu: p_Mu·Mu = mu·p_Mu."""

    def __init__(self, mu=1.0):
        self.calls, self.mu = [], mu

    def solve(self, weights):
        self.calls.append(weights["p_Mu"])
        return SimpleNamespace(terms={"T": 0.0, "Q": 0.0, "Mu": self.mu}, success=True, status="Solve_Succeeded",
                               iterations=3, wall_s=0.1)


def test_pmu_bound_is_the_first_power_of_ten_reaching_the_torque_term(tmp_path):
    ocp = StandInOCP()
    out = stage.search_pmu_bound(ocp, 6.3e3, 1.6e-5, 2.8e-4, -9, 2, str(tmp_path / "b.csv"), str(tmp_path / "b.json"))
    assert out["p_Mu_upper"] == pytest.approx(1e-3) and out["initial_space"] == pytest.approx([1e-5, 1e-3])
    assert ocp.calls == pytest.approx([10.0 ** e for e in range(-9, -2)])
    # Wen's cost can be negative: the rule compares magnitudes
    negative = stage.search_pmu_bound(StandInOCP(-1.0), 1, 1, 2.8e-4, -9, 2, str(tmp_path / "n.csv"),
                                      str(tmp_path / "n.json"))
    assert negative["p_Mu_upper"] == pytest.approx(1e-3)
    with pytest.raises(ValueError, match="widen rsm.step2.pmu_search"):
        stage.search_pmu_bound(StandInOCP(), 1, 1, 2.8e-4, -9, -5, str(tmp_path / "c.csv"), str(tmp_path / "c.json"))


class FallingMu(StandInOCP):
    """Mu falling as p_Mu rises, as the OCP's does: 3e6 up to 1e-10, then a decade down per decade."""

    def solve(self, weights):
        out = super().solve(weights)
        out.terms["Mu"] = 3.0e6 * min(1.0, 1e-10 / weights["p_Mu"]) ** 0.5
        return out


def test_the_predicted_pmu_bound_search_finds_the_same_bound_in_fewer_solves(tmp_path):
    """From Mu at 1e-12, no exponent below ceil(log10(4.8e-3 / 3e6)) = -8 can reach the threshold: the search
    solves -9 (not reached), then -8, -7, ...: the exhaustive search's bound in 4 solves instead of 6."""
    exhaustive, predicted = FallingMu(), FallingMu()
    a = stage.search_pmu_bound(exhaustive, 1e3, 1e-4, 4.8e-3, -12, 3, str(tmp_path / "a.csv"), str(tmp_path / "a.json"))
    b = stage.search_pmu_bound(predicted, 1e3, 1e-4, 4.8e-3, -12, 3, str(tmp_path / "b.csv"), str(tmp_path / "b.json"),
                               predicted=True)
    assert a["p_Mu_upper"] == b["p_Mu_upper"] == pytest.approx(1e-7)
    assert exhaustive.calls == pytest.approx([10.0 ** e for e in range(-12, -6)])
    assert predicted.calls == pytest.approx([1e-12, 1e-9, 1e-8, 1e-7]) and b["n_solves"] == 4
    table = pd.read_csv(tmp_path / "b.csv")
    assert table["reached"].tolist() == [False, False, False, True]
    # the first exponent reaching it: at most one solve beyond the first (the rule is unchanged)
    quick = StandInOCP()
    c = stage.search_pmu_bound(quick, 1, 1, 2.8e-4, -9, 2, str(tmp_path / "c.csv"), str(tmp_path / "c.json"),
                               predicted=True)
    assert c["p_Mu_upper"] == pytest.approx(1e-3) and quick.calls == pytest.approx([1e-9, 1e-4, 1e-3])


def test_a_prediction_the_solves_contradict_falls_back_to_every_exponent(tmp_path):
    """Mu rising with p_Mu (a local optimum could): 1e-6 reaches the threshold below the predicted -5, so every
    exponent from -11 is solved, and the bound is still the first that reaches it."""
    class RisingMu(StandInOCP):
        def solve(self, weights):
            out = super().solve(weights)
            out.terms["Mu"] = 1.0e3 if weights["p_Mu"] < 1e-10 else 1.0e7
            return out

    ocp = RisingMu()
    out = stage.search_pmu_bound(ocp, 1, 1, 5e-3, -12, 3, str(tmp_path / "r.csv"), str(tmp_path / "r.json"),
                                 predicted=True)
    assert ocp.calls == pytest.approx([1e-12, 1e-6, 1e-11, 1e-10, 1e-9])  # -6 = ceil(log10(5e-3 / 1e3)) - 1
    assert out["p_Mu_upper"] == pytest.approx(1e-9)
    assert pd.read_csv(tmp_path / "r.csv")["p_Mu"].tolist() == pytest.approx([1e-12, 1e-11, 1e-10, 1e-9, 1e-6])


def test_step2_starts_on_step1s_final_space_and_the_bound():
    step1 = SimpleNamespace(space={"p_T": (1e2, 1e4), "p_Q": (1e-6, 1e-4)})  # the step-1 decision's space
    bound = PmuBound(p_T=50.0, p_Q=3e-5, threshold_pQ_Q=4e-4, p_Mu_upper=1e-7, initial_space=(1e-9, 1e-7), n_solves=3)
    space = stage.first_space("amm-cr", CFG, step1, bound)
    assert space == {"p_T": (1e2, 1e4), "p_Q": (1e-6, 1e-4), "p_Mu": pytest.approx((1e-9, 1e-7))}
    assert stage.first_space("aom", CFG, None, None) == {"p_T": (1.0, 1e2), "p_Q": (1e-6, 1e-4)}


def test_log10_coding_samples_every_decade_evenly(tmp_path):
    space = {"p_T": (1e2, 1e4), "p_Q": (1e-6, 1e-4)}
    paths = {k: str(tmp_path / f"{k}.{ext}") for k, ext in (("full", "csv"), ("ocp", "csv"), ("space", "json"))}
    table = stage.write_design(space, "fcd", 5, "aom", paths["full"], paths["ocp"], paths["space"], {}, "log10")
    centre = table[table["type"] == "center"].iloc[0]
    assert centre["p_T"] == pytest.approx(1e3) and centre["p_Q"] == pytest.approx(1e-5)
    assert doe.actual_to_coded(1e3, 1e2, 1e4, coding="log10") == pytest.approx(0.0)
    assert doe.code_to_actual(0.5, 1e2, 1e4, coding="log10") == pytest.approx(10 ** 3.5)


def test_final_iteration_beside_the_study(tmp_path):
    """Every run, coefficient and R² of ours beside the study's; runs matched by coded point (Table 4.1's runs
    5-8 are printed in another order than the study's regression used)."""
    _, paths = designed(tmp_path)
    fit(tmp_path, paths, {"rmse_traj_mm": lambda x: 0.5 + (x[:, 0] - 0.3) ** 2 + (x[:, 1] + 0.4) ** 2,
                          "iter": lambda x: 20 + 5 * (x[:, 0] - 0.3) ** 2 + 5 * (x[:, 1] + 0.4) ** 2})
    out = {k: str(tmp_path / f"{k}.csv") for k in ("design", "coefficients", "r2")}
    stage.final_beside_thesis("aom", str(tmp_path / "fit"), out["design"], out["coefficients"], out["r2"])
    design = pd.read_csv(out["design"])
    assert len(design) == 13 and design["thesis_iter"].notna().all()
    run5 = design[(design["x_pT"] == -1) & (design["x_pQ"] == 0)].iloc[0]
    assert run5["thesis_run"] == 6 and run5["thesis_iter"] == 309  # relabelled: (x_pT, x_pQ) = (-1, 0)
    coefficients = pd.read_csv(out["coefficients"], dtype={"thesis_estimate": str})
    assert len(coefficients) == 12 and coefficients["thesis_estimate"].notna().all()
    assert coefficients.set_index(["response", "term"]).loc[("iter", "x_pT"), "thesis_estimate"] == "-1.1e2"
    r2 = pd.read_csv(out["r2"]).set_index("response")
    assert r2.loc["iter", "thesis_r2_pct"] == 98.1 and r2.loc["rmse_traj_mm", "r2_pct"] == pytest.approx(100.0)


def test_one_iteration_on_the_studys_final_forster_design_lands_on_its_optimum(tmp_path):
    """The stage fed the study's own responses (Table 4.8) decides what the study decided: the optimum inside
    the space, search converged, coded (0.56, -0.02, 0.06) with D = 0.96 (section 4.2.2.2), p_T = 7.8e3 as
    Table 4.13. (Table 4.13's p_Q and p_Mu for Forster do not decode from those coded values: tests/rsm/test_doe.py.)"""
    space = {"p_T": (1e2, 1e4), "p_Q": (1e-6, 1e-4), "p_Mu": (1e-5, 1e-3)}
    paths = {k: str(tmp_path / f"{k}.{ext}") for k, ext in (("full", "csv"), ("ocp", "csv"), ("space", "json"))}
    table = stage.write_design(space, "fcd", 5, "amm-fo", paths["full"], paths["ocp"], paths["space"], {})
    study = thesis.final_design("amm-fo").set_index("run")
    to_solve = pd.read_csv(paths["ocp"])
    coded = table.set_index("point_id").loc[to_solve["point_id"], ["x_pT", "x_pQ", "x_pMu"]].to_numpy()
    np.testing.assert_array_equal(coded, study.loc[to_solve["point_id"], ["x_pT", "x_pQ", "x_pMu"]].to_numpy())
    responses = to_solve.assign(status="Solve_Succeeded", success=True, wall_s=1.0, T=1.0, Q=1.0, Mu=1.0,
                                objective=1.0, **dict.fromkeys(SHARING, 1.0),  # alike everywhere: left out
                                **{r: study.loc[to_solve["point_id"], r].to_numpy() for r in stage.STUDY_RESPONSES})
    responses.to_csv(tmp_path / "responses.csv", index=False)
    observed = {**CFG, "desirability": {**CFG["desirability"], "responses": {
        r: {"low": None, "high": None, "shape": 1.0, "weight": 1.0} for r in stage.MUSCLE_RESPONSES}}}
    d = stage.fit_iteration(paths["full"], str(tmp_path / "responses.csv"), paths["space"], "amm-fo", 0, observed,
                            str(tmp_path / "fit"), str(tmp_path / "decision.json"))
    assert d["converged"] and all("kept" in why for why in d["reasons"].values())
    assert d["optimum"]["desirability"] == pytest.approx(0.96, abs=0.01)
    assert [d["optimum"]["coded"][f] for f in ("x_pT", "x_pQ", "x_pMu")] == pytest.approx([0.56, -0.02, 0.06],
                                                                                         abs=0.015)
    assert float(f"{d['optimum']['actual']['p_T']:.2g}") == 7.8e3


def test_a_failed_verification_is_recorded_not_compared(tmp_path):
    verification_at_the_optimum(tmp_path, status="Restoration_Failed", success=False, wall_s=9.0, rmse_traj_mm=5.0,
                                iter=3000)
    final = stage.summarise([str(tmp_path / "decision.json")], str(tmp_path / "v.csv"), "aom",
                            str(tmp_path / "final.json"), str(tmp_path / "history.csv"), str(tmp_path / "ver.csv"))
    assert final["verification"] == {"status": "Restoration_Failed", "success": False, "wall_s": 9.0}
    assert final["rsd_pct"] == {} and pd.read_csv(tmp_path / "ver.csv").empty


def test_box_behnken_with_a_failed_solve_is_fitted_without_it(tmp_path):
    """One failed solve of 13: named in the note, left out, and the other twelve still fit the quadratic; a failed
    centre point as well as the edge points of one factor leave it undetermined: named, not fitted."""
    space = {"p_T": (1e2, 1e4), "p_Q": (1e-6, 1e-4), "p_Mu": (1e-9, 1e-7)}
    paths = {k: str(tmp_path / f"{k}.{ext}") for k, ext in (("full", "csv"), ("ocp", "csv"), ("space", "json"))}
    full = stage.write_design(space, "bbd", 5, "amm-cr", paths["full"], paths["ocp"], paths["space"], {})
    optimum = Optimum(coded={"x_pT": 0.0, "x_pQ": 0.0, "x_pMu": 0.0}, actual={"p_T": 5e3, "p_Q": 5e-5, "p_Mu": 5e-8},
                      desirability=0.9, predicted={"iter": 20.0}, at_bound={"x_pT": None, "x_pQ": None, "x_pMu": None},
                      space_min_desirability=0.1)
    Final(variant="amm-cr", iterations=1, converged=True, reason="converged", final_space=space, optimum=optimum,
          lowest_pQ_Q=1e-3, n_solves=15, solve_wall_s=10.0).write(tmp_path / "final.json")
    responses = {r: (lambda x: 1 + x[:, 0] ** 2 + 0.5 * x[:, 1] - x[:, 2] ** 2) for r in stage.MUSCLE_RESPONSES}

    def compare(fail, name):
        solved(paths["ocp"], responses, fail=fail).to_csv(tmp_path / "responses.csv", index=False)
        return stage.compare_designs(paths["full"], str(tmp_path / "responses.csv"), str(tmp_path / "final.json"),
                                     "amm-cr", CFG, str(tmp_path / name), str(tmp_path / f"{name}.csv")
                                     ).set_index("design")

    df = compare((4,), "one")
    assert "point 4 (Maximum_Iterations_Exceeded)" in df.loc["bbd", "note"]
    assert "excluded from the fit" in df.loc["bbd", "note"] and df.loc["bbd", "desirability"] > 0
    assert df.loc["fcd", "desirability"] == 0.9
    # every point with x_pMu = +1 gone (and the centre): x_pMu's square and its linear term coincide
    upper = full.loc[full["x_pMu"] == 1, "point_id"].astype(int).tolist()
    df = compare(tuple(upper), "many")
    assert "not fitted" in df.loc["bbd", "note"] and pd.isna(df.loc["bbd", "desirability"])
    assert not (tmp_path / "many" / "coefficients.csv").exists()
