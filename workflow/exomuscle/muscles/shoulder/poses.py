"""The poses at which the reference is computed: to fit the wrap corrections, a space-filling sample of the box
the four functional tasks span and jittered task frames interleaved with the validation frames (so the fit
is dense where the tasks are); to validate, the tasks' own frames (none of them used in the fit); and
one-coordinate sweeps (to plot).

Every pose is a full vector of the project's coordinates (rad); the wrist stays at zero (no muscle here
crosses it).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from scipy.stats import qmc

from exomuscle.model.definition import Model

TASKS = ("efe", "es", "zc", "ar")
MARGIN_DEG = {"sc_protraction": 2.0, "sc_elevation": 2.0, "ac_protraction": 2.0, "ac_upward_rotation": 2.0,
              "ac_tilt": 2.0, "shoulder_flexion": 10.0, "shoulder_abduction": 10.0, "shoulder_rotation": 10.0,
              "elbow_flexion": 5.0, "pro_sup": 10.0}
JITTER_DEG = {"sc_protraction": 1.0, "sc_elevation": 1.0, "ac_protraction": 1.0, "ac_upward_rotation": 1.0,
              "ac_tilt": 1.0, "shoulder_flexion": 8.0, "shoulder_abduction": 8.0, "shoulder_rotation": 8.0,
              "elbow_flexion": 8.0, "pro_sup": 8.0}
SWEPT = ("shoulder_flexion", "shoulder_abduction", "shoulder_rotation", "elbow_flexion", "pro_sup")
SWEEP_STEP_DEG = 5.0
SWEEP_HOLD_DEG = {"elbow_flexion": 90.0}  # the other coordinates stay at the model's neutral pose
POSE_COLUMNS = ["pose", "set", "source", "frame"]


def task_frames(kinematics_dir: str | Path, model: Model, stride: int, offset: int = 0) -> pd.DataFrame:
    """Every `stride`-th frame of each task's identified kinematics, from frame `offset`."""
    frames = []
    for task in TASKS:
        path = Path(kinematics_dir) / task / "kinematics.csv"
        if not path.is_file():
            raise FileNotFoundError(f"kinematics of task {task!r} not found: {path}")
        k = pd.read_csv(path)
        rows = k.iloc[offset::stride]
        frames.append(pd.DataFrame({"set": "task", "source": task, "frame": rows.index.to_numpy(),
                                    **{c: rows[c].to_numpy() if c in k else 0.0 for c in model.coordinate_names}}))
    return pd.concat(frames, ignore_index=True)


def task_box(tasks: pd.DataFrame, model: Model) -> dict[str, tuple[float, float]]:
    """Per coordinate: the range the task frames span, widened by MARGIN_DEG, inside the model's limits."""
    box = {}
    for c in model.coordinates:
        if c.name not in MARGIN_DEG:
            continue
        m = np.deg2rad(MARGIN_DEG[c.name])
        box[c.name] = (max(tasks[c.name].min() - m, c.lower), min(tasks[c.name].max() + m, c.upper))
    return box


def box_sample(box: dict[str, tuple[float, float]], model: Model, n: int, seed: int) -> pd.DataFrame:
    """A Latin hypercube over the box (seeded: the same poses on every run)."""
    names = sorted(box)
    u = qmc.LatinHypercube(d=len(names), seed=seed).random(n)
    lo, hi = np.array([box[c][0] for c in names]), np.array([box[c][1] for c in names])
    values = dict(zip(names, (lo + u * (hi - lo)).T))
    return pd.DataFrame({"set": "train", "source": "box", "frame": np.arange(n),
                         **{c: values.get(c, np.zeros(n)) for c in model.coordinate_names}})


def jittered(frames: pd.DataFrame, model: Model, seed: int) -> pd.DataFrame:
    """Task frames moved by independent normal steps of JITTER_DEG (seeded), kept inside the model's limits."""
    rng = np.random.default_rng(seed)
    out = frames.assign(set="train", source="jittered_" + frames["source"])
    for c in model.coordinates:
        if c.name in JITTER_DEG:
            step = rng.normal(0.0, np.deg2rad(JITTER_DEG[c.name]), len(out))
            out[c.name] = np.clip(out[c.name] + step, c.lower, c.upper)
    return out


def sweeps(box: dict[str, tuple[float, float]], model: Model) -> pd.DataFrame:
    """One coordinate at a time over its box range, the others at the neutral pose (elbow at 90 deg)."""
    base = {c.name: c.neutral for c in model.coordinates}
    base.update({c: np.deg2rad(v) for c, v in SWEEP_HOLD_DEG.items()})
    parts = []
    for c in SWEPT:
        lo, hi = np.rad2deg(box[c])
        grid = np.deg2rad(np.arange(np.ceil(lo / SWEEP_STEP_DEG), np.floor(hi / SWEEP_STEP_DEG) + 1) * SWEEP_STEP_DEG)
        parts.append(pd.DataFrame({"set": "sweep", "source": c, "frame": np.arange(grid.size),
                                   **{n: grid if n == c else np.full(grid.size, base[n])
                                      for n in model.coordinate_names}}))
    return pd.concat(parts, ignore_index=True)


def reference_poses(kinematics_dir: str | Path, model: Model, n_train: int, stride: int, seed: int) -> pd.DataFrame:
    tasks = task_frames(kinematics_dir, model, stride)
    box = task_box(tasks, model)
    near = jittered(task_frames(kinematics_dir, model, stride, offset=stride // 2), model, seed)
    poses = pd.concat([box_sample(box, model, n_train, seed), near, tasks, sweeps(box, model)], ignore_index=True)
    poses.insert(0, "pose", np.arange(len(poses)))
    return poses
