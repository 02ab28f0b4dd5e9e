"""The ratio parametrisation of the weight calibration (exomuscle.rsm.ratio; beyond the study).

Its coding (log10 of the weights' ratios to a fixed p_T, coded linearly by Eq. 4.10), its designs, responses
modelled on a log scale, and whole iterations of the stage on responses that follow known power laws of the
ratio, as the OCP's do: the log-scale models follow them exactly where the linear-scale ones cannot, and the
optimum is found where it is.
"""
import json
import math

import numpy as np
import pandas as pd
import pytest
from exomuscle.muscles.sharing import RESPONSES as SHARING
from exomuscle.rsm import doe, ratio, stage
from exomuscle.rsm import surface as rsm
from exomuscle.rsm.contracts import Decision, Final, Optimum, Space

P_T = 1.0e3
DESIRABILITY = {"threshold": 0.9, "scope": "space",
                "responses": {r: {"low": 0.0, "high": None, "shape": 1.0, "weight": 1.0}
                              for r in stage.MUSCLE_RESPONSES}}
SCALES = {"rmse_traj_mm": "log10", "iter": "linear", "rrmse_q_pct": "log10"}
NO_TARGETS = {"rmse_traj_mm": None, "iter": None, "rrmse_q_pct": None}
CFG = {"n_center": 5, "max_iterations": 4, "desirability": DESIRABILITY,
       "ratio": {"p_T": P_T, "r_Q": [-8.0, -4.0], "levels": 5, "scales": SCALES, "targets": NO_TARGETS,
                 "limits": {"r_Q": [-20.0, 10.0], "r_Mu": [-30.0, 10.0]}, "narrow_to_decades": None}}


# --- the coding --------------------------------------------------------------------------------------------
def test_ratios_to_weights_and_back():
    w = ratio.weights({"r_Q": -6.0, "r_Mu": -11.0}, P_T)
    assert w == pytest.approx({"p_T": 1e3, "p_Q": 1e-3, "p_Mu": 1e-8})
    assert ratio.ratios(w) == pytest.approx({"r_Q": -6.0, "r_Mu": -11.0})
    arm_only = ratio.weights({"r_Q": -7.5}, 6.3e3)
    assert arm_only["p_Mu"] == 0.0 and arm_only["p_Q"] / arm_only["p_T"] == pytest.approx(10 ** -7.5)
    assert ratio.ratios(arm_only) == pytest.approx({"r_Q": -7.5})  # no muscle term, no r_Mu
    many = ratio.weights({"r_Q": np.array([-8.0, -4.0])}, P_T)
    assert many["p_Q"] == pytest.approx([1e-5, 1e-1])
    with pytest.raises(ValueError, match="p_T must be positive"):
        ratio.weights({"r_Q": -6.0}, 0.0)
    with pytest.raises(ValueError, match="r_Q and optionally r_Mu"):
        ratio.weights({"r_T": -6.0}, P_T)


def test_eq_4_10_on_a_ratio_samples_it_evenly_per_decade():
    """The coded centre of r_Q in [-8, -4] is a ratio of 1e-6 (the linear coding of p_Q would put the centre of
    [1e-5, 1e-1] at 5e-2), and the quarter points are whole decades."""
    r = doe.code_to_actual(np.array([-1.0, -0.5, 0.0, 0.5, 1.0]), -8.0, -4.0)
    assert r == pytest.approx([-8, -7, -6, -5, -4])
    assert ratio.weights({"r_Q": r[2]}, P_T)["p_Q"] == pytest.approx(1e-3)


def test_one_factor_design_has_levels_and_replicated_centre_points():
    d = doe.line(5, 3)
    assert d["x1"].tolist() == [-1.0, -0.5, 0.5, 1.0, 0.0, 0.0, 0.0]
    assert d["type"].tolist() == ["level"] * 4 + ["center"] * 3
    assert len(doe.line(7, 1)) == 7
    for bad in (3, 4, 6):
        with pytest.raises(ValueError, match="odd number of levels >= 5"):
            doe.line(bad, 1)
    with pytest.raises(ValueError, match="exactly one factor"):
        doe.design_table("line", {"p_T": (1, 2), "p_Q": (1, 2)}, required=())


def test_ratio_designs_and_their_weights(tmp_path):
    step1 = ratio.design_table("aom", {"r_Q": (-8.0, -4.0)}, 5, P_T, 5)
    assert list(step1.columns) == ["point_id", "run", "type", "x_rQ", "r_Q", "p_T", "p_Q", "p_Mu", "replicate_of"]
    assert step1["r_Q"].tolist() == [-8, -7, -5, -4, -6, -6, -6, -6, -6]
    assert (step1["p_T"] == P_T).all() and (step1["p_Mu"] == 0).all()
    assert np.log10(step1["p_Q"] / step1["p_T"]).to_numpy() == pytest.approx(step1["r_Q"].to_numpy())
    assert step1["replicate_of"].notna().sum() == 4
    step2 = ratio.design_table("amm-cr", {"r_Q": (-8.0, -4.0), "r_Mu": (-12.0, -10.0)}, 5, P_T, 5)
    assert len(step2) == 13 and list(step2.columns[3:7]) == ["x_rQ", "x_rMu", "r_Q", "r_Mu"]
    assert np.log10(step2["p_Mu"] / step2["p_T"]).to_numpy() == pytest.approx(step2["r_Mu"].to_numpy())
    assert stage.ocp_design("ratio", "it2") == "rsm-ratio-it2" and stage.ocp_design("weights", "verify") == "rsm-verify"
    # what the OCP solves: the weights only
    paths = {k: str(tmp_path / f"{k}.{e}") for k, e in (("full", "csv"), ("ocp", "csv"), ("space", "json"))}
    stage.write_design({"r_Q": (-8.0, -4.0)}, "line", 5, "aom", paths["full"], paths["ocp"], paths["space"],
                       {"from": "initial space", "iteration": 0}, ratio_cfg=CFG["ratio"])
    assert list(pd.read_csv(paths["ocp"]).columns) == ["point_id", "p_T", "p_Q", "p_Mu"]
    space = Space.read(paths["space"])
    assert (space.parametrisation, space.kind, space.fixed, space.levels) == ("ratio", "line", {"p_T": P_T}, 5)


def test_step_two_starts_on_step_one_and_the_decades_below_the_bound():
    space = ratio.first_space("amm-cr", {"p_T": P_T}, {"r_Q": (-9.0, -5.0)}, 1e-7)
    assert space["r_Q"] == (-9.0, -5.0) and space["r_Mu"] == pytest.approx((-12.0, -10.0))
    assert ratio.first_space("aom", CFG["ratio"], None, None) == {"r_Q": (-8.0, -4.0)}
    with pytest.raises(ValueError, match="step 1's last decision and the p_Mu bound"):
        ratio.first_space("amm-cr", {"p_T": P_T}, None, 1e-7)


