"""The misalignment sweep (exo.misalignment): its points, the offset they put on the device's axes, the device
rebuilt from device.json (unchanged at zero offset, moved exactly by the offset otherwise, its loop still closed),
and the interpolation of the offset that reaches the study's C, on hand-made series."""
import numpy as np
import pandas as pd
import pytest
from exo_fixtures import study  # noqa: F401  (fixture)
from exomuscle.exo.device.architecture import study_device
from exomuscle.exo.device.definition import Device
from exomuscle.exo.device.dimensions import Alignment, AxisOffset
from exomuscle.exo.device.loop import Loop
from exomuscle.exo.device.symbolic import SymbolicDevice
from exomuscle.exo.misalignment.sweep import (
    ZERO,
    SweepPoint,
    against_thesis,
    axis_offset,
    misaligned_device,
    offset_reaching,
    point_named,
    sweep_points,
    swept_alignment,
)
from exomuscle.recordings.synthetic import joint_trajectory

ELBOW = {"roles": ["elbow_flexion"], "translation_direction": [0.0, 2.0, 0.0], "rotation_axis": [0.0, 0.0, 3.0]}
SHOULDER = {"roles": ["shoulder_abduction", "shoulder_flexion"], "translation_direction": [1.0, 0.0, 0.0],
            "rotation_axis": [1.0, 0.0, 0.0]}
SWEEP = {"groups": ["elbow", "shoulder"], "axes": {"elbow": ELBOW, "shoulder": SHOULDER}, "grid": "lines",
         "translation_mm": [0, 10, 20], "rotation_deg": [0, 2.5, 10]}


def test_lines_fold_the_zero_offsets_into_one_aligned_point():
    points = sweep_points(SWEEP)
    assert [(p.axis, p.name) for p in points] == [
        (ZERO, "aligned"), ("elbow", "t10_r0"), ("elbow", "t20_r0"), ("elbow", "t0_r2p5"), ("elbow", "t0_r10"),
        ("shoulder", "t10_r0"), ("shoulder", "t20_r0"), ("shoulder", "t0_r2p5"), ("shoulder", "t0_r10")]
    assert [p.line for p in points[:5]] == [ZERO, "translation", "translation", "rotation", "rotation"]


def test_a_grid_sweeps_every_pair_and_groups_pick_the_axes():
    points = sweep_points({**SWEEP, "grid": "grid", "groups": ["elbow"]})
    assert len(points) == 1 + 3 * 3 - 1
    assert SweepPoint("elbow", 20.0, 2.5) in points and {p.axis for p in points} == {ZERO, "elbow"}
    assert SweepPoint("elbow", 20.0, 2.5).line == "both"


@pytest.mark.parametrize("bad, message", [({"grid": "cube"}, "grid"), ({"groups": ["wrist"]}, "wrist")])
def test_a_bad_sweep_names_its_key(bad, message):
    with pytest.raises(ValueError, match=message):
        sweep_points({**SWEEP, **bad})


def test_an_offsets_folder_name_reads_back_to_its_point():
    for point in sweep_points({**SWEEP, "grid": "grid"}):
        assert point_named(point.axis, point.name) == point
    with pytest.raises(ValueError, match="t<mm>_r<deg>"):
        point_named("elbow", "ten_mm")


def test_the_offset_is_the_configured_distance_and_angle_along_unit_directions():
    off = axis_offset(SweepPoint("elbow", 20.0, 10.0), ELBOW)
    np.testing.assert_allclose(off.translation, [0.0, 0.020, 0.0], atol=1e-15)
    np.testing.assert_allclose(off.rotation, [0.0, 0.0, np.deg2rad(10.0)], atol=1e-15)
    with pytest.raises(ValueError, match="rotation_axis"):
        axis_offset(SweepPoint("elbow", 0.0, 5.0), {**ELBOW, "rotation_axis": [0.0, 0.0, 0.0]})
    # added to exo.alignment's offset of each role of the group, the other roles untouched
    base = Alignment({"elbow_flexion": AxisOffset((0.001, 0.0, 0.0)), "pro_sup": AxisOffset((0.0, 0.0, 0.002))})
    swept = swept_alignment(base, SweepPoint("elbow", 10.0, 0.0), SWEEP["axes"])
    np.testing.assert_allclose(swept.of("elbow_flexion").translation, [0.001, 0.010, 0.0], atol=1e-15)
    assert swept.of("pro_sup") == base.of("pro_sup")
    assert swept_alignment(base, SweepPoint(ZERO, 0.0, 0.0), SWEEP["axes"]) is base


