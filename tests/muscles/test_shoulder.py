"""MoBL-derived shoulder muscles: sign conventions on a hand-computed hinge, the pose matching recorded with
the committed reference, and our paths against OpenSim's at task poses."""
import json

import numpy as np
import pandas as pd
import pytest
from exomuscle.core.resources import resource
from exomuscle.model.definition import Coordinate, Joint, Model
from exomuscle.model.symbolic import SymbolicModel
from exomuscle.muscles.shoulder.definition import (
    MUSCLES,
    PATH_BODIES,
    Correction,
    broken_reference,
    load_corrections,
    load_parameters,
    validated_coordinates,
    via_points,
)
from exomuscle.muscles.shoulder.definition import reference_model
from exomuscle.muscles.shoulder.geometry import ShoulderGeometry
from exomuscle.muscles.shoulder.pose_map import CHECKED_BODIES
from exomuscle.muscles.shoulder.reference import read_reference
from exomuscle.muscles.shoulder.validation import LENGTH_GOAL_PCT, our_curves, validation_table
from exomuscle.muscles.validation import relative_rmse_pct

REF_DIR = resource("shoulder")
# OpenSim's SUP wraps around the far side of its cylinder over most of the tasks' forearm rotation, so it has
# no usable reference there and no correction; its straight path is not held to the goal (see the README).
UNFITTED = "SUP"
D, ARM = 0.04, 0.25  # hinge case: origins 4 cm in front of / behind the joint, insertion 25 cm down the arm


def hinge_model() -> Model:
    """One hinge about z at the thorax origin: positive angle swings the arm (its -y axis) forward (+x)."""
    joint = Joint("hinge", "thorax", "humerus", (0.0, 0.0, 0.0),
                  (Coordinate("shoulder_flexion", (0.0, 0.0, 1.0), -3.0, 3.0, 0.0),))
    return Model((joint,), {}, {}, {"thorax": 1.0, "humerus": 1.0})


def hinge_geometry(corrections=None) -> ShoulderGeometry:
    from exomuscle.muscles.shoulder.definition import ViaPoint

    insertion = ViaPoint("humerus", (0.0, -ARM, 0.0), "insertion")
    points = {"ANT": (ViaPoint("thorax", (D, 0.0, 0.0), "anterior origin"), insertion),
              "POST": (ViaPoint("thorax", (-D, 0.0, 0.0), "posterior origin"), insertion)}
    return ShoulderGeometry(SymbolicModel(hinge_model()), points, corrections or {}, names=("ANT", "POST"))


@pytest.mark.parametrize("theta", np.deg2rad([-40.0, 0.0, 30.0, 90.0]))
def test_hinge_moment_arms_follow_opensim_sign(theta):
    """L^2 = l^2 + d^2 -/+ 2 l d sin(theta): the anterior muscle shortens with flexion, so its moment arm
    -dL/dtheta = +l d cos(theta) / L is positive (a flexor), the posterior one's negative."""
    geo = hinge_geometry()
    L = np.asarray(geo.lengths([theta])).ravel()
    d = np.asarray(geo.moment_arms([theta])).ravel()
    for k, sign in enumerate((+1, -1)):
        expected_L = np.sqrt(ARM**2 + D**2 - sign * 2 * ARM * D * np.sin(theta))
        assert L[k] == pytest.approx(expected_L, rel=1e-12)
        assert d[k] == pytest.approx(sign * ARM * D * np.cos(theta) / expected_L, rel=1e-12, abs=1e-15)
    if abs(theta) < np.pi / 2 - 1e-6:
        assert d[0] > 0 > d[1]


def test_hinge_correction_adds_its_derivative():
    """A correction c (q - q0)^2 lengthens the path by that and changes the moment arm by -2 c (q - q0)."""
    c, q0, theta = 0.03, 0.2, 0.7
    corr = Correction(("shoulder_flexion",), (q0,), ((2,),), (c,), "humerus")
    bare, corrected = hinge_geometry(), hinge_geometry({"ANT": corr})
    dL = np.asarray(corrected.lengths([theta]) - bare.lengths([theta])).ravel()
    dd = np.asarray(corrected.moment_arms([theta]) - bare.moment_arms([theta])).ravel()
    assert dL == pytest.approx([c * (theta - q0) ** 2, 0.0], abs=1e-15)
    assert dd == pytest.approx([-2 * c * (theta - q0), 0.0], abs=1e-15)


