"""The written contracts of the weight calibration's JSON files (exomuscle.rsm.contracts).

Every file round-trips through its one writer and one reader; a missing or mistyped key is an error naming the
file and the key; and the files the stage writes (generated here with its own functions, on responses made from
known quadratics as in tests/rsm/test_rsm_stage.py) read back and rewrite byte for byte.
"""
import json
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from exomuscle.muscles.sharing import RESPONSES as SHARING
from exomuscle.rsm import stage
from exomuscle.rsm.contracts import Decision, Final, Optimum, PmuBound, Space, Verification

CFG = {"n_center": 5, "max_iterations": 4, "coding": "linear", "step1": {"p_T": [1.0, 1e2], "p_Q": [1e-6, 1e-4]},
       "step2": {"design": "fcd"},
       "desirability": {"threshold": 0.9, "scope": "space",
                        "responses": {r: {"low": 0.0, "high": None, "shape": 1.0, "weight": 1.0}
                                      for r in stage.MUSCLE_RESPONSES}}}
SPACE = {"p_T": (1.0, 1e2), "p_Q": (1e-6, 1e-4)}
OPTIMUM = Optimum(coded={"x_pT": 0.3, "x_pQ": -0.4}, actual={"p_T": 65.35, "p_Q": 3.07e-5}, desirability=0.65,
                  predicted={"rmse_traj_mm": 0.5, "iter": 20.0}, at_bound={"x_pT": None, "x_pQ": "upper"},
                  space_min_desirability=0.0)
DECISION = Decision(variant="aom", iteration=0, kind="fcd", space=SPACE, n_runs=13, n_solved=9, solve_wall_s=4.5,
                    final=False, converged=False, next_space={"p_T": (1.0, 1e2), "p_Q": (1e-5, 1e-3)},
                    reason="a factor's optimum sits at a bound: next iteration",
                    reasons={"p_T": "kept", "p_Q": "multiplied by 10"}, skipped_responses={}, optimum=OPTIMUM,
                    fit={"rmse_traj_mm": {"r2": 1.0, "r2_adj": 0.99}, "iter": {"r2": 0.98, "r2_adj": 0.97}},
                    lowest_pQ_Q=1e-6)
FAILED = Decision(variant="amm-cr", iteration=2, kind="fcd", space={**SPACE, "p_Mu": (1e-9, 1e-7)}, n_runs=20,
                  n_solved=15, solve_wall_s=30.0, final=True, converged=False, next_space=None,
                  reason="solves failed: point 3 (Maximum_Iterations_Exceeded); without them 5 runs are left",
                  excluded={"3": "Maximum_Iterations_Exceeded"})
FINAL = Final(variant="amm-cr", iterations=2, converged=True, reason="no factor changes: the search has converged",
              final_space=SPACE, optimum=OPTIMUM, lowest_pQ_Q=1e-6, n_solves=31, solve_wall_s=60.0,
              p_Mu_upper_bound=1e-7, n_solves_bound_search=5,
              verification=Verification(status="Solve_Succeeded", success=True, wall_s=2.0),
              rsd_pct={"rmse_traj_mm": 3.0, "iter": None})
EXAMPLES = {
    "space": Space(variant="amm-cr", kind="bbd", n_center=5, coding="log10", space={**SPACE, "p_Mu": (1e-9, 1e-7)},
                   origin="decision of iteration 0", iteration=1),
    "space_no_origin": Space(variant="aom", kind="fcd", n_center=5, coding="linear", space=SPACE),
    "decision": DECISION,
    "failed_decision": FAILED,
    "decision_with_an_excluded_point": replace(DECISION, excluded={"4": "Restoration_Failed"}),
    "pmu_bound": PmuBound(p_T=59.41, p_Q=3.2e-5, threshold_pQ_Q=4.7e-4, p_Mu_upper=1e-8, initial_space=(1e-10, 1e-8),
                          n_solves=5),
    "final": FINAL,
    "final_without_optimum": Final(variant="aom", iterations=1, converged=False, reason="solves failed: point 3",
                                   final_space=SPACE, optimum=None, lowest_pQ_Q=None, n_solves=9, solve_wall_s=4.0),
}


@pytest.mark.parametrize("name", EXAMPLES)
def test_round_trip(tmp_path, name):
    written = EXAMPLES[name]
    path = tmp_path / f"{name}.json"
    written.write(path)
    assert type(written).read(path) == written
    assert json.loads(path.read_text()) == json.loads(json.dumps(written.to_json()))


def test_key_order_and_optional_keys():
    assert list(DECISION.to_json()) == ["variant", "iteration", "kind", "space", "n_runs", "n_solved", "solve_wall_s",
                                        "final", "converged", "next_space", "reasons", "skipped_responses", "reason",
                                        "optimum", "fit", "lowest_pQ_Q"]
    # a failed iteration has no fit: those keys are left out, not null
    assert list(FAILED.to_json()) == ["variant", "iteration", "kind", "space", "n_runs", "n_solved", "solve_wall_s",
                                      "final", "converged", "next_space", "reason", "excluded"]
    assert list(FINAL.to_json())[-4:] == ["p_Mu_upper_bound", "n_solves_bound_search", "verification", "rsd_pct"]
    assert list(EXAMPLES["space"].to_json())[-2:] == ["from", "iteration"]
    assert "from" not in EXAMPLES["space_no_origin"].to_json()


