"""The device attached to the subject, exported as .osim and assembled by OpenSim 4.6 (its own interpreter) at a
frame of ES: with the user's coordinates set, the device's free to satisfy the constraints and started off the closure, OpenSim's assembler closes
the braces and the four-bar where our Newton does, every device body within a millimetre (and 1e-3 in rotation)."""
import importlib.util
import json
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from exomuscle.exo.device.architecture import study_device
from exomuscle.exo.device.loop import Loop
from exomuscle.exo.device.symbolic import SymbolicDevice
from exomuscle.export.osim_device import device_name, euler_xyz, model_with_device, write_osim_with_device
from exomuscle.recordings.synthetic import joint_trajectory

# OpenSim runs in its own interpreter only (its libcasadi clashes with casadi's): look for it without importing it
pytestmark = pytest.mark.skipif(importlib.util.find_spec("opensim") is None, reason="opensim 4.6 is not installed")


def probe(request: dict, tmp_path) -> dict:
    req, out = tmp_path / "request.json", tmp_path / "out.json"
    req.write_text(json.dumps(request))
    proc = subprocess.run([sys.executable, "-m", "exomuscle.export.probe_device", str(req), str(out)],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(out.read_text())


@pytest.fixture(scope="module")
def case(model, sym, tmp_path_factory):
    device = study_device(model)
    sdev = SymbolicDevice(device, sym)
    loop = Loop(sdev)
    _, q_task = joint_trajectory(model, "es", 100.0)
    q_u = q_task[200]
    q_v = loop.kinematics(q_u[None], np.zeros((1, model.n_q)), np.zeros((1, model.n_q))).q_v[0]
    frames = np.asarray(sdev.link_frames()(q_v))
    ours = {link: (frames[:9, k].reshape(3, 3), frames[9:, k]) for k, link in enumerate(device.links)}
    path = write_osim_with_device(model, device, tmp_path_factory.mktemp("device") / "with_device.osim")
    return device, q_u, q_v, ours, path


def test_the_file_holds_the_device(case, model):
    device, _, _, _, path = case
    root = ET.parse(path).getroot().find("Model")
    bodies = [b.get("name") for b in root.find("BodySet/objects")]
    assert bodies[:7] == ["thorax"] + [j.child for j in model.joints]
    assert bodies[7:] == [device_name(link) for link in device.links]
    joints = root.find("JointSet/objects")
    assert len(joints) == 1 + len(model.joints) + 1 + device.n_q
    constraints = root.find("ConstraintSet/objects")
    assert [c.tag for c in constraints] == ["WeldConstraint", "WeldConstraint", "PointConstraint"]
    masses = sum(float(b.find("mass").text) for b in root.find("BodySet/objects") if b.get("name").startswith("exo_"))
    assert masses == pytest.approx(device.mass, rel=1e-9)
    R = np.asarray(device.cuts[0].rotation)
    a, b, c = euler_xyz(R)
    rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
    rz = np.array([[np.cos(c), -np.sin(c), 0], [np.sin(c), np.cos(c), 0], [0, 0, 1]])
    np.testing.assert_allclose(rx @ ry @ rz, R, atol=1e-12)  # body-fixed X-Y-Z, OpenSim's convention
    assert model_with_device(model, device).find("Model").get("name") == f"exomuscle_with_{device.name}"


def test_opensim_assembles_the_device_where_our_loop_closes(case, model, tmp_path):
    device, q_u, q_v, ours, path = case
    start = q_v + np.where([j.kind == "prismatic" for j in device.joints], 0.003, 0.03)
    coordinates = {**dict(zip(model.coordinate_names, map(float, q_u))),
                   **{device_name(j.name): float(v) for j, v in zip(device.joints, start)}}
    got = probe({"model": str(path), "coordinates": coordinates, "free": [device_name(j.name) for j in device.joints],
                 "bodies": [device_name(link) for link in device.links]}, tmp_path)
    assert got["assembled"], got.get("error")
    assert got["n_constraints"] == 3
    for c, v in zip(model.coordinate_names, q_u):
        assert got["coordinates"][c] == pytest.approx(v, abs=1e-9)  # the user stays
    worst = 0.0
    for link in device.links:
        R, p = ours[link]
        theirs = got["bodies"][device_name(link)]
        worst = max(worst, float(np.linalg.norm(np.asarray(theirs["p"]) - p)))
        assert np.abs(np.asarray(theirs["R"]) - R).max() < 1e-3, link
    print(f"worst device body position difference after OpenSim's assembly: {1e3 * worst:.2e} mm")
    assert worst < 1e-3
    assembled = np.array([got["coordinates"][device_name(j.name)] for j in device.joints])
    assert np.abs(assembled - q_v).max() < 1e-3  # back from the 0.03 rad start to Newton's closure