# --- responses on a log scale ------------------------------------------------------------------------------
@pytest.fixture
def no_figures(monkeypatch):
    """The figures cost most of an iteration's time here; one test draws them, the others need their numbers."""
    monkeypatch.setattr(rsm, "plot_residuals", lambda fits, path: None)
    monkeypatch.setattr(rsm, "plot_profiles", lambda fits, optimum, path: None)


def power_law(r):
    """RMSE_traj as the OCP's grows: about the square root... here 0.6 decades per decade of p_Q/p_T."""
    return 0.95 * 10.0 ** (0.6 * (np.asarray(r) + 6.0))


def test_a_power_law_is_exact_on_the_log_scale_and_not_on_its_own():
    table = ratio.design_table("aom", {"r_Q": (-8.0, -4.0)}, 5, P_T, 5)
    table["rmse_traj_mm"] = power_law(table["r_Q"])
    logged = rsm.fit_log10(table, ["x_rQ"], "rmse_traj_mm")
    assert logged.r2 == pytest.approx(1.0) and logged.model.response == "log10(rmse_traj_mm)"
    coef = logged.model.coefficients().set_index("term")["estimate"]
    assert coef["x_rQ"] == pytest.approx(0.6 * 2) and coef["x_rQ^2"] == pytest.approx(0, abs=1e-12)
    between = np.array([[-0.75], [-0.25], [0.6]])  # points between the levels
    truth = power_law(doe.code_to_actual(between[:, 0], -8.0, -4.0))
    assert logged.predict(between) == pytest.approx(truth, rel=1e-9)
    linear = rsm.fit_quadratic(table, ["x_rQ"], "rmse_traj_mm")
    assert np.max(np.abs(rsm.rsd(linear.predict(between), truth))) > 10  # the quadratic cannot follow it
    evidence = rsm.log_scale_evidence(table, ["x_rQ"], "rmse_traj_mm")
    assert evidence["prefers_log"] and evidence["ss_log_scaled"] < 1e-12 < evidence["ss_linear"]
    table["flat"] = 3.0 + table["x_rQ"]  # linear in the factor: the residuals prefer its own scale
    assert not rsm.log_scale_evidence(table, ["x_rQ"], "flat")["prefers_log"]
    table.loc[0, "flat"] = 0.0
    assert rsm.log_scale_evidence(table, ["x_rQ"], "flat")["ss_log_scaled"] is None
    with pytest.raises(ValueError, match="values <= 0"):
        rsm.fit_log10(table, ["x_rQ"], "flat")


def test_log_scale_fits_write_their_tables_on_that_scale(tmp_path, no_figures):
    table = ratio.design_table("aom", {"r_Q": (-8.0, -4.0)}, 5, P_T, 5)
    table["rmse_traj_mm"] = power_law(table["r_Q"])
    table["iter"] = 5.0 + 10 * (table["x_rQ"] + 1) ** 2
    fits = rsm.fit_responses(table, ["x_rQ"], ["rmse_traj_mm", "iter"], {"rmse_traj_mm": "log10"})
    assert isinstance(fits["rmse_traj_mm"], rsm.Log10Fit) and isinstance(fits["iter"], rsm.QuadraticFit)
    rsm.write_fit(fits, tmp_path)
    assert set(pd.read_csv(tmp_path / "coefficients.csv")["response"]) == {"log10(rmse_traj_mm)", "iter"}
    assert set(json.loads((tmp_path / "fit.json").read_text())) == {"log10(rmse_traj_mm)", "iter"}
    reduced = rsm.reduce_model(fits["rmse_traj_mm"])
    assert isinstance(reduced, rsm.Log10Fit) and "x_rQ^2" not in reduced.model.names
    with pytest.raises(ValueError, match="response scales"):
        rsm.fit_responses(table, ["x_rQ"], ["iter"], {"iter": "sqrt"})


# --- whole iterations of the stage ---------------------------------------------------------------------------
def ratio_iteration(tmp_path, variant, space, responses, cfg=CFG, iteration=0):
    """Design, 'solve' with functions of the ratios (r_Q, r_Mu), fit: the decision."""
    paths = {k: str(tmp_path / f"{k}.{e}") for k, e in (("full", "csv"), ("ocp", "csv"), ("space", "json"))}
    kind = ratio.design_kind(variant)
    table = stage.write_design(space, kind, cfg["n_center"], variant, paths["full"], paths["ocp"], paths["space"],
                               {"from": "initial space", "iteration": iteration}, ratio_cfg=cfg["ratio"])
    solved = table[table["replicate_of"].isna()]
    r = {f: solved[f].to_numpy() for f in ratio.factors_of(variant)}
    out = solved[["point_id", "p_T", "p_Q", "p_Mu"]].assign(
        status="Solve_Succeeded", success=True, wall_s=0.5, T=1.0, Q=np.linspace(1, 2, len(solved)), Mu=0.0,
        objective=1.0, **{"rrmse_q_pct": np.nan, **dict.fromkeys(SHARING, 1.0), **{name: fn(r) for name, fn in responses.items()}})
    out.to_csv(tmp_path / "responses.csv", index=False)
    return stage.fit_iteration(paths["full"], str(tmp_path / "responses.csv"), paths["space"], variant, iteration,
                               cfg, str(tmp_path / "fit"), str(tmp_path / "decision.json"))


def test_a_power_law_falling_with_the_ratio_moves_the_space_one_decade_down(tmp_path):
    d = ratio_iteration(tmp_path, "aom", {"r_Q": (-8.0, -4.0)},
                        {"rmse_traj_mm": lambda r: power_law(r["r_Q"]),
                         "iter": lambda r: 5.0 + 2.0 * (r["r_Q"] + 8.0)})
    assert not d["converged"] and d["next_space"]["r_Q"] == pytest.approx([-9.0, -5.0])
    assert "shifted by -1" in d["reasons"]["r_Q"]
    assert d["scales"] == {"rmse_traj_mm": "log10", "iter": "linear"}
    assert d["optimum"]["actual"]["r_Q"] == pytest.approx(-8.0)
    assert d["optimum"]["weights"] == pytest.approx({"p_T": P_T, "p_Q": 1e-5, "p_Mu": 0.0})
    # at the optimum the log-scale model predicts the power law itself
    assert d["optimum"]["predicted"]["rmse_traj_mm"] == pytest.approx(power_law(-8.0), rel=1e-9)
    scales = pd.read_csv(tmp_path / "fit" / "scales.csv").set_index("response")
    assert scales.loc["rmse_traj_mm", "residuals_prefer_log"] and scales.loc["iter", "scale"] == "linear"
    assert (tmp_path / "fit" / "residuals.png").exists()


