"""The exported .osim, .mot and .sto read back by OpenSim 4.6 (in its own process) against our own model.

Measured on the default subject (python -m exomuscle.export.agreement): markers 2e-16 m; via-point paths
(variant corrected) lengths 2e-12 m and moment arms 5e-11 m (BRA: the tail of our logistic blend of BRA-2/3 at
the poses, 43+ deg from the threshold), 1e-16 m elsewhere; the wrapped variant's TRI cylinder: OpenSim's
wrapped length exceeds our closed-form geodesic (the exact shortest path, checked by brute force) by up to
2.3e-5 m (BRA at full extension, the deepest wrap) and its moment arm differs by up to 2.1e-4 m, where
OpenSim's computeMomentArm itself differs from the derivative of its own lengths by 1.5e-4 m (as
tests/muscles/test_reference.py found on arm26's BRA).
"""
import numpy as np
import pytest
from exomuscle.muscles.definition import MUSCLES, load_parameters, muscle_paths
from osim_fixtures import calibrated, exported, ours_at_poses  # noqa: F401  (fixtures)

EXACT = 1e-9  # m: same objects, same doubles
WRAP_LENGTH = 5e-5  # m: OpenSim's WrapCylinder path against our closed-form geodesic (measured 2.3e-5)
WRAP_MOMENT_ARM = 5e-4  # m (measured 2.1e-4)
FINITE_DIFFERENCE = 1e-8  # m: -dL/dq by central differences of OpenSim's lengths, step 1e-6 rad (measured 1e-10)
MOVING_POINT_MUSCLES = ("BIClong", "BICshort")


def osim(exported, label):
    return exported["probe"]["models"][label]


def test_opensim_reads_our_joints_coordinates_and_markers(model, exported):
    for label in exported["files"]:
        m = osim(exported, label)["model"]
        assert list(m["coordinates"]) == model.coordinate_names
        for c in model.coordinates:
            got = m["coordinates"][c.name]
            assert got["range"] == [c.lower, c.upper] and got["default"] == c.neutral
            assert got["motion_type"] == "1"  # Coordinate::Rotational
        assert {j: v["class"] for j, v in m["joints"].items()} == {
            "ground_thorax": "WeldJoint", **{j.name: "CustomJoint" for j in model.joints}}
        assert sorted(m["markers"]) == sorted(model.marker_names)
        assert m["gravity"] == [0.0, -9.81, 0.0]


def test_mass_properties_round_trip(model, exported):
    m = osim(exported, "corrected")["model"]
    assert m["total_mass"] == pytest.approx(sum(b.mass for b in model.inertia.values()), rel=1e-14)
    assert set(m["bodies"]) == set(model.inertia)
    for name, b in model.inertia.items():
        got = m["bodies"][name]
        I = np.asarray(b.inertia)
        assert got["mass"] == b.mass and got["com"] == list(b.com)
        assert got["moments"] == [I[0, 0], I[1, 1], I[2, 2]]
        assert got["products"] == [I[0, 1], I[0, 2], I[1, 2]]


@pytest.mark.parametrize("variant", ["corrected", "wrapped"])
def test_muscles_are_table_3_1_on_our_path_objects(exported, variant):
    m = osim(exported, variant)["model"]["muscles"]
    assert list(m) == list(MUSCLES)
    params = load_parameters()
    paths = muscle_paths(variant)
    for name in MUSCLES:
        got, p = m[name], params[name]
        assert got["class"] == "Millard2012EquilibriumMuscle"
        assert (got["max_isometric_force"], got["optimal_fiber_length"], got["tendon_slack_length"],
                got["pennation_angle_at_optimal"]) == (p.peak_force, p.optimal_fiber_length, p.tendon_slack_length,
                                                       p.pennation)
        path = paths[name]
        expected = ["MovingPathPoint" if pt.moving else "ConditionalPathPoint" if i in path.conditional
                    else "PathPoint" for i, pt in enumerate(path.points)]
        assert [c for _, c in got["points"]] == expected
        assert [n for n, _ in got["points"]] == [pt.label for pt in path.points]
        assert got["wraps"] == [w.name for w in path.wraps]
    if variant == "corrected":
        assert [c for _, c in m["BRA"]["points"]].count("ConditionalPathPoint") == 2
    else:
        assert all(m[n]["wraps"] == ["TRI"] for n in ("BRA", "TRIlong", "TRIlat", "TRImed"))


@pytest.mark.parametrize("label", ["corrected", "wrapped", "calibrated"])
def test_markers_at_every_pose(exported, ours_at_poses, label):
    for pose, mine in ours_at_poses[label].items():
        got = osim(exported, label)["poses"][pose]["markers"]
        err = max(np.linalg.norm(np.subtract(p, got[n])) for n, p in mine["markers"].items())
        assert err < EXACT, (label, pose, err)


@pytest.mark.parametrize("label", ["corrected", "calibrated"])
def test_via_point_lengths_and_moment_arms(model, exported, ours_at_poses, label):
    """Every muscle's length and its moment arm about every coordinate (elbow_flexion, pro_sup, the shoulder's...)
    at neutral, elbow 90 deg, a shoulder-elevated and a pronated pose."""
    for pose, mine in ours_at_poses[label].items():
        got = osim(exported, label)["poses"][pose]
        for m in MUSCLES:
            assert abs(got["lengths"][m] - mine["lengths"][m]) < EXACT, (pose, m)
            for c in model.coordinate_names:
                assert abs(got["moment_arms"][m][c] - mine["moment_arms"][m][c]) < EXACT, (pose, m, c)
            assert abs(got["length_derivatives"][m]["pro_sup"] - mine["moment_arms"][m]["pro_sup"]) < FINITE_DIFFERENCE


