"""Reference lengths and moment arms of the MoBL-derived muscles, computed by OpenSim on MoBL-ARMS itself at
the project's poses, plus what the project's paths are built from (path points, parameters).

Run `python -m exomuscle.muscles.shoulder.reference --data-dir ../shared/holzbaur
--kinematics-dir results/kinematics/synthetic --out-dir resources/shoulder` to regenerate the committed
files; the model file is never copied (MoBL-ARMS: non-commercial licence, cite Saul et al. 2015 and
McFarland et al. 2019), only numbers derived from it.

Each pose is matched in MoBL by the bones' orientations (pose_map). Lengths are `Muscle.getLength`. Moment
arms are about the project's coordinates, in OpenSim's convention r = -dL/dq, by central differences of
OpenSim's length along each project coordinate mapped into MoBL poses: computeMomentArm about MoBL's globe
angles would need the map's Jacobian, which is singular where MoBL's shoulder_elv is near zero.

Imports OpenSim, never CasADi (see exomuscle.muscles.reference): run it in its own process.
"""
from __future__ import annotations

import argparse
import datetime as dt
import json
import logging
import math
from pathlib import Path

import numpy as np
import pandas as pd

from exomuscle.muscles.reference import opensim_version, sha256
from exomuscle.muscles.shoulder.definition import MOMENT_COORDINATES, MUSCLES, PATH_BODIES, reference_model
from exomuscle.muscles.shoulder.pose_map import CHECKED_BODIES, MoblPoser
from exomuscle.muscles.shoulder.poses import POSE_COLUMNS, TASKS, reference_poses

log = logging.getLogger("exomuscle.muscles.shoulder.reference")

MODEL_FILE = "MoBL_ARMS_module6_7_CMC.osim"
FD_STEP = 1e-3  # rad
N_TRAIN = 400
TASK_STRIDE = 4
SEED = 30
FLOAT_FORMAT = "%.10g"
REFERENCE_COLUMNS = ["pose", "muscle", "length_m", "straight_length_m",
                     *[f"moment_arm_{c}_m" for c in MOMENT_COORDINATES]]


def _geometry_path(osim, muscle):
    return osim.GeometryPath.safeDownCast(muscle.getPath())


def path_points(poser: MoblPoser) -> tuple[pd.DataFrame, dict]:
    """Each muscle's fixed and moving path points (moving ones at the current pose), in MoBL's bone frames,
    which are the project's; conditional points are left out and described instead."""
    osim, rows, described = poser.osim, [], {}
    for muscle in MUSCLES:
        mu = poser.mobl.getMuscles().get(muscle)
        gp = _geometry_path(osim, mu)
        pps, order, info = gp.getPathPointSet(), 0, {"path_points": [], "wrap_objects": []}
        for i in range(pps.getSize()):
            p = pps.get(i)
            body = p.getParentFrame().getName()
            item = {"name": p.getName(), "type": p.getConcreteClassName(), "body": body}
            if cond := osim.ConditionalPathPoint.safeDownCast(p):
                item.update(coordinate=cond.getCoordinate().getName(),
                            active_range_deg=[math.degrees(cond.get_range(0)), math.degrees(cond.get_range(1))],
                            in_via_points=False)
                info["path_points"].append(item)
                continue
            if body not in PATH_BODIES:
                raise ValueError(f"{muscle}: path point {p.getName()} on {body}, not a body of the project's model")
            loc = p.getLocation(poser.state)
            kind = "fixed"
            if moving := osim.MovingPathPoint.safeDownCast(p):
                kind = "moving"
                item["coordinates_xyz"] = [moving.getXCoordinate().getName(), moving.getYCoordinate().getName(),
                                           moving.getZCoordinate().getName()]
            item["in_via_points"] = True
            info["path_points"].append(item)
            order += 1
            rows.append({"muscle": muscle, "order": order, "point": p.getName(), "body": body, "kind": kind,
                         "x": loc.get(0), "y": loc.get(1), "z": loc.get(2)})
        ws = gp.getWrapSet()
        for i in range(ws.getSize()):
            w = ws.get(i)
            wo = w.getWrapObject()
            info["wrap_objects"].append({"wrap_object": wo.getName(), "type": wo.getConcreteClassName(),
                                         "body": wo.getFrame().getName(), "method": w.getMethodName(),
                                         "path_point_range": [w.get_range(0), w.get_range(1)]})
        described[muscle] = info
    return pd.DataFrame(rows), described