# Power laws of the ratio pulling both ways: RMSE_traj rises with p_Q/p_T as the OCP's does, and a second response
# falls with it, so that the overall desirability has its optimum inside the space. On the log scale both are
# exactly linear in r_Q: the fits are the truth, and the optimum found must be the truth's.
def falling(r):
    return 30.0 * 10.0 ** (-0.5 * (np.asarray(r) + 6.0))


def true_optimum(fns, bounds, n=400001):
    """The overall desirability of the true responses (low 0, high their largest value over the design's levels,
    as resolved from the design), maximised on a fine grid."""
    grid = np.linspace(*bounds, n)
    levels = np.linspace(*bounds, 5)
    d = [np.clip(1 - fn(grid) / fn(levels).max(), 0, 1) for fn in fns]
    return grid[np.argmax(np.sqrt(d[0] * d[1]))]


def test_the_optimum_of_power_laws_is_recovered_and_verifies(tmp_path, no_figures):
    responses = {"rmse_traj_mm": lambda r: power_law(r["r_Q"]), "iter": lambda r: falling(r["r_Q"])}
    cfg = dict(CFG, ratio=dict(CFG["ratio"], scales={"rmse_traj_mm": "log10", "iter": "log10"}))
    d = ratio_iteration(tmp_path, "aom", {"r_Q": (-8.0, -4.0)}, responses, cfg=cfg)
    assert d["converged"] and d["final"]
    r_opt, r_true = d["optimum"]["actual"]["r_Q"], true_optimum((power_law, falling), (-8.0, -4.0))
    assert -8.0 < r_true < -4.0 and r_opt == pytest.approx(r_true, abs=1e-4)
    assert d["optimum"]["weights"]["p_Q"] == pytest.approx(P_T * 10 ** r_opt)
    # what the verification solve would give there, against the prediction (Eq. 4.15)
    assert abs(rsm.rsd(d["optimum"]["predicted"]["rmse_traj_mm"], power_law(r_opt))) < 1e-6
    assert abs(rsm.rsd(d["optimum"]["predicted"]["iter"], falling(r_opt))) < 1e-6
    # the same responses modelled on their own scale: the quadratics mispredict them at their optimum
    linear = dict(CFG, ratio=dict(CFG["ratio"], scales={"rmse_traj_mm": "linear", "iter": "linear"}))
    d_lin = ratio_iteration(tmp_path / "lin", "aom", {"r_Q": (-8.0, -4.0)}, responses, cfg=linear)
    r_lin = d_lin["optimum"]["actual"]["r_Q"]
    off = [abs(rsm.rsd(d_lin["optimum"]["predicted"][k], fn(r_lin)))
           for k, fn in (("rmse_traj_mm", power_law), ("iter", falling))]
    assert max(off) > 5  # 6.5 % and 7.0 %, against below 1e-6 % on the log scale


# --- when to stop: targets and limits ------------------------------------------------------------------------
def test_a_target_caps_the_desirability_and_a_met_response_is_desirable_everywhere():
    capped = rsm.Desirability(target=0.1).resolved(np.array([0.05, 0.2, 0.5]))
    assert (capped.low, capped.high) == (0.1, 0.5) and not capped.met
    np.testing.assert_allclose(capped([0.01, 0.1, 0.3, 0.5, 0.9]), [1.0, 1.0, 0.5, 0.0, 0.0])
    unreached = rsm.Desirability(target=0.01).resolved(np.array([0.05, 0.2]))
    assert (unreached.low, unreached.high) == (0.05, 0.2)  # as without a target: the best run has d = 1
    met = rsm.Desirability(target=1.0).resolved(np.array([0.05, 0.2]))
    assert met.met and np.all(met([0.0, 0.5, 7.0]) == 1.0)
    with pytest.raises(ValueError, match="goal 'min'"):
        rsm.Desirability(target=1.0, goal="max").resolved(np.array([0.05, 0.2]))


def test_an_indifference_is_a_target_above_the_best_run():
    """Iterations 15-21 over a design: within 20 % of the fewest (18) every run is as good as the best."""
    table = pd.DataFrame({"iter": [15.0, 16.0, 18.0, 19.0, 21.0], "rmse_traj_mm": [0.05, 0.2, 0.3, 0.4, 0.5]})
    cfg = {"responses": {r: {"low": None, "high": None, "shape": 1.0, "weight": 1.0} for r in table}}
    specs, _ = stage.desirability_specs(table, ("iter", "rmse_traj_mm"), cfg, None, {"iter": 20.0})
    assert (specs["iter"].low, specs["iter"].high, specs["iter"].target) == (18.0, 21.0, 18.0)
    np.testing.assert_allclose(specs["iter"](table["iter"]), [1.0, 1.0, 1.0, 2 / 3, 0.0])
    assert (specs["rmse_traj_mm"].low, specs["rmse_traj_mm"].high) == (0.05, 0.5)  # no band: its observed range
    specs, _ = stage.desirability_specs(table, ("iter",), cfg, {"iter": 20.0}, {"iter": 20.0})
    assert specs["iter"].target == 20.0  # the larger of a target and the band
    specs, _ = stage.desirability_specs(table, ("iter",), cfg, None, {"iter": 50.0})
    assert specs["iter"].met  # 22.5: every run within it


def with_targets(**targets):
    return dict(CFG, ratio=dict(CFG["ratio"], targets={**NO_TARGETS, **targets}))


def test_a_response_that_meets_its_target_everywhere_stops_the_search(tmp_path, no_figures):
    """RMSE_traj keeps falling with the ratio (power_law: 2.4e-4 to 0.06 mm over [-12, -8]): without a target the
    space moves down a decade; with a target of 0.1 mm every run meets it, D = 1 everywhere, and it converges."""
    space, responses = {"r_Q": (-12.0, -8.0)}, {"rmse_traj_mm": lambda r: power_law(r["r_Q"]),
                                                 "iter": lambda r: np.full(len(r["r_Q"]), 5.0)}
    moving = ratio_iteration(tmp_path / "without", "aom", space, responses)
    assert moving["next_space"]["r_Q"] == pytest.approx([-13.0, -9.0])
    d = ratio_iteration(tmp_path / "with", "aom", space, responses, cfg=with_targets(rmse_traj_mm=0.1))
    assert d["converged"] and d["final"] and d["next_space"] is None
    assert "rmse_traj_mm meets its target (0.1) at every run" in d["reason"]
    assert d["optimum"]["actual"]["r_Q"] == pytest.approx(-10.0)  # D = 1 everywhere: the point nearest the centre
    assert d["skipped_responses"] == {"iter": "iter is 5 at every run: not fitted, left out of the desirability"}