def _engaged(model, variant, poses):
    """Our own wrap engagement: the wrapped length differs from the same path without its cylinder."""
    from dataclasses import replace

    from exomuscle.model.symbolic import SymbolicModel
    from exomuscle.muscles.geometry import MuscleGeometry

    sym = SymbolicModel(model)
    paths = muscle_paths(variant)
    wrapped = MuscleGeometry(sym, variant, paths=paths)
    bare = MuscleGeometry(sym, variant, paths={k: replace(p, wraps=()) for k, p in paths.items()})
    return {pose: dict(zip(MUSCLES, (np.asarray(wrapped.lengths(q)) - np.asarray(bare.lengths(q))).ravel() > 1e-12))
            for pose, q in poses.items()}


def test_wrapped_variant(model, exported, ours_at_poses):
    """The TRI cylinder engages where ours does and agrees within the measured tolerance; paths it leaves alone
    agree exactly; the biceps' moving point gives OpenSim our -dL/dq about pro_sup."""
    engaged = _engaged(model, "wrapped", exported["poses"])
    flags = [e for p in engaged.values() for e in p.values()]
    assert any(flags) and not all(flags)
    for pose, mine in ours_at_poses["wrapped"].items():
        got = osim(exported, "wrapped")["poses"][pose]
        for m in MUSCLES:
            assert got["wrapped"][m] == engaged[pose][m], (pose, m)
            tol_l, tol_d = (WRAP_LENGTH, WRAP_MOMENT_ARM) if engaged[pose][m] else (EXACT, EXACT)
            assert abs(got["lengths"][m] - mine["lengths"][m]) < tol_l, (pose, m)
            assert abs(got["length_derivatives"][m]["pro_sup"] - mine["moment_arms"][m]["pro_sup"]) < FINITE_DIFFERENCE
            for c in model.coordinate_names:
                if c == "pro_sup" and m in MOVING_POINT_MUSCLES:
                    continue  # see test_opensim_moment_arm_misses_the_moving_point
                assert abs(got["moment_arms"][m][c] - mine["moment_arms"][m][c]) < tol_d, (pose, m, c)


def test_opensim_moment_arm_misses_the_moving_point(exported, ours_at_poses):
    """OpenSim 4.6's computeMomentArm about pro_sup for a MovingPathPoint on pro_sup is not -dL/dq of its own
    lengths (1.2-2.1 mm off at these poses), while those lengths, and their derivative, are ours to 1e-10 m. If an
    OpenSim upgrade fixes it, this fails: then compare computeMomentArm directly in test_wrapped_variant."""
    for pose, mine in ours_at_poses["wrapped"].items():
        got = osim(exported, "wrapped")["poses"][pose]
        for m in MOVING_POINT_MUSCLES:
            fd = got["length_derivatives"][m]["pro_sup"]
            assert abs(fd - mine["moment_arms"][m]["pro_sup"]) < FINITE_DIFFERENCE
            assert abs(got["moment_arms"][m]["pro_sup"] - fd) > 5e-4, (pose, m)


def test_mot_round_trip(model, exported):
    """TimeSeriesTable and Storage read the motion back: our coordinates' names, in degrees, every value exact."""
    table = exported["probe"]["tables"][exported["tables"]["mot"]]
    assert table["labels"] == model.coordinate_names
    assert set(table["labels"]) <= set(osim(exported, "corrected")["model"]["coordinates"])
    assert table["metadata"]["inDegrees"] == "yes" and table["storage_in_degrees"]
    assert table["storage_rows"] == exported["time"].size
    np.testing.assert_array_equal(table["time"], exported["time"])
    np.testing.assert_allclose(table["values"], np.rad2deg(exported["q"]), rtol=1e-15, atol=0)


@pytest.mark.parametrize("labels", ["forces", "forces_outputs"])
def test_forces_sto_round_trip(exported, labels):
    """Muscle forces named as ForceReporter names them (each muscle's record label) or by the path of each
    muscle's tendon_force output, read back exactly."""
    table = exported["probe"]["tables"][exported["tables"][labels]]
    muscles = osim(exported, "corrected")["model"]["muscles"]
    if labels == "forces":
        assert table["labels"] == [lab for m in MUSCLES for lab in muscles[m]["record_labels"]]
    else:
        assert table["labels"] == [f"/forceset/{m}|tendon_force" for m in MUSCLES]
        assert all("tendon_force" in muscles[m]["outputs"] for m in MUSCLES)
    assert table["metadata"]["inDegrees"] == "no"
    np.testing.assert_array_equal(table["time"], exported["time"])
    np.testing.assert_array_equal(table["values"], exported["forces"])


@pytest.mark.slow
@pytest.mark.parametrize("muscle_class", ["Thelen2003Muscle", "DeGrooteFregly2016Muscle"])
def test_other_muscle_classes(model, tmp_path, muscle_class):
    from exomuscle.export.agreement import pose_request, run_probe
    from exomuscle.export.osim import write_osim

    path = write_osim(model, tmp_path / "m.osim", muscle_class=muscle_class)
    got = run_probe(pose_request(model, {"m": path}, {"neutral": model.neutral}))["models"]["m"]
    params = load_parameters()
    for m in MUSCLES:
        assert got["model"]["muscles"][m]["class"] == muscle_class
        assert got["model"]["muscles"][m]["tendon_slack_length"] == params[m].tendon_slack_length
