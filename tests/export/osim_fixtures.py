"""The exported default model, read back by OpenSim 4.6 once per session, in its own interpreter (fixtures
imported by the tests that use them: a second conftest.py would shadow the root one's `from conftest import`)."""
import numpy as np
import pytest
from exomuscle.export.agreement import check_poses, ours, pose_request, run_probe
from exomuscle.export.motion import write_motion, write_muscle_forces
from exomuscle.export.osim import write_osim
from exomuscle.model.scaling import build_model, height_scales

VARIANTS = ("corrected", "wrapped")


def motion(model, n=21, rate_hz=100.0):
    """A short motion inside the joint ranges (every coordinate moves), rad."""
    t = np.arange(n) / rate_hz
    lo, hi = model.lower, model.upper
    mid, amp = (lo + hi) / 2, (hi - lo) / 4
    phase = np.linspace(0, np.pi, model.n_q)
    return t, mid + amp * np.sin(2 * np.pi * 2.0 * t[:, None] + phase)


@pytest.fixture(scope="session")
def calibrated(subject, markerset, model, tmp_path_factory):
    """A model.json as calibration writes one: functionally identified joints (a moved glenohumeral centre, a
    tilted elbow axis, as SCoRE and SARA give) and markers moved on their bones."""
    tilt = np.deg2rad(6.0)
    axis = np.asarray(model.joint("elbow").coordinates[0].axis)
    normal = np.cross(axis, [0.0, 1.0, 0.0])
    axis = np.cos(tilt) * axis + np.sin(tilt) * normal / np.linalg.norm(normal)
    gh = np.asarray(model.joint("glenohumeral").location) + [0.004, -0.003, 0.002]
    m = build_model(subject, height_scales(subject), markerset,
                    overrides={"glenohumeral": {"location": gh.tolist()}, "elbow": {"axis": axis.tolist()}})
    m = m.replace_marker_positions({"DELT": np.asarray(m.markers["DELT"].position) + [0.003, 0.01, -0.002]})
    path = tmp_path_factory.mktemp("calibration") / "model.json"
    m.to_json(path)
    return path


@pytest.fixture(scope="session")
def exported(model, calibrated, tmp_path_factory):
    """Paths of the exported files and what OpenSim made of them (one probe process for everything)."""
    d = tmp_path_factory.mktemp("export")
    files = {v: write_osim(model, d / f"model_{v}.osim", variant=v) for v in VARIANTS}
    files["calibrated"] = write_osim(calibrated, d / "model_calibrated.osim")  # from the model.json path
    t, q = motion(model)
    forces = np.random.default_rng(7).uniform(0, 500, (t.size, 7))
    tables = {"mot": write_motion(d / "q.mot", t, q, model),
              "forces": write_muscle_forces(d / "forces.sto", t, forces),
              "forces_outputs": write_muscle_forces(d / "forces_outputs.sto", t, forces, labels="outputs")}
    poses = check_poses(model)
    probe = run_probe(pose_request(model, files, poses, tables=tables.values(), derivatives=["pro_sup"]))
    return {"dir": d, "files": files, "tables": {k: str(v) for k, v in tables.items()}, "probe": probe,
            "poses": poses, "time": t, "q": q, "forces": forces}


@pytest.fixture(scope="session")
def ours_at_poses(model, calibrated, exported):
    from exomuscle.model.definition import Model

    out = {v: ours(model, v, exported["poses"]) for v in VARIANTS}
    out["calibrated"] = ours(Model.from_json(calibrated), "corrected", exported["poses"])
    return out