def test_a_target_moves_the_optimum_to_where_the_response_is_good_enough(tmp_path, no_figures):
    """RMSE_traj rising with the ratio against a response falling with it: with RMSE_traj's desirability capped at
    0.1 mm (reached at r_Q = -7.63), the optimum is the capped desirabilities' true optimum."""
    responses = {"rmse_traj_mm": lambda r: power_law(r["r_Q"]), "iter": lambda r: falling(r["r_Q"])}
    cfg = with_targets(rmse_traj_mm=0.1)
    cfg["ratio"]["scales"] = {"rmse_traj_mm": "log10", "iter": "log10"}
    d = ratio_iteration(tmp_path, "aom", {"r_Q": (-8.0, -4.0)}, responses, cfg=cfg)
    grid, levels = np.linspace(-8.0, -4.0, 400001), np.linspace(-8.0, -4.0, 5)
    rmse, other = power_law(grid), falling(grid)
    d_rmse = np.clip((power_law(levels).max() - rmse) / (power_law(levels).max() - 0.1), 0, 1)
    d_other = np.clip(1 - other / falling(levels).max(), 0, 1)
    r_true = grid[np.argmax(np.sqrt(d_rmse * d_other))]
    r_target = -6.0 + math.log10(0.1 / 0.95) / 0.6
    assert r_target < r_true and d["optimum"]["actual"]["r_Q"] == pytest.approx(r_true, abs=1e-4)
    assert d["converged"]


def test_the_space_narrows_around_an_inside_optimum_down_to_its_width():
    space = {"r_Q": (-8.0, -4.0), "r_Mu": (-13.0, -11.0)}
    new, why = ratio.narrowed(space, {"r_Q": -7.3, "r_Mu": -11.1}, 1.0)
    assert new == {"r_Q": (-8.0, -6.0), "r_Mu": (-12.0, -11.0)}  # halved, centred, kept inside the old bounds
    assert set(why) == {"r_Q", "r_Mu"} and "narrowed to [-8, -6]" in why["r_Q"]
    # on a 5-level line over [-8, -6] (step 0.5) the centre moves to the nearest quarter decade: -7.25
    new, _ = ratio.narrowed(new, {"r_Q": -7.3, "r_Mu": -11.1}, 1.0, levels=5)
    assert new == {"r_Q": (-7.75, -6.75), "r_Mu": (-12.0, -11.0)}
    assert ratio.narrowed(new, {"r_Q": -7.3, "r_Mu": -11.1}, 1.0) == (new, {})  # every factor one decade wide
    assert ratio.narrowed(space, {"r_Q": -7.3, "r_Mu": -11.1}, None) == (space, {})


def test_an_inside_optimum_narrows_the_next_space_instead_of_converging(tmp_path, no_figures):
    responses = {"rmse_traj_mm": lambda r: power_law(r["r_Q"]), "iter": lambda r: falling(r["r_Q"])}
    cfg = dict(CFG, ratio=dict(CFG["ratio"], scales={"rmse_traj_mm": "log10", "iter": "log10"}, narrow_to_decades=1.0))
    d = ratio_iteration(tmp_path, "aom", {"r_Q": (-8.0, -4.0)}, responses, cfg=cfg)
    r_opt = d["optimum"]["actual"]["r_Q"]
    assert not d["converged"] and not d["final"] and "narrows around it" in d["reason"]
    assert d["confirm_next"] and "checks its prediction" in d["reason"]  # one solve at the optimum comes first
    low, high = d["next_space"]["r_Q"]
    assert high - low == pytest.approx(2.0) and low <= r_opt <= high and -8.0 <= low and high <= -4.0


# --- points solved once: reuse across iterations and the space searched twice ---------------------------------
def solve_search_iteration(tmp_path, variant, space, responses, cfg, iteration, earlier_fits=(), earlier=(),
                           fail=()):
    """One iteration as the workflow runs it: a design that takes the points earlier iterations solved
    (their fit/design_responses.csv), fake solves of the rest (functions of the ratios; the weights in `fail`
    do not converge), the fit. Returns the design table and the decision."""
    it = tmp_path / f"it{iteration}"
    it.mkdir()
    paths = {k: str(it / f"{k}.{e}") for k, e in (("design", "csv"), ("ocp", "csv"), ("space", "json"),
                                                   ("reused", "csv"))}
    before = stage.earlier_solves([str(f / "design_responses.csv") for f in earlier_fits])
    table = stage.write_design(space, ratio.design_kind(variant), cfg["n_center"], variant, paths["design"],
                               paths["ocp"], paths["space"], {"iteration": iteration}, ratio_cfg=cfg["ratio"],
                               solved_before=before, reused_csv=paths["reused"])
    todo = pd.read_csv(paths["ocp"]).merge(table[["point_id", *ratio.factors_of(variant)]], on="point_id")
    r = {f: todo[f].to_numpy() for f in ratio.factors_of(variant)}
    ok = ~np.isin(todo["point_id"], [p for p in fail])
    out = todo[["point_id", "p_T", "p_Q", "p_Mu"]].assign(
        status=np.where(ok, "Solve_Succeeded", "Maximum_Iterations_Exceeded"), success=ok, wall_s=0.5, T=1.0,
        Q=1.0 + np.arange(len(todo)), Mu=0.0, objective=1.0,
        **{"rrmse_q_pct": np.nan, **dict.fromkeys(SHARING, 1.0), **{name: fn(r) for name, fn in responses.items()}})
    out.to_csv(it / "responses.csv", index=False)
    decision = stage.fit_iteration(paths["design"], str(it / "responses.csv"), paths["space"], variant, iteration,
                                   cfg, str(it / "fit"), str(it / "decision.json"), reused_csv=paths["reused"],
                                   earlier_spaces=[dict(s) for s in earlier])
    return table, decision