def parameters(poser: MoblPoser) -> pd.DataFrame:
    rows = []
    for muscle in MUSCLES:
        mu = poser.mobl.getMuscles().get(muscle)
        rows.append({"muscle": muscle, "max_isometric_force_N": mu.getMaxIsometricForce(),
                     "optimal_fiber_length_m": mu.getOptimalFiberLength(),
                     "tendon_slack_length_m": mu.getTendonSlackLength(),
                     "pennation_at_optimal_deg": math.degrees(mu.getPennationAngleAtOptimalFiberLength()),
                     "muscle_class": mu.getConcreteClassName()})
    return pd.DataFrame(rows)


def _engaged_wraps(poser: MoblPoser) -> dict[str, set[str]]:
    osim, out = poser.osim, {}
    for muscle in MUSCLES:
        cp = _geometry_path(osim, poser.mobl.getMuscles().get(muscle)).getCurrentPath(poser.state)
        out[muscle] = {wp.getWrapObject().getName() for i in range(cp.getSize())
                       if (wp := osim.PathWrapPoint.safeDownCast(cp.get(i)))}
    return out


def straight_lengths(poser: MoblPoser) -> np.ndarray:
    """OpenSim's path without its wrap objects: the active path points (moving ones where they are now)
    joined by straight lines. Length minus this is what the wrapping adds."""
    osim, out = poser.osim, []
    for muscle in MUSCLES:
        pps = _geometry_path(osim, poser.mobl.getMuscles().get(muscle)).getPathPointSet()
        points = []
        for i in range(pps.getSize()):
            p = pps.get(i)
            if not p.isActive(poser.state):
                continue
            g = p.getLocationInGround(poser.state)
            points.append([g.get(0), g.get(1), g.get(2)])
        out.append(float(np.sum(np.linalg.norm(np.diff(np.array(points), axis=0), axis=1))))
    return np.array(out)


def at_pose(poser: MoblPoser, q: np.ndarray, guess: dict | None):
    """(matched pose, lengths and straight lengths (n_muscles,) each, moment arms (n_muscles, n_coordinates),
    engaged wraps) at q."""
    names = poser.model.coordinate_names
    matched = poser.match(q, guess)
    lengths = poser.lengths(MUSCLES)
    straight = straight_lengths(poser)
    engaged = _engaged_wraps(poser)
    arms = np.empty((len(MUSCLES), len(MOMENT_COORDINATES)))
    for j, c in enumerate(MOMENT_COORDINATES):
        step = np.zeros_like(q)
        step[names.index(c)] = FD_STEP
        poser.match(q + step, matched.mobl)
        plus = poser.lengths(MUSCLES)
        poser.match(q - step, matched.mobl)
        arms[:, j] = -(plus - poser.lengths(MUSCLES)) / (2 * FD_STEP)
    return matched, lengths, straight, arms, engaged