def test_the_rebuilt_device_is_the_customised_one_at_zero_and_moved_by_the_offset_otherwise(study, model, sym,
                                                                                           tmp_path):
    device = study[0]
    device.to_json(tmp_path / "device.json")
    stored = Device.from_json(tmp_path / "device.json")
    same = misaligned_device(stored, model, SweepPoint(ZERO, 0.0, 0.0), SWEEP["axes"])
    assert same.joints == device.joints and same.cuts == device.cuts
    for link, inertia in device.inertia.items():
        assert same.inertia[link].mass == pytest.approx(inertia.mass, rel=1e-12)
    moved = misaligned_device(stored, model, SweepPoint("elbow", 20.0, 0.0), SWEEP["axes"])
    k = device.joint_index("elbow_motor")
    shift = np.subtract(moved.joints[k].axis_point, device.joints[k].axis_point)
    np.testing.assert_allclose(shift, [0.0, 0.020, 0.0], atol=1e-12)
    np.testing.assert_allclose(moved.joints[k].axis, device.joints[k].axis, atol=1e-12)
    expected = study_device(model, alignment=Alignment({"elbow_flexion": AxisOffset((0.0, 0.020, 0.0))}))
    assert moved.joints == expected.joints
    # the passive joints take the offset up: the loop still closes along E.FE
    _, q = joint_trajectory(model, "efe", 100.0)
    state = Loop(SymbolicDevice(moved, sym)).kinematics(q[::20], np.zeros_like(q[::20]), np.zeros_like(q[::20]))
    assert state.residual.max() < 1e-9


def test_the_offset_reaching_a_value_is_interpolated_between_the_points_that_bracket_it():
    assert offset_reaching([0, 10, 20], [5.0, 15.0, 25.0], 20.0) == pytest.approx(15.0)
    assert offset_reaching([0, 10, 20], [30.0, 10.0, 0.0], 20.0) == pytest.approx(5.0)
    assert offset_reaching([0, 10, 20], [5.0, 15.0, 25.0], 15.0) == 10.0
    assert np.isnan(offset_reaching([0, 10, 20], [5.0, 6.0, 7.0], 20.0))


def test_the_table_against_the_study_follows_each_line_from_the_aligned_point(tmp_path):
    rows = [("aligned", ZERO, 0, 0, 2.0, True), ("elbow", "translation", 10, 0, 4.0, True),
            ("elbow", "translation", 20, 0, 12.0, True), ("elbow", "rotation", 0, 5, 3.0, True),
            ("elbow", "rotation", 0, 10, 50.0, False)]
    table = pd.DataFrame([{"axis": a, "line": li, "offset_mm": t, "offset_deg": r, "task": "es", "cost": "cr",
                           "c_pct": c, "success": ok} for a, li, t, r, c, ok in rows])
    thesis = pd.DataFrame({"task": ["es"], "cost": ["cr"], "c_pct": [7.0]})
    out = against_thesis(table, thesis, tmp_path / "vs_thesis.csv").set_index("line")
    assert out.loc["translation", "offset_reaching_thesis_c"] == pytest.approx(10 + 10 * 3.0 / 8.0)
    assert out.loc["translation", "c_aligned_pct"] == 2.0 and out.loc["translation", "c_at_largest_pct"] == 12.0
    # the failed 10° solve is not interpolated through (it would give 5 + 5·4/47): NaN, and counted
    assert np.isnan(out.loc["rotation", "offset_reaching_thesis_c"]) and out.loc["rotation", "failed_solves"] == 1


def test_each_brace_model_follows_its_own_aligned_point(tmp_path):
    """Compliant braces' rows start from their own aligned solve, not the rigid braces' one."""
    rows = [("rigid", "aligned", ZERO, 0, 2.0), ("rigid", "elbow", "translation", 20, 12.0),
            ("bushing", "aligned", ZERO, 0, 6.0), ("bushing", "elbow", "translation", 20, 8.0)]
    table = pd.DataFrame([{"braces": b, "axis": a, "line": li, "offset_mm": t, "offset_deg": 0, "task": "es",
                           "cost": "cr", "c_pct": c, "success": True} for b, a, li, t, c in rows])
    thesis = pd.DataFrame({"task": ["es"], "cost": ["cr"], "c_pct": [7.0]})
    out = against_thesis(table, thesis, tmp_path / "vs_thesis.csv").set_index("braces")
    assert out.loc["rigid", "c_aligned_pct"] == 2.0 and out.loc["bushing", "c_aligned_pct"] == 6.0
    assert out.loc["rigid", "offset_reaching_thesis_c"] == pytest.approx(20 * 5.0 / 10.0)
    assert out.loc["bushing", "offset_reaching_thesis_c"] == pytest.approx(20 * 1.0 / 2.0)
