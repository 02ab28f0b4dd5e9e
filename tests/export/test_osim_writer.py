"""The .osim/.mot/.sto writers on their own (no OpenSim): determinism, exact numbers, refusals."""
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from exomuscle.core.io import read_mot
from exomuscle.export.motion import write_motion, write_muscle_forces
from exomuscle.export.osim import completed_axes, write_osim
from exomuscle.export.osim_muscles import cylinder_rotation
from exomuscle.export.xmltext import number
from exomuscle.model.numeric import rodrigues
from exomuscle.muscles.definition import MUSCLES, muscle_paths


def test_same_file_from_the_model_or_its_json(model, tmp_path):
    model.to_json(tmp_path / "model.json")
    a = write_osim(model, tmp_path / "a.osim").read_bytes()
    b = write_osim(tmp_path / "model.json", tmp_path / "b.osim").read_bytes()
    assert a == b and a.startswith(b'<?xml version="1.0" encoding="UTF-8" ?>\n<OpenSimDocument Version="40000">')


def test_document_holds_every_body_joint_marker_and_muscle(model, tmp_path):
    root = ET.parse(write_osim(model, tmp_path / "m.osim", variant="wrapped")).getroot()
    assert [b.get("name") for b in root.iter("Body")] == ["thorax"] + [j.child for j in model.joints]
    assert [j.get("name") for j in root.iter("CustomJoint")] == [j.name for j in model.joints]
    assert [c.get("name") for c in root.iter("Coordinate")] == model.coordinate_names
    assert [m.get("name") for m in root.iter("Marker")] == model.marker_names
    assert [m.get("name") for m in root.iter("Millard2012EquilibriumMuscle")] == list(MUSCLES)
    assert [w.get("name") for w in root.iter("WrapCylinder")] == ["TRI"]


def test_numbers_read_back_exactly():
    for x in (0.1, -1e-300, 2.0 / 3.0, 0.08726646259971647, 1e22):
        assert float(number(x)) == x
    assert number(-0.0) == "0.0"
    with pytest.raises(ValueError, match="finite"):
        number(float("inf"))


def test_unused_rotation_axes_complete_an_independent_set(model):
    for joint in model.joints:
        axes = completed_axes([c.axis for c in joint.coordinates])
        assert len(axes) == 3 and abs(np.linalg.det(np.array(axes))) > 0.1
        np.testing.assert_array_equal(axes[: len(joint.coordinates)], [c.axis for c in joint.coordinates])


def test_cylinder_rotation_puts_its_axis_where_ours_is():
    w = muscle_paths("wrapped")["TRIlong"].wraps[0]
    a, b, c = cylinder_rotation(w.axis)
    R = rodrigues([1, 0, 0], a) @ rodrigues([0, 1, 0], b) @ rodrigues([0, 0, 1], c)
    np.testing.assert_allclose(R[:, 2], w.axis, atol=1e-15)


def test_writer_refuses_unknown_variant_and_class(model, tmp_path):
    with pytest.raises(ValueError, match="variant"):
        write_osim(model, tmp_path / "m.osim", variant="smooth")
    with pytest.raises(ValueError, match="muscle class"):
        write_osim(model, tmp_path / "m.osim", muscle_class="HillMuscle")


def test_mot_in_degrees_with_the_model_coordinates(model, tmp_path):
    t = np.array([0.0, 0.01, 0.02])
    q = np.tile(model.neutral, (3, 1)) + np.linspace(0, 0.5, 3)[:, None]
    df, header = read_mot(write_motion(tmp_path / "q.mot", t, q, model))
    assert header["inDegrees"] is True and header["nRows"] == 3 and header["nColumns"] == model.n_q + 1
    assert list(df.columns) == ["time", *model.coordinate_names]
    np.testing.assert_array_equal(df[model.coordinate_names].to_numpy(), np.rad2deg(q))
    mapping = dict(zip(model.coordinate_names, q.T))
    assert write_motion(tmp_path / "q2.mot", t, mapping, model).read_text() == (tmp_path / "q.mot").read_text()


def test_writers_refuse_what_the_model_does_not_have(model, tmp_path):
    t = np.array([0.0, 0.01])
    with pytest.raises(ValueError, match="shape"):
        write_motion(tmp_path / "q.mot", t, np.zeros((2, model.n_q - 1)), model)
    with pytest.raises(ValueError, match="missing columns"):
        write_motion(tmp_path / "q.mot", t, {"elbow_flexion": np.zeros(2)}, model)
    with pytest.raises(ValueError, match="unknown muscles"):
        write_muscle_forces(tmp_path / "f.sto", t, np.zeros((2, 1)), muscles=["DELT1"])
    with pytest.raises(ValueError, match="force labels"):
        write_muscle_forces(tmp_path / "f.sto", t, np.zeros((2, 7)), labels="moco")


def test_bones_run_from_each_body_origin_to_its_child_joints(model):
    from exomuscle.export.osim_geometry import bone_ends, y_onto

    ends = bone_ends(model)
    assert set(ends) == {"clavicle", "scapula", "humerus", "ulna", "radius", "hand"}
    for body, bones in ends.items():
        for _, end in bones:
            a, b, c = y_onto(end)
            R = rodrigues([1, 0, 0], a) @ rodrigues([0, 1, 0], b) @ rodrigues([0, 0, 1], c)
            np.testing.assert_allclose(R[:, 1], end / np.linalg.norm(end), atol=1e-15)
