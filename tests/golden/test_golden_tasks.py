"""Golden baseline of one functional-task solve at the default settings: eating with a spoon (ES), Crowninshield.

The motion is the default study's ES joint trajectory itself (recordings.synthetic.joint_trajectory, no noise, no
identification), filtered and with its inverse dynamics as the pipeline computes them; the solve takes every
default of config/config.yaml (grid, pricing of the generalised forces, force-rate term, IPOPT options) and the
default study's ratio-calibrated Crowninshield weights (forces.weights: ratio), an input here as Table 4.13's are
in test_golden.py. Beyond pinning the numbers (tests/golden/tasks_es.json), the solve must pass every stated
plausibility check of the default config: forces a physiologist would accept, not only a converged solve.
"""
import numpy as np
import pytest
from exomuscle.core.config import load_config
from exomuscle.core.resources import REPO_ROOT
from exomuscle.muscles import plausibility, sharing
from exomuscle.muscles.definition import MUSCLES
from exomuscle.ocp.results import responses
from exomuscle.ocp.study_models import prepare_ocp, solver_settings
from golden.baseline import check, tolerance

# results/rsm/synthetic/ratio/amm-cr/final.json of the default study (optimum.weights)
DEFAULT_CR_WEIGHTS = {"p_T": 1.0e3, "p_Q": 8.035261221856161e-06, "p_Mu": 2.4547089156850333e-09}
EXACT, SOLVER, FORCE = tolerance(), tolerance(rel=1e-6, abs=1e-9), tolerance(abs=1e-3)


@pytest.fixture(scope="module")
def config():
    return load_config(REPO_ROOT / "config" / "config.yaml")


@pytest.fixture(scope="module")
def es_data(model, sym, config):
    """The default study's ES joint trajectory, filtered, with its inverse dynamics, as the pipeline computes them."""
    from exomuscle.kinematics.dynamics import inverse_dynamics, smooth_kinematics
    from exomuscle.ocp.task_data import TaskData
    from exomuscle.recordings.synthetic import joint_trajectory

    gravity = np.array([0.0, -config["dynamics"]["gravity_m_s2"], 0.0])
    t, q = joint_trajectory(model, "es", 100.0)
    q, qd, qdd = smooth_kinematics(t, q, **config["kinematics"]["filter"])
    return TaskData(t, q, qd, qdd, inverse_dynamics(sym, q, qd, qdd, gravity), np.tile(gravity, (t.size, 1)),
                    model.coordinate_names)


@pytest.fixture(scope="module")
def es_solve(model, es_data, config):
    solver = {k: v for k, v in config["ocp"].items() if k not in ("study_weights", "points_per_job")}
    ocp = prepare_ocp(model, es_data, solver_settings("amm-cr", solver, config["muscles"]))
    return ocp, ocp.solve(DEFAULT_CR_WEIGHTS)


def test_golden_es_crowninshield_at_the_default_settings(es_solve):
    ocp, sol = es_solve
    r = responses(ocp, sol)
    values = {"status": sol.status, "success": sol.success, "iter": sol.iterations,
              **{t: r["objective"][t] for t in ocp.term_names}, "rmse_traj_mm": r["rmse_traj_mm"],
              "rrmse_q_pct": r["rrmse_q_pct"], **{k: r[k] for k in sharing.RESPONSES},
              **{f"rrms_fm_{m}_pct": v for m, v in r["rrms_fm_pct"].items()}}
    tol = {k: EXACT if k in ("status", "success", "iter") else SOLVER for k in values}
    F = sol.trajectory.controls["F_M"]
    for k in (0, F.shape[1] // 4, F.shape[1] // 2, 3 * F.shape[1] // 4, F.shape[1] - 1):
        for j, m in enumerate(MUSCLES):
            values[f"F_{m}_{k}_n"], tol[f"F_{m}_{k}_n"] = float(F[j, k]), FORCE
    check("tasks_es", "amm-cr-default", values, tol,
          about="The default study's ES joint trajectory, every default of config/config.yaml, the ratio-"
                "calibrated Crowninshield weights; F at a fifth of the control samples (N).")


def test_the_default_es_crowninshield_forces_pass_every_stated_check(es_solve, config):
    ocp, sol = es_solve
    r = responses(ocp, sol)
    assert sol.success, sol.status
    for check_ in plausibility.checks_from_config(config["plausibility"]):
        if check_.applies("es", "cr"):
            assert r[check_.response] <= check_.limit, f"{check_.response} = {r[check_.response]:.3g}"
    # the triceps stay silent while the elbow flexes under load: no co-contraction bought for the shoulder
    assert r["antagonist_share_pct"] < 1.0