@pytest.mark.parametrize("name, key, shown", [
    ("decision", ["final"], "final"),
    ("decision", ["optimum", "coded"], "optimum.coded"),
    ("decision", ["fit"], "fit"),  # a fitted decision has every key of its fit
    ("failed_decision", ["reason"], "reason"),
    ("space", ["n_center"], "n_center"),
    ("pmu_bound", ["p_Mu_upper"], "p_Mu_upper"),
    ("final", ["final_space"], "final_space"),
    ("final", ["verification", "wall_s"], "verification.wall_s"),
    ("final", ["rsd_pct"], "rsd_pct"),  # a verification goes with its RSD
])
def test_a_missing_key_is_named_with_its_file(tmp_path, name, key, shown):
    data = json.loads(json.dumps(EXAMPLES[name].to_json()))
    parent = data
    for k in key[:-1]:
        parent = parent[k]
    del parent[key[-1]]
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError) as err:
        type(EXAMPLES[name]).read(path)
    assert str(path) in str(err.value) and f"key {shown!r} is missing" in str(err.value)


@pytest.mark.parametrize("name, key, value, shown, why", [
    ("decision", ["final"], "yes", "final", "must be true or false"),
    ("decision", ["n_runs"], 13.0, "n_runs", "must be an integer"),
    ("decision", ["space", "p_T"], [1.0], "space.p_T", "must be [low, high]"),
    ("decision", ["optimum", "actual", "p_T"], "65", "optimum.actual.p_T", "must be a number"),
    ("decision", ["next_space"], {"p_T": [1.0, "x"]}, "next_space.p_T.1", "must be a number"),
    ("decision", ["converged"], None, "converged", "must not be null"),
    ("space", ["space"], [1, 2], "space", "must be an object"),
    ("pmu_bound", ["n_solves"], True, "n_solves", "must be an integer"),
    ("final", ["verification", "status"], 3, "verification.status", "must be a string"),
])
def test_a_mistyped_key_is_named_with_its_file(tmp_path, name, key, value, shown, why):
    data = json.loads(json.dumps(EXAMPLES[name].to_json()))
    parent = data
    for k in key[:-1]:
        parent = parent[k]
    parent[key[-1]] = value
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError) as err:
        type(EXAMPLES[name]).read(path)
    assert str(err.value).startswith(f"{path}: key {shown!r} {why}")


def test_not_json_and_not_an_object(tmp_path):
    (tmp_path / "a.json").write_text("{")
    with pytest.raises(ValueError, match="a.json: not JSON"):
        Decision.read(tmp_path / "a.json")
    (tmp_path / "b.json").write_text("[]")
    with pytest.raises(ValueError, match="b.json: the file must be an object"):
        PmuBound.read(tmp_path / "b.json")


def test_the_writer_refuses_what_the_reader_would(tmp_path):
    with pytest.raises(ValueError, match="key 'n_center' must be an integer"):
        Space(variant="aom", kind="fcd", n_center="5", coding="linear", space=SPACE).write(tmp_path / "s.json")
    assert not (tmp_path / "s.json").exists()
    with pytest.raises(ValueError, match="a fitted iteration has all of"):
        Decision(**{**vars(FAILED), "optimum": OPTIMUM})
    with pytest.raises(ValueError, match="verification and rsd_pct go together"):
        Final(**{**vars(FINAL), "rsd_pct": None})


def test_numpy_values_and_nan_are_written_as_plain_json(tmp_path):
    bound = PmuBound(p_T=np.float64(59.41), p_Q=np.float64(3e-5), threshold_pQ_Q=np.float64(4e-4), p_Mu_upper=1e-8,
                     initial_space=(1e-10, 1e-8), n_solves=np.int64(5))
    bound.write(tmp_path / "b.json")
    assert PmuBound.read(tmp_path / "b.json") == bound
    final = Final(**{**vars(FINAL), "rsd_pct": {"iter": float("nan")}})
    final.write(tmp_path / "f.json")
    assert Final.read(tmp_path / "f.json").rsd_pct == {"iter": None}