@pytest.fixture(scope="module")
def committed():
    poses, reference = read_reference(REF_DIR)
    return poses, reference


@pytest.fixture(scope="module")
def geometry():
    return ShoulderGeometry(SymbolicModel(reference_model()))


def test_resources_come_from_the_osim(committed):
    prov = json.loads((REF_DIR / "reference.provenance.json").read_text())
    assert len(prov["source"]["sha256"]) == 64 and "non-commercial" in prov["source"]["licence"]
    points, params = via_points(), load_parameters()
    assert set(points) == set(params) == set(MUSCLES)
    assert {p.body for pts in points.values() for p in pts} <= set(PATH_BODIES)
    assert all(len(pts) >= 2 for pts in points.values())
    for p in params.values():
        assert p.peak_force > 0 and p.optimal_fiber_length > 0 and p.tendon_slack_length > 0
        assert 0 <= p.pennation < np.deg2rad(30)
    corrections = load_corrections()
    for muscle, c in corrections.items():
        assert set(validated_coordinates(muscle)) <= set(c.coordinates)
        assert len(c.exponents) == len(c.coefficients) and all(len(e) == len(c.coordinates) for e in c.exponents)


def test_pose_matching_recorded(committed):
    """Every reference pose has MoBL's bones where the project's are: orientations (solved for) to 1e-6 deg,
    and origins (not solved for: the frames' sameness) to a micrometre."""
    poses, _ = committed
    for body in CHECKED_BODIES:
        assert poses[f"residual_{body}_deg"].max() < 1e-6, body
        assert poses[f"origin_residual_{body}_m"].max() < 1e-6, body
    assert poses["residual_humerus_in_scapula_deg"].max() < 1e-6
    assert (poses["mobl_shoulder_elv"] >= 0).all()
    # the phantom bodies undo their parents, as MoBL's own couplers make them
    for phantom, parent in (("unrotscap_r2", "sternoclavicular_r2"), ("unrothum_r1", "acromioclavicular_r1")):
        assert np.allclose(poses[f"mobl_{phantom}"], -poses[f"mobl_{parent}"])
    assert set(poses["set"]) == {"train", "task", "sweep"}
    assert set(poses[poses["set"] == "task"]["source"]) == {"efe", "es", "zc", "ar"}