def confirm_search_iteration(tmp_path, variant, previous, responses, cfg, iteration, earlier_fits=(), fail=False):
    """The confirmation iteration as the workflow runs it: the previous decision's optimum alone (taken from an
    earlier solve at the same ratios), its fake solve, the check. Returns the design table and the decision."""
    it = tmp_path / f"it{iteration}"
    it.mkdir()
    paths = {k: str(it / f"{k}.{e}") for k, e in (("design", "csv"), ("ocp", "csv"), ("space", "json"),
                                                   ("reused", "csv"))}
    before = stage.earlier_solves([str(f / "design_responses.csv") for f in earlier_fits])
    decision = Decision.read(previous)
    table = stage.write_confirmation_design(decision, variant, paths["design"], paths["ocp"], paths["space"],
                                            {"iteration": iteration}, cfg["ratio"], before, paths["reused"])
    todo = pd.read_csv(paths["ocp"]).merge(table[["point_id", *ratio.factors_of(variant)]], on="point_id")
    r = {f: todo[f].to_numpy() for f in ratio.factors_of(variant)}
    todo[["point_id", "p_T", "p_Q", "p_Mu"]].assign(
        status="Maximum_Iterations_Exceeded" if fail else "Solve_Succeeded", success=not fail, wall_s=0.5, T=1.0,
        Q=1.0, Mu=0.0, objective=1.0, **{"rrmse_q_pct": np.nan, **dict.fromkeys(SHARING, 1.0), **{name: fn(r) for name, fn in responses.items()}}
    ).to_csv(it / "responses.csv", index=False)
    out = stage.fit_iteration(paths["design"], str(it / "responses.csv"), paths["space"], variant, iteration, cfg,
                              str(it / "fit"), str(it / "decision.json"), reused_csv=paths["reused"],
                              earlier_spaces=[dict(decision.space)], previous=decision)
    return table, out


def test_an_inside_optimum_that_its_solve_confirms_ends_the_search_verified(tmp_path, no_figures):
    """Power laws are exact on the log scale: the prediction at the inside optimum holds, so the space does not
    narrow, and that one solve is the verification (no other is counted)."""
    responses = {"rmse_traj_mm": lambda r: power_law(r["r_Q"]), "iter": lambda r: falling(r["r_Q"])}
    cfg = dict(CFG, ratio=dict(CFG["ratio"], scales={"rmse_traj_mm": "log10", "iter": "log10"},
                               narrow_to_decades=1.0))
    _, d0 = solve_search_iteration(tmp_path, "aom", {"r_Q": (-8.0, -4.0)}, responses, cfg, 0)
    assert d0["confirm_next"] and not d0["final"]
    table, d1 = confirm_search_iteration(tmp_path, "aom", tmp_path / "it0" / "decision.json", responses, cfg, 1,
                                         [tmp_path / "it0" / "fit"])
    r_opt = d0["optimum"]["actual"]["r_Q"]
    assert len(table) == 1 and table["r_Q"].iloc[0] == pytest.approx(r_opt)
    assert table["p_Q"].iloc[0] == pytest.approx(P_T * 10 ** r_opt)
    assert d1["kind"] == stage.CONFIRM and d1["final"] and d1["converged"] and d1["next_space"] is None
    assert (d1["n_solved"], d1["n_reused"]) == (1, 0) and "prediction holds" in d1["reason"]
    assert set(d1["rsd_pct"]) == {"rmse_traj_mm", "iter"} and max(d1["rsd_pct"].values()) < 1e-6
    assert d1["optimum"] == d0["optimum"] and d1["space"] == d0["space"]
    summary = stage.summarise([str(tmp_path / f"it{i}" / "decision.json") for i in range(2)], None, "aom",
                              str(tmp_path / "final.json"), str(tmp_path / "history.csv"),
                              str(tmp_path / "verification.csv"), parametrisation="ratio")
    assert summary["n_solves"] == 5 + 1  # the line's five levels and the confirmation, which is the verification
    assert summary["verification"]["success"] and max(summary["rsd_pct"].values()) < 1e-6  # from its CSV row
    assert summary["final_space"] == {"r_Q": (-8.0, -4.0)}
    history = pd.read_csv(tmp_path / "history.csv")
    assert history["kind"].tolist() == ["line", "confirm"] and history["rsd_rmse_traj_mm_pct"].iloc[1] < 1e-6
    with pytest.raises(ValueError, match="has its verification"):
        stage.summarise([str(tmp_path / f"it{i}" / "decision.json") for i in range(2)], str(tmp_path / "v.csv"),
                        "aom", str(tmp_path / "f.json"), str(tmp_path / "h.csv"), str(tmp_path / "v2.csv"))


@pytest.mark.parametrize("fail", [False, True], ids=["missed", "failed"])
def test_a_missed_or_failed_confirmation_goes_on_in_the_narrowed_space(tmp_path, no_figures, fail):
    responses = {"rmse_traj_mm": lambda r: power_law(r["r_Q"]), "iter": lambda r: falling(r["r_Q"])}
    cfg = dict(CFG, ratio=dict(CFG["ratio"], scales={"rmse_traj_mm": "log10", "iter": "log10"},
                               narrow_to_decades=1.0))
    _, d0 = solve_search_iteration(tmp_path, "aom", {"r_Q": (-8.0, -4.0)}, responses, cfg, 0)
    off = {"rmse_traj_mm": lambda r: 1.5 * power_law(r["r_Q"]), "iter": lambda r: falling(r["r_Q"])}  # 28 % RSD
    _, d1 = confirm_search_iteration(tmp_path, "aom", tmp_path / "it0" / "decision.json", off, cfg, 1,
                                     [tmp_path / "it0" / "fit"], fail=fail)
    assert not d1["final"] and not d1["converged"] and d1["next_space"] == d0["next_space"]
    assert not d1.get("confirm_next") and "narrows around it" in d1["reason"]
    if fail:
        assert d1["rsd_pct"] == {} and d1["excluded"] == {"0": "Maximum_Iterations_Exceeded"}
        assert "did not converge (Maximum_Iterations_Exceeded)" in d1["reason"]
    else:
        assert d1["rsd_pct"]["rmse_traj_mm"] == pytest.approx(100 * 0.5 / 1.25 / math.sqrt(2), rel=1e-6)
        assert "misses" in d1["reason"]
    # the search goes on with the narrowed line, which may take the confirmation's point like any other
    table, d2 = solve_search_iteration(tmp_path, "aom", d1["next_space"], responses, cfg, 2,
                                       [tmp_path / "it0" / "fit", tmp_path / "it1" / "fit"],
                                       [d0["space"], d1["space"]])
    assert len(table) == 5 + cfg["n_center"] - 1 and d2["n_reused"] >= 2


