"""Shared fixtures: the study's subject and model, built once per test session."""
import os
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from exomuscle.kinematics.identification import POSE_COLUMNS
from exomuscle.model.scaling import Subject, build_model, height_scales
from exomuscle.model.symbolic import SymbolicModel
from exomuscle.recordings.markerset import load_markerset

REPO = Path(__file__).resolve().parents[1]
DATA_ROOT = Path(os.environ.get("EXOMUSCLE_DATA_ROOT", REPO.parent / "shared"))


@pytest.fixture(scope="session")
def subject():
    return Subject("male", 90.0, 1.93, 25)


@pytest.fixture(scope="session")
def markerset():
    return load_markerset("study_29")


@pytest.fixture(scope="session")
def model(subject, markerset):
    return build_model(subject, height_scales(subject), markerset)


@pytest.fixture(scope="session")
def sym(model):
    return SymbolicModel(model)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


@pytest.fixture(scope="session")
def efe_data(model, sym):
    """0.6-1.4 s of the synthetic E.FE flexion (no noise), with consistent q, q̇, q̈ and its inverse-dynamics
    torques: an exactly known motion for the optimal control tests."""
    from exomuscle.kinematics.dynamics import inverse_dynamics, smooth_kinematics
    from exomuscle.ocp.task_data import TaskData
    from exomuscle.recordings.synthetic import joint_trajectory

    gravity = np.array([0.0, -9.81, 0.0])
    t, q = joint_trajectory(model, "efe", 100.0)
    q, qd, qdd = smooth_kinematics(t, q, 20.0, 2)
    keep = (t >= 0.6) & (t <= 1.4)
    t, q, qd, qdd = t[keep], q[keep], qd[keep], qdd[keep]
    tau = inverse_dynamics(sym, q, qd, qdd, gravity)
    return TaskData(t, q, qd, qdd, tau, np.tile(gravity, (t.size, 1)), model.coordinate_names)


def torque_term_held(ocp, held: dict[str, float]) -> tuple[float, float]:
    """(the torque term Q, the motion's duration) with Q_H held at `held` (coordinate -> N·m) and 0 elsewhere."""
    names, traj = list(ocp.problem.coordinates), ocp.unpack(ocp.initial_guess())
    traj.controls["Q_H"][:] = 0.0
    for name, value in held.items():
        traj.controls["Q_H"][names.index(name)] = value
    return ocp.term_values(ocp.pack(traj))["Q"], ocp.grid.t_nodes[-1] - ocp.grid.t_nodes[0]


def random_configuration(model, rng):
    """A random q well inside the joint limits."""
    lo, hi = model.lower, model.upper
    return lo + (hi - lo) * rng.uniform(0.2, 0.8, model.n_q)


# The OCP settings of the tests that build from files, as a pipeline job's params give them.
SOLVER = {"n_intervals": 8, "degree": 3, "controls": "collocation", "beta_elbow": 1000.0,
          "wen": {"epsilon": 1e6, "torque": "inverse_dynamics", "hessian": "convex"},
          "bounds": {"velocity_rad_s": 20.0, "torque_nm": 500.0}, "ipopt": {"tol": 1e-6}}
MUSCLES_CFG = {"variant": "corrected", "conditional_switch_deg": 2.0}


@pytest.fixture(scope="session")
def task_files(model, efe_data, tmp_path_factory):
    """The shared E.FE motion written as the kinematics stage writes a task (thorax upright: y up)."""
    d = tmp_path_factory.mktemp("efe")
    names = efe_data.names
    pd.DataFrame({"time": efe_data.time, **dict(zip(names, efe_data.q.T)),
                  **{f"{n}_vel": v for n, v in zip(names, efe_data.qd.T)},
                  **{f"{n}_acc": a for n, a in zip(names, efe_data.qdd.T)}}).to_csv(d / "kinematics.csv", index=False)
    pd.DataFrame({"time": efe_data.time, **dict(zip(names, efe_data.tau.T))}).to_csv(d / "torques.csv", index=False)
    pose = np.column_stack([efe_data.time, np.tile(np.eye(3).ravel(), (efe_data.time.size, 1)),
                            np.zeros((efe_data.time.size, 3))])
    pd.DataFrame(pose, columns=["time"] + POSE_COLUMNS).to_csv(d / "thorax_pose.csv", index=False)
    model.to_json(d / "model.json")
    return {k: str(d / f"{k if k != 'thorax' else 'thorax_pose'}.csv") for k in ("kinematics", "torques", "thorax")} \
        | {"model": str(d / "model.json")}


def pytest_collection_modifyitems(config, items):
    """The local SLURM cluster's tests run last. Its start installs SLURM's client tools, and once its controller is
    stopped every Snakemake start waits 9 s on `scontrol show config`: the SLURM executor plugin asks it for
    MinJobAge when Snakemake imports its plugins, whatever the executor. The sort is stable, so every other test keeps
    its place."""
    items.sort(key=lambda item: item.nodeid.startswith("tests/workflow/test_workflow_slurm.py"))