def test_fitted_poses_exclude_the_validation_frames(committed):
    """The jittered training frames sit between the validation frames, never on them, and differ from them."""
    from exomuscle.muscles.shoulder.poses import TASKS
    from exomuscle.muscles.shoulder.reference import TASK_STRIDE

    poses, _ = committed
    task, train = poses[poses["set"] == "task"], poses[poses["set"] == "train"]
    assert (task["frame"] % TASK_STRIDE == 0).all()
    for t in TASKS:
        jittered = train[train["source"] == f"jittered_{t}"]
        assert len(jittered) > 0 and (jittered["frame"] % TASK_STRIDE == TASK_STRIDE // 2).all()
        assert not set(jittered["frame"]) & set(task[task["source"] == t]["frame"])
    q_task = task[["shoulder_flexion", "shoulder_abduction", "shoulder_rotation"]].to_numpy()
    q_train = train[["shoulder_flexion", "shoulder_abduction", "shoulder_rotation"]].to_numpy()
    nearest = np.min(np.linalg.norm(q_task[:, None] - q_train[None], axis=2), axis=1)
    assert nearest.min() > 1e-6


def test_moment_arm_is_minus_our_length_derivative(geometry, committed):
    poses, _ = committed
    model = geometry.sym.model
    q = poses[poses["set"] == "task"][model.coordinate_names].to_numpy()[::40]
    h = 1e-6
    L, d = geometry.evaluate(q)
    for c in ("shoulder_flexion", "shoulder_abduction", "shoulder_rotation", "pro_sup"):
        k = model.coordinate_index(c)
        step = np.zeros(model.n_q)
        step[k] = h
        fd = -(geometry.evaluate(q + step)[0] - geometry.evaluate(q - step)[0]) / (2 * h)
        assert np.abs(fd - d[:, :, k]).max() < 1e-7, c


def test_lengths_match_opensim_at_task_poses(geometry, committed):
    """At a few frames of every task, each muscle's length meets the validation's goal (rRMSE) against OpenSim's
    where OpenSim's own path is usable, no frame is off by more than twice that, and each large moment arm
    has OpenSim's sign."""
    poses, reference = committed
    tasks = poses[poses["set"] == "task"]
    picked = pd.concat([g.iloc[[0, len(g) // 3, 2 * len(g) // 3]] for _, g in tasks.groupby("source")])
    curves = our_curves(geometry, picked, reference)
    checked = 0
    sup = curves[curves["muscle"] == UNFITTED]
    assert sup["reference_broken"].mean() > 0.5
    for muscle in MUSCLES:
        if muscle == UNFITTED:
            continue
        c = curves[(curves["muscle"] == muscle) & ~curves["reference_broken"]]
        ours, ref = c["length_m"].to_numpy(), c["reference_length_m"].to_numpy()
        assert relative_rmse_pct(ours, ref) < LENGTH_GOAL_PCT, muscle
        assert (100 * np.abs(ours - ref) / ref).max() < 2 * LENGTH_GOAL_PCT, muscle
        for k in validated_coordinates(muscle):
            ref, ours = c[f"reference_moment_arm_{k}_m"], c[f"moment_arm_{k}_m"]
            large = ref.abs() > 0.02  # a main action of the muscle
            assert (np.sign(ours[large]) == np.sign(ref[large])).all(), (muscle, k)
            checked += int(large.sum())
    assert checked > 20


def test_validation_table_on_tasks(geometry, committed):
    poses, reference = committed
    curves = our_curves(geometry, poses[poses["set"] == "task"], reference)
    prov = json.loads((REF_DIR / "corrections.provenance.json").read_text())
    table = validation_table(curves, {m: i["choice"] for m, i in prov["muscles"].items()})
    assert table["muscle"].tolist() == list(MUSCLES)
    assert (table["n_poses"] + table["n_no_reference"] == len(poses[poses["set"] == "task"])).all()
    rows = table.set_index("muscle")
    for muscle in MUSCLES:
        ref = reference[reference["muscle"] == muscle].set_index("pose").loc[poses[poses["set"] == "task"]["pose"]]
        assert rows.loc[muscle, "n_broken"] + rows.loc[muscle, "n_no_reference"] == broken_reference(ref, muscle).sum()
    fitted = rows.drop(index=UNFITTED)
    assert (fitted["usable_length_rrmse_pct"] <= LENGTH_GOAL_PCT).all()
    assert rows.loc[UNFITTED, "path"].startswith("via points (reference broken")


def test_uniformly_scaled_model_scales_lengths_and_moment_arms(geometry, committed):
    """Every bone, joint offset and correction scales with its bone, so a model scaled by s throughout has
    s times the lengths and moment arms."""
    from exomuscle.model.scaling import GROUPS, Subject, build_model

    s = 1.1
    scaled = build_model(Subject("male", 75.0, 1.75), {g: s for g in GROUPS}, {"markers": {}}, with_inertia=False)
    poses, _ = committed
    q = poses[poses["set"] == "task"][scaled.coordinate_names].to_numpy()[::25]
    L, d = geometry.evaluate(q)
    Ls, ds = ShoulderGeometry(SymbolicModel(scaled)).evaluate(q)
    assert np.allclose(Ls, s * L, rtol=1e-12, atol=0)
    assert np.allclose(ds, s * d, rtol=1e-10, atol=1e-14)