# --- the files the stage writes --------------------------------------------------------------------------------
def solved_iteration(tmp_path, responses, fail=()):
    """write_design, made-up solves of its points from functions of the coded factors, fit_iteration."""
    paths = {k: str(tmp_path / f"{k}.{ext}") for k, ext in (("full", "csv"), ("ocp", "csv"), ("space", "json"))}
    table = stage.write_design(dict(SPACE), "fcd", 5, "aom", paths["full"], paths["ocp"], paths["space"],
                               {"from": "initial space", "iteration": 0})
    points = pd.read_csv(paths["ocp"])
    coded = table.set_index("point_id").loc[points["point_id"], ["x_pT", "x_pQ"]].to_numpy()
    out = points.assign(status="Solve_Succeeded", success=True, wall_s=0.5, T=1.0, Q=np.linspace(1, 2, len(points)),
                        Mu=0.0, objective=1.0, rrmse_q_pct=np.nan, **dict.fromkeys(SHARING, np.nan),
                        **{name: fn(coded) for name, fn in responses.items()})
    for pid in fail:
        out.loc[out["point_id"] == pid, ["status", "success"]] = ["Maximum_Iterations_Exceeded", False]
    out.to_csv(tmp_path / "responses.csv", index=False)
    returned = stage.fit_iteration(paths["full"], str(tmp_path / "responses.csv"), paths["space"], "aom", 0, CFG,
                                   str(tmp_path / "fit"), str(tmp_path / "decision.json"))
    return paths, returned


INSIDE = {"rmse_traj_mm": lambda x: 0.5 + (x[:, 0] - 0.3) ** 2 + (x[:, 1] + 0.4) ** 2,
          "iter": lambda x: 20 + 5 * (x[:, 0] - 0.3) ** 2 + 5 * (x[:, 1] + 0.4) ** 2}


def rewrites_identically(contract, path, tmp_path):
    read = contract.read(path)
    again = tmp_path / f"again_{path.name}"
    read.write(again)
    assert again.read_bytes() == path.read_bytes()
    return read


def test_the_stages_files_read_back_and_rewrite_byte_for_byte(tmp_path):
    paths, returned = solved_iteration(tmp_path, INSIDE)
    space = rewrites_identically(Space, tmp_path / "space.json", tmp_path)
    assert space.space == SPACE and (space.origin, space.iteration) == ("initial space", 0)
    decision = rewrites_identically(Decision, tmp_path / "decision.json", tmp_path)
    assert decision.final and decision.converged and decision.next_space is None
    assert decision.optimum.coded["x_pT"] == pytest.approx(0.3, abs=0.01)
    assert decision.fit["rmse_traj_mm"]["r2"] == pytest.approx(1.0)
    assert json.loads(json.dumps(returned)) == json.loads((tmp_path / "decision.json").read_text())

    stage.write_verification_design(str(tmp_path / "decision.json"), str(tmp_path / "verify.csv"))
    pd.read_csv(tmp_path / "verify.csv").assign(status="Solve_Succeeded", success=True, wall_s=0.4, rmse_traj_mm=0.6,
                                                 iter=20).to_csv(tmp_path / "v.csv", index=False)
    bound = stage.search_pmu_bound(StandInOCP(), 65.0, 3e-5, 1e-4, -9, 2, str(tmp_path / "b.csv"),
                                   str(tmp_path / "pmu_bound.json"))
    assert rewrites_identically(PmuBound, tmp_path / "pmu_bound.json", tmp_path).p_Mu_upper == bound["p_Mu_upper"]
    stage.summarise([str(tmp_path / "decision.json")], str(tmp_path / "v.csv"), "aom", str(tmp_path / "final.json"),
                    str(tmp_path / "history.csv"), str(tmp_path / "ver.csv"), str(tmp_path / "pmu_bound.json"))
    final = rewrites_identically(Final, tmp_path / "final.json", tmp_path)
    assert final.optimum == decision.optimum and final.final_space == decision.space
    assert final.verification.success and set(final.rsd_pct) == {"rmse_traj_mm", "iter"}
    assert final.p_Mu_upper_bound == bound["p_Mu_upper"] and final.n_solves == decision.n_solved + 1


def test_a_failed_iterations_decision_reads_back_without_a_fit(tmp_path):
    solved_iteration(tmp_path, {"rmse_traj_mm": lambda x: 1 + x[:, 0] ** 2, "iter": lambda x: 10 + x[:, 1] ** 2},
                     fail=(1, 2, 3, 4))  # the four corners: x1·x2 undetermined, the search stops
    decision = rewrites_identically(Decision, tmp_path / "decision.json", tmp_path)
    assert decision.final and not decision.converged and not decision.fitted
    assert decision.optimum is None and decision.reasons is None and "point 3" in decision.reason
    stage.summarise([str(tmp_path / "decision.json")], None, "aom", str(tmp_path / "final.json"),
                    str(tmp_path / "history.csv"), str(tmp_path / "ver.csv"))
    final = rewrites_identically(Final, tmp_path / "final.json", tmp_path)
    assert final.optimum is None and final.verification is None and final.rsd_pct is None


class StandInOCP:
    """p_Mu·Mu = p_Mu: the bound is the first power of ten above the threshold."""

    def solve(self, weights):
        return SimpleNamespace(terms={"T": 0.0, "Q": 0.0, "Mu": 1.0}, success=True, status="Solve_Succeeded",
                               iterations=3, wall_s=0.1)
