"""Golden baselines of the optimal control solves and the designs (tests/golden/*.json, see baseline.py).

The solves run on the shared synthetic E.FE motion (conftest.efe_data) on a 20-interval grid with the
pipeline's IPOPT settings, at the study's weights (Table 4.13) and a few neighbours, for both models, all
three costs, both control layouts and both of Wen's x_s torques, with the default transcription (final state
fixed, force-rate term at its default weight). Each pins the solver's status and iteration
count (exactly), the objective terms and the responses (to 1e-6 relative: solver precision on one machine)
and a few muscle forces (to 1e-3 N). A change that moves any of them changes what the pipeline computes.
"""
import pandas as pd
import pytest
from exomuscle.muscles.definition import MUSCLES
from exomuscle.ocp.results import responses
from exomuscle.ocp.study_models import OCPSettings, prepare_ocp
from exomuscle.rsm import doe
from golden.baseline import check, tolerance

STUDY_WEIGHTS = {"aom": (6.3e3, 1.6e-5, 0.0), "amm-cr": (7.3e3, 1.5e-5, 8.9e-9), "amm-fo": (7.8e3, 4.1e-5, 8.0e-4),
                 "amm-wen": (6.8e3, 3.4e-5, 9.9e-9)}
# case -> (variant, settings beyond the defaults, weights)
CASES = {
    "aom": ("aom", {}, STUDY_WEIGHTS["aom"]),
    "aom-interval": ("aom", {"controls": "interval"}, STUDY_WEIGHTS["aom"]),
    "aom-tight-tracking": ("aom", {}, (1e6, 1e-6, 0.0)),
    "amm-cr": ("amm-cr", {}, STUDY_WEIGHTS["amm-cr"]),
    "amm-cr-pMu-x10": ("amm-cr", {}, (7.3e3, 1.5e-5, 8.9e-8)),
    "amm-cr-interval": ("amm-cr", {"controls": "interval"}, STUDY_WEIGHTS["amm-cr"]),
    "amm-fo": ("amm-fo", {}, STUDY_WEIGHTS["amm-fo"]),
    "amm-wen": ("amm-wen", {}, STUDY_WEIGHTS["amm-wen"]),
    # Wen's x_s from the residual Q_H,E: with the force-rate term on first differences the convex Newton model
    # (F only) stopped with Error_In_Step_Computation here; the exact Hessian converges
    "amm-wen-control-torque": ("amm-wen", {"wen_torque": "control", "wen_hessian": "exact"}, STUDY_WEIGHTS["amm-wen"]),
}
EXACT, SOLVER, FORCE = tolerance(), tolerance(rel=1e-6, abs=1e-12), tolerance(abs=1e-3)
N_INTERVALS = 20


def _solve(model, data, variant, settings, weights):
    model_name, _, cost = variant.partition("-")
    ocp = prepare_ocp(model, data, OCPSettings(model=model_name, cost=cost or "cr", n_intervals=N_INTERVALS,
                                                **settings))
    return ocp, ocp.solve({w: v for w, v in zip(("p_T", "p_Q", "p_Mu"), weights) if w in ocp.weight_names})


def _quantities(ocp, sol) -> tuple[dict, dict]:
    r = responses(ocp, sol)
    values = {"status": sol.status, "success": sol.success, "iter": sol.iterations,
              **{t: r["objective"][t] for t in ocp.term_names},
              "objective": r["objective"]["total"], "rmse_traj_mm": r["rmse_traj_mm"],
              "residual_elbow_torque_rms_nm": r["residual_elbow_torque_rms_nm"]}
    tol = {"status": EXACT, "success": EXACT, "iter": EXACT, **{k: SOLVER for k in list(values)[3:]}}
    arm = ocp.problem.context
    Q = sol.trajectory.controls["Q_H"]
    points = [0, Q.shape[1] // 2, Q.shape[1] - 1]
    for k in points:
        values[f"Q_elbow_{k}_nm"] = float(Q[arm.elbow, k])
        tol[f"Q_elbow_{k}_nm"] = FORCE
    if arm.muscles:
        F = sol.trajectory.controls["F_M"]
        values["rrmse_q_pct"] = r["rrmse_q_pct"]
        tol["rrmse_q_pct"] = SOLVER
        for m, v in r["rrms_fm_pct"].items():
            values[f"rrms_fm_{m}_pct"], tol[f"rrms_fm_{m}_pct"] = v, SOLVER
        for j, m in enumerate(MUSCLES):
            for k in points:
                values[f"F_{m}_{k}_n"], tol[f"F_{m}_{k}_n"] = float(F[j, k]), FORCE
    return values, tol


@pytest.mark.parametrize("case", sorted(CASES))
def test_golden_ocp_solves(model, efe_data, case):
    variant, settings, weights = CASES[case]
    ocp, sol = _solve(model, efe_data, variant, settings, weights)
    values, tol = _quantities(ocp, sol)
    check("ocp_efe", case, values, tol,
          about="Solves on the synthetic E.FE motion of tests/conftest.py (0.6-1.4 s), N=20, Radau-3, the "
                "pipeline's IPOPT settings; F at collocation points 0, P/2 and P-1 (N), Q_H elbow there (N·m).")


DESIGNS = {
    "step1-fcd": ("fcd", {"p_T": (1.0, 1e2), "p_Q": (1e-6, 1e-4)}, {"p_Mu": 0.0}, "linear"),
    "step1-fcd-log10": ("fcd", {"p_T": (1.0, 1e2), "p_Q": (1e-6, 1e-4)}, {"p_Mu": 0.0}, "log10"),
    "step2-fcd": ("fcd", {"p_T": (1.0, 1e2), "p_Q": (1e-6, 1e-4), "p_Mu": (1e-11, 1e-9)}, {}, "linear"),
    "step2-bbd": ("bbd", {"p_T": (1.0, 1e2), "p_Q": (1e-6, 1e-4), "p_Mu": (1e-11, 1e-9)}, {}, "linear"),
}


@pytest.mark.parametrize("case", sorted(DESIGNS))
def test_golden_designs(case):
    kind, factors, fixed, coding = DESIGNS[case]
    table = doe.design_table(kind, factors, 5, fixed=fixed, coding=coding)
    values = {"columns": ",".join(table.columns), "types": ",".join(table["type"]),
              "replicate_of": ",".join("" if v is pd.NA else str(int(v)) for v in table["replicate_of"])}
    tol = {k: EXACT for k in values}
    for col in table.columns:
        if col.startswith(("x_", "p_")):
            for i, v in enumerate(table[col]):
                values[f"{col}_{i}"], tol[f"{col}_{i}"] = float(v), tolerance(rel=1e-12, abs=1e-15)
    check("designs", case, values, tol, about="doe.design_table with 5 centre points, runs in the study's order.")