def reference_tables(osim_path: str | Path, kinematics_dir: str | Path, n_train: int = N_TRAIN,
                     stride: int = TASK_STRIDE, seed: int = SEED):
    """(via points, parameters, poses, reference, provenance)."""
    model = reference_model()
    poser = MoblPoser(osim_path, model)
    names = model.coordinate_names
    neutral = model.neutral.copy()
    neutral[names.index("elbow_flexion")] = np.deg2rad(90.0)
    frozen = poser.match(neutral)
    points, described = path_points(poser)
    params = parameters(poser)
    poses = reference_poses(kinematics_dir, model, n_train, stride, seed)
    rows, pose_rows, engaged_counts = [], [], {m: {} for m in MUSCLES}
    guess = None
    for k, pose in enumerate(poses.itertuples(index=False)):
        q = np.array([getattr(pose, n) for n in names])
        if k and poses["source"].iat[k] != poses["source"].iat[k - 1]:
            guess = None
        matched, lengths, straight, arms, engaged = at_pose(poser, q, guess)
        guess = matched.mobl
        pose_rows.append({**{f"mobl_{n}": v for n, v in sorted(matched.mobl.items())},
                          **{f"residual_{b}_deg": matched.residual_deg[b] for b in CHECKED_BODIES},
                          "residual_humerus_in_scapula_deg": matched.humerus_in_scapula_deg,
                          **{f"origin_residual_{b}_m": matched.origin_residual_m[b] for b in CHECKED_BODIES}})
        for i, muscle in enumerate(MUSCLES):
            rows.append([pose.pose, muscle, lengths[i], straight[i], *arms[i]])
            if pose.set == "task":
                for w in engaged[muscle]:
                    engaged_counts[muscle][w] = engaged_counts[muscle].get(w, 0) + 1
        if k % 100 == 0:
            log.info("pose %d/%d", k, len(poses))
    poses = pd.concat([poses, pd.DataFrame(pose_rows)], axis=1)
    reference = pd.DataFrame(rows, columns=REFERENCE_COLUMNS)
    n_task = int((poses["set"] == "task").sum())
    for muscle in MUSCLES:
        described[muscle]["wrap_engaged_share_of_task_poses"] = {
            w: round(n / n_task, 4) for w, n in sorted(engaged_counts[muscle].items())}
    kin = {t: {"file": str(Path(kinematics_dir) / t / "kinematics.csv"),
               "sha256": sha256(Path(kinematics_dir) / t / "kinematics.csv")} for t in TASKS}
    provenance = {
        "generator": "exomuscle.muscles.shoulder.reference (python -m exomuscle.muscles.shoulder.reference)",
        "source": {"file": Path(osim_path).name, "sha256": sha256(osim_path),
                   "licence": "MoBL-ARMS: non-commercial use only; cite Saul et al. 2015 CMBBE 18:1445-58 and "
                              "McFarland et al. 2019 J Biomech Eng 141:051006"},
        "opensim_version": opensim_version(),
        "date_utc": dt.datetime.now(dt.timezone.utc).replace(microsecond=0).isoformat(),
        "kinematics": kin,
        "sampling": {"n_train": n_train, "task_stride": stride, "seed": seed, "fd_step_rad": FD_STEP},
        "moving_points_frozen_at": {"project_pose_rad": dict(zip(names, map(float, neutral))),
                                    "mobl_pose_rad": frozen.mobl},
        "conventions": {
            "length_m": "Muscle.getLength at the matched MoBL pose",
            "straight_length_m": "the same path's active points joined by straight lines (no wrap objects); "
                                 "length_m - straight_length_m is what the wrapping adds",
            "moment_arm_<coordinate>_m": "-dL/dq about the project's coordinate (OpenSim's sign), central "
                                         f"difference of getLength, step {FD_STEP} rad, each side re-matched",
            "poses": "set train (Latin hypercube over the tasks' box, and jittered task frames interleaved with "
                     "the validation frames), task (every n-th frame of each task: validation), sweep (one "
                     "coordinate at a time); coordinates in rad",
        },
        "muscles": described,
    }
    return points, params, poses, reference, provenance


def write_tables(out_dir: str | Path, points, params, poses, reference, provenance) -> None:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for name, table in (("via_points.csv", points), ("parameters.csv", params), ("poses.csv", poses),
                        ("reference.csv", reference)):
        table.to_csv(out / name, index=False, float_format=FLOAT_FORMAT, lineterminator="\n")
    (out / "reference.provenance.json").write_text(json.dumps(provenance, indent=2) + "\n")


def read_reference(directory: str | Path) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(poses, reference) from a folder written by write_tables."""
    directory = Path(directory)
    poses, reference = pd.read_csv(directory / "poses.csv"), pd.read_csv(directory / "reference.csv")
    if list(reference.columns) != REFERENCE_COLUMNS:
        raise ValueError(f"{directory / 'reference.csv'}: columns {list(reference.columns)}, expected {REFERENCE_COLUMNS}")
    if list(poses.columns[:len(POSE_COLUMNS)]) != POSE_COLUMNS:
        raise ValueError(f"{directory / 'poses.csv'}: first columns must be {POSE_COLUMNS}")
    return poses, reference


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data-dir", default="../shared/holzbaur", help=f"folder with {MODEL_FILE}")
    ap.add_argument("--kinematics-dir", default="results/kinematics/synthetic",
                    help="folder with <task>/kinematics.csv for the tasks " + ", ".join(TASKS))
    ap.add_argument("--out-dir", default="resources/shoulder")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    tables = reference_tables(Path(args.data_dir) / MODEL_FILE, args.kinematics_dir)
    write_tables(args.out_dir, *tables)
    log.info("wrote %s (%d poses x %d muscles)", args.out_dir, len(tables[2]), len(MUSCLES))


if __name__ == "__main__":
    main()