def test_a_confirmation_at_a_point_solved_already_solves_nothing(tmp_path, no_figures):
    """An optimum on a design level (here the centre, moved there by hand) is a point solved already."""
    responses = {"rmse_traj_mm": lambda r: power_law(r["r_Q"]), "iter": lambda r: falling(r["r_Q"])}
    cfg = dict(CFG, ratio=dict(CFG["ratio"], scales={"rmse_traj_mm": "log10", "iter": "log10"},
                               narrow_to_decades=1.0))
    _, d0 = solve_search_iteration(tmp_path, "aom", {"r_Q": (-8.0, -4.0)}, responses, cfg, 0)
    decision = Decision.read(tmp_path / "it0" / "decision.json")
    on_level = Optimum(**{**decision.optimum.__dict__, "actual": {"r_Q": -6.0}})
    Decision(**{**decision.__dict__, "optimum": on_level}).write(tmp_path / "it0" / "decision.json")
    table, d1 = confirm_search_iteration(tmp_path, "aom", tmp_path / "it0" / "decision.json", responses, cfg, 1,
                                         [tmp_path / "it0" / "fit"])
    centre = pd.read_csv(tmp_path / "it0" / "design.csv").query("type == 'center'")["point_id"].iloc[0]
    assert table["reused_from"].tolist() == [f"it0 point {centre}"]
    assert len(pd.read_csv(tmp_path / "it1" / "ocp.csv")) == 0
    assert (d1["n_solved"], d1["n_reused"]) == (0, 1)


def test_a_confirmation_needs_the_decision_that_asked_for_it(tmp_path, no_figures):
    responses = {"rmse_traj_mm": lambda r: power_law(r["r_Q"]), "iter": lambda r: falling(r["r_Q"])}
    d = ratio_iteration(tmp_path, "aom", {"r_Q": (-8.0, -4.0)}, responses,
                        cfg=dict(CFG, ratio=dict(CFG["ratio"], scales={"rmse_traj_mm": "log10", "iter": "log10"})))
    assert d["converged"] and not d.get("confirm_next")  # no narrowing configured: no confirmation either
    with pytest.raises(ValueError, match="asks for no confirmation"):
        stage.write_confirmation_design(Decision.read(tmp_path / "decision.json"), "aom", str(tmp_path / "a.csv"),
                                        str(tmp_path / "b.csv"), str(tmp_path / "c.json"), {}, CFG["ratio"])


def test_step_two_starts_on_step_one_narrowed_around_its_confirmed_optimum():
    """Step 1 confirmed on its first, four-decade line: step 2 takes the one-decade r_Q space step 1 would have
    narrowed to (the default study's [-7.5, -6.5] around -6.91)."""
    cfg = dict(CFG["ratio"], narrow_to_decades=1.0)
    space = ratio.first_space("amm-cr", cfg, {"r_Q": (-8.0, -4.0)}, 1.0e-7, {"r_Q": -6.91})
    assert space == {"r_Q": (-7.5, -6.5), "r_Mu": (-12.0, -10.0)}
    assert ratio.first_space("amm-cr", cfg, {"r_Q": (-7.5, -6.5)}, 1.0e-7, {"r_Q": -7.0})["r_Q"] == (-7.5, -6.5)


def test_a_narrowed_space_takes_the_solved_points_its_levels_fall_on(tmp_path, no_figures):
    """Halving a 5-level line around a centre on the old half steps puts every other new level on an old one:
    3 of the 5 points are solved already, and the fit sees the same responses as if they had been solved again."""
    responses = {"rmse_traj_mm": lambda r: power_law(r["r_Q"]), "iter": lambda r: falling(r["r_Q"])}
    cfg = dict(CFG, ratio=dict(CFG["ratio"], scales={"rmse_traj_mm": "log10", "iter": "log10"},
                               narrow_to_decades=1.0))
    _, d0 = solve_search_iteration(tmp_path, "aom", {"r_Q": (-8.0, -4.0)}, responses, cfg, 0)
    assert d0["n_solved"] == 5 and d0["n_reused"] == 0
    nxt, r_opt = d0["next_space"]["r_Q"], d0["optimum"]["actual"]["r_Q"]
    centre = min(max(round(r_opt * 2.0) / 2.0, -7.0), -5.0)  # the nearest half step, inside the old bounds
    assert list(nxt) == [centre - 1.0, centre + 1.0]
    table, d1 = solve_search_iteration(tmp_path, "aom", {"r_Q": tuple(nxt)}, responses, cfg, 1,
                                       earlier_fits=[tmp_path / "it0" / "fit"], earlier=[d0["space"]])
    points = table[table["replicate_of"].isna()].set_index("r_Q")["reused_from"]
    on_old = [r for r in np.linspace(*nxt, 5) if float(r).is_integer()]  # the old levels were -8, -7, ..., -4
    assert sorted(points[points != ""].index) == on_old and len(on_old) in (2, 3)
    first = pd.read_csv(tmp_path / "it0" / "design.csv").drop_duplicates("r_Q").set_index("r_Q")["point_id"]
    assert all(points[r] == f"it0 point {first[r]}" for r in on_old)
    assert (d1["n_solved"], d1["n_reused"]) == (5 - len(on_old), len(on_old))
    assert len(pd.read_csv(tmp_path / "it1" / "ocp.csv")) == 5 - len(on_old)
    solved = pd.read_csv(tmp_path / "it1" / "fit" / "design_responses.csv")
    # every run, reused or not, carries the response its ratio gives (the reused from the earlier solve)
    assert solved["rmse_traj_mm"].to_numpy() == pytest.approx(power_law(solved["r_Q"].to_numpy()), rel=1e-9)  # CSV: 10 digits
    earlier = pd.read_csv(tmp_path / "it0" / "fit" / "design_responses.csv")
    reused = solved[solved["reused_from"].notna()]
    assert set(reused["p_Q"]) <= set(earlier["p_Q"])  # the earlier weights exactly, not recomputed ones


def test_a_space_searched_already_is_centred_on_the_optimum_and_costs_no_solve(tmp_path, no_figures):
    """The default study's Forster search alternated between two r_Q spaces sharing a bound, for six iterations.
    Going back is refused: the next space is centred on the optimum, and on the face-centred design all of its
    points are the two spaces' own, so the iteration solves nothing; the search then converges."""
    def rmse(r):  # both responses are lowest at r_Q = -8.5: the bound the two spaces share
        return 0.05 * 10.0 ** (0.5 * np.abs(r["r_Q"] + 8.5) + 0.1 * (r["r_Mu"] + 4.0) ** 2)

    def iters(r):
        return 10.0 + 6.0 * np.abs(r["r_Q"] + 8.5) + (r["r_Mu"] + 4.0) ** 2

    responses = {"rmse_traj_mm": rmse, "iter": iters, "rrmse_q_pct": lambda r: 1.0 + 0.0 * r["r_Q"]}
    cfg = dict(CFG, ratio=dict(CFG["ratio"], scales={"rmse_traj_mm": "log10", "iter": "linear",
                                                      "rrmse_q_pct": "linear"}, narrow_to_decades=1.0))
    a = {"r_Q": (-8.5, -7.5), "r_Mu": (-5.0, -3.0)}
    b = {"r_Q": (-9.5, -8.5), "r_Mu": (-5.0, -3.0)}
    _, d0 = solve_search_iteration(tmp_path, "amm-cr", a, responses, cfg, 0)
    assert d0["next_space"]["r_Q"] == pytest.approx(list(b["r_Q"]))  # optimum at A's low bound: one decade down
    _, d1 = solve_search_iteration(tmp_path, "amm-cr", b, responses, cfg, 1, [tmp_path / "it0" / "fit"], [a])
    assert (d1["n_solved"], d1["n_reused"]) == (6, 3)  # the shared face was solved in A
    assert d1["optimum"]["actual"]["r_Q"] == pytest.approx(-8.5, abs=1e-6)
    # the rule would go back up to A: centred on -8.5 instead
    assert d1["next_space"]["r_Q"] == pytest.approx([-9.0, -8.0]) and not d1["final"]
    assert "searched already" in d1["reasons"]["r_Q"] and "centred on the optimum instead" in d1["reason"]
    table, d2 = solve_search_iteration(tmp_path, "amm-cr", d1["next_space"], responses, cfg, 2,
                                       [tmp_path / "it0" / "fit", tmp_path / "it1" / "fit"], [a, b])
    assert (d2["n_solved"], d2["n_reused"]) == (0, 9) and len(pd.read_csv(tmp_path / "it2" / "ocp.csv")) == 0
    assert d2["optimum"]["actual"]["r_Q"] == pytest.approx(-8.5, abs=0.05)
    summary = stage.summarise([str(tmp_path / f"it{i}" / "decision.json") for i in range(3)], None, "amm-cr",
                              str(tmp_path / "final.json"), str(tmp_path / "history.csv"),
                              str(tmp_path / "verification.csv"))
    assert summary["n_solves"] == 9 + 6 + 0
    assert pd.read_csv(tmp_path / "history.csv")["n_reused"].tolist() == [0, 3, 9]


def test_recentring_keeps_the_width_and_lands_on_the_old_levels():
    a, b = {"r_Q": (-8.5, -7.5), "r_Mu": (-5.0, -3.0)}, {"r_Q": (-9.5, -8.5), "r_Mu": (-5.0, -3.0)}
    new, why = ratio.recentred(b, a, {"r_Q": -8.46, "r_Mu": -3.7}, [a, b])
    assert new == {"r_Q": (-9.0, -8.0), "r_Mu": (-5.0, -3.0)} and set(why) == {"r_Q"}  # -8.46 to the level -8.5
    assert ratio.same_space(new, {"r_Q": (-9.0 + 1e-12, -8.0), "r_Mu": (-5.0, -3.0)})
    assert not ratio.same_space(new, a)
    # factor by factor: r_Q goes back to bounds it had while r_Mu moves on (the default study's Forster search)
    c = {"r_Q": (-9.5, -8.5), "r_Mu": (-8.0, -6.0)}
    back = {"r_Q": (-8.5, -7.5), "r_Mu": (-9.0, -7.0)}
    new, why = ratio.recentred(c, back, {"r_Q": -8.5, "r_Mu": -8.0}, [a, b, c])
    assert new == {"r_Q": (-9.0, -8.0), "r_Mu": (-9.0, -7.0)} and set(why) == {"r_Q"}
    # a move to new bounds is left alone
    assert ratio.recentred(c, {"r_Q": (-10.5, -9.5), "r_Mu": (-8.0, -6.0)}, {"r_Q": -9.5, "r_Mu": -7.0}, [a, b, c]) \
        == ({"r_Q": (-10.5, -9.5), "r_Mu": (-8.0, -6.0)}, {})


def test_a_reused_point_whose_solve_failed_stays_excluded_with_its_status(tmp_path, no_figures):
    responses = {"rmse_traj_mm": lambda r: power_law(r["r_Q"]), "iter": lambda r: falling(r["r_Q"])}
    cfg = dict(CFG, ratio=dict(CFG["ratio"], scales={"rmse_traj_mm": "log10", "iter": "log10"},
                               narrow_to_decades=1.0))
    _, d0 = solve_search_iteration(tmp_path, "aom", {"r_Q": (-8.0, -4.0)}, responses, cfg, 0, fail=[1])
    assert d0["excluded"] == {"1": "Maximum_Iterations_Exceeded"}
    _, d1 = solve_search_iteration(tmp_path, "aom", {"r_Q": (-8.0, -6.0)}, responses, cfg, 1,
                                   earlier_fits=[tmp_path / "it0" / "fit"], earlier=[d0["space"]])
    runs = pd.read_csv(tmp_path / "it1" / "fit" / "design_responses.csv")
    failed = runs[runs["excluded"] & runs["replicate_of"].isna()]
    assert failed["reused_from"].tolist() == ["it0 point 1"] and failed["r_Q"].tolist() == [-8.0]
    assert d1["excluded"] == {str(int(failed["point_id"].iloc[0])): "Maximum_Iterations_Exceeded"}


def test_a_space_that_would_leave_its_limits_stops_unconverged(tmp_path, no_figures):
    cfg = dict(CFG, ratio=dict(CFG["ratio"], limits={"r_Q": [-12.0, 2.0], "r_Mu": [-20.0, 2.0]}))
    d = ratio_iteration(tmp_path, "aom", {"r_Q": (-12.0, -8.0)}, {"rmse_traj_mm": lambda r: power_law(r["r_Q"]),
                                                                "iter": lambda r: 5.0 + (r["r_Q"] + 12.0)}, cfg=cfg)
    assert d["final"] and not d["converged"] and d["next_space"] is None
    assert d["reason"] == ("r_Q's optimum sits at a bound of [-12, -8] and the next space [-13, -9] leaves its "
                           "limits [-12, 2] (rsm.ratio.limits): stopped unconverged")
    assert d["optimum"]["actual"]["r_Q"] == pytest.approx(-12.0)  # kept: the verification solves it


def test_step_two_with_auto_scales_and_the_summary(tmp_path, no_figures):
    """Two ratios, three responses, each exact on one scale; auto finds it, and the optimum is the truth's."""
    cfg = dict(CFG, ratio=dict(CFG["ratio"], scales={"rmse_traj_mm": "auto", "iter": "auto",
                                                      "rrmse_q_pct": "auto"}))

    def rrmse(r):
        return 3.0 * 10.0 ** (-0.4 * (r["r_Q"] + 6.0) + 0.3 * (r["r_Mu"] + 12.0) ** 2)

    responses = {"rmse_traj_mm": lambda r: power_law(r["r_Q"]), "iter": lambda r: 20.0 + (r["r_Mu"] + 12.0) ** 2,
                 "rrmse_q_pct": rrmse}
    (tmp_path / "it0").mkdir()
    d = ratio_iteration(tmp_path / "it0", "amm-cr", {"r_Q": (-8.0, -4.0), "r_Mu": (-13.0, -11.0)}, responses,
                        cfg=cfg)
    assert d["converged"]
    assert d["scales"] == {"rmse_traj_mm": "log10", "iter": "linear", "rrmse_q_pct": "log10"}
    assert d["optimum"]["actual"]["r_Mu"] == pytest.approx(-12.0, abs=0.01)
    decision = Decision.read(tmp_path / "it0" / "decision.json")
    assert decision.optimum.ocp_weights["p_Mu"] == pytest.approx(P_T * 10 ** decision.optimum.actual["r_Mu"])
    stage.write_verification_design(str(tmp_path / "it0" / "decision.json"), str(tmp_path / "verify.csv"))
    verify = pd.read_csv(tmp_path / "verify.csv")
    assert verify.iloc[0][["p_T", "p_Q", "p_Mu"]].to_dict() == pytest.approx(decision.optimum.ocp_weights)
    r = ratio.ratios(decision.optimum.ocp_weights)
    verify.assign(status="Solve_Succeeded", success=True, wall_s=1.5, **dict.fromkeys(SHARING, 1.0),
                  **{k: float(fn({f: np.array(v) for f, v in r.items()})) for k, fn in responses.items()}).to_csv(
        tmp_path / "v.csv", index=False)
    summary = stage.summarise([str(tmp_path / "it0" / "decision.json")], str(tmp_path / "v.csv"), "amm-cr",
                              str(tmp_path / "final.json"), str(tmp_path / "history.csv"),
                              str(tmp_path / "verification.csv"), parametrisation="ratio")
    final = Final.read(tmp_path / "final.json")
    assert final.parametrisation == "ratio" and summary["parametrisation"] == "ratio"
    assert set(final.rsd_pct) == set(responses) and all(v < 1e-6 for v in final.rsd_pct.values())
    history = pd.read_csv(tmp_path / "history.csv")
    assert {"r_Q_opt", "r_Mu_opt", "p_T_opt", "p_Q_opt", "p_Mu_opt", "rmse_traj_mm_scale"} <= set(history.columns)


def test_the_ratio_files_round_trip_and_the_study_files_keep_their_keys(tmp_path):
    optimum = Optimum(coded={"x_rQ": -0.5}, actual={"r_Q": -7.0}, desirability=0.9,
                      predicted={"rmse_traj_mm": 0.2, "iter": 5.0}, at_bound={"x_rQ": None},
                      space_min_desirability=0.0, weights={"p_T": P_T, "p_Q": 1e-4, "p_Mu": 0.0})
    space = Space(variant="aom", kind="line", n_center=5, coding="linear", space={"r_Q": (-8.0, -4.0)},
                  parametrisation="ratio", fixed={"p_T": P_T}, levels=5)
    decision = Decision(variant="aom", iteration=0, kind="line", space={"r_Q": (-8.0, -4.0)}, n_runs=9, n_solved=5,
                        solve_wall_s=2.0, final=True, converged=True, next_space=None, reason="converged",
                        reasons={"r_Q": "kept"}, skipped_responses={}, optimum=optimum,
                        fit={"rmse_traj_mm": {"r2": 1.0, "r2_adj": 1.0}}, lowest_pQ_Q=1e-3,
                        scales={"rmse_traj_mm": "log10", "iter": "linear"})
    for contract in (space, decision):
        path = tmp_path / f"{type(contract).__name__}.json"
        contract.write(path)
        assert type(contract).read(path) == contract
    assert json.loads((tmp_path / "Decision.json").read_text())["optimum"]["weights"]["p_Q"] == 1e-4
    assert optimum.ocp_weights == {"p_T": P_T, "p_Q": 1e-4, "p_Mu": 0.0}
    study = Optimum(coded={"x_pT": 0.1}, actual={"p_T": 50.0, "p_Q": 1e-5}, desirability=1.0, predicted={},
                    at_bound={"x_pT": None}, space_min_desirability=None)
    assert "weights" not in study.to_json() and study.ocp_weights == {"p_T": 50.0, "p_Q": 1e-5}
    plain = Space(variant="aom", kind="fcd", n_center=5, coding="linear", space={"p_T": (1.0, 1e2)}).to_json()
    assert set(plain) == {"variant", "kind", "n_center", "coding", "space"}


def test_the_parametrisations_side_by_side(tmp_path):
    runs = []
    for p, rsd_rmse in (("weights", 118.0), ("ratio", 2.5)):
        opt = Optimum(coded={}, actual={}, desirability=1.0, predicted={"rmse_traj_mm": 0.1, "iter": 5.0},
                      at_bound={}, space_min_desirability=0.0,
                      weights={"p_T": 1e3 if p == "ratio" else 59.4, "p_Q": 1e-5, "p_Mu": 0.0})
        from exomuscle.rsm.contracts import Verification
        Final(variant="aom", iterations=1, converged=True, reason="converged", final_space={}, optimum=opt,
              lowest_pQ_Q=1e-3, n_solves=6 if p == "ratio" else 10, solve_wall_s=3.0,
              verification=Verification("Solve_Succeeded", True, 0.5), rsd_pct={"rmse_traj_mm": rsd_rmse},
              parametrisation=p).write(tmp_path / f"{p}.json")
        pd.DataFrame([{"response": "rmse_traj_mm", "predicted": 0.1, "solved": 0.1, "rsd_pct": rsd_rmse,
                       "similar": rsd_rmse < 10},
                      {"response": "iter", "predicted": 5.0, "solved": 5.0, "rsd_pct": 0.0, "similar": True}]
                     ).to_csv(tmp_path / f"{p}.csv", index=False)
        runs.append({"parametrisation": p, "variant": "aom", "final": tmp_path / f"{p}.json",
                     "verification": tmp_path / f"{p}.csv", "pmu_bound": None})
    table = stage.compare_parametrisations(runs, str(tmp_path / "comparison.csv")).set_index("parametrisation")
    assert table.loc["ratio", "verified"] and not table.loc["weights", "verified"]
    assert table.loc["ratio", "r_Q"] == pytest.approx(math.log10(1e-5 / 1e3))
    assert table.loc["ratio", "n_solves"] == 6 and table.loc["ratio", "solve_wall_s"] == pytest.approx(3.5)
    assert table.loc["ratio", "not_compared"] == "" and pd.isna(table.loc["ratio", "p_Mu"])
