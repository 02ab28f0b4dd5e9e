"""Segment lengths from a recording's markers: a wrong unit is refused naming the file, segment, length and range."""
from __future__ import annotations

import numpy as np
import pytest
from exomuscle.core.io import write_trc
from exomuscle.model.numeric import marker_positions
from exomuscle.model.scaling import build_model, height_scales
from exomuscle.recordings.markers import MarkerData, MarkerFileError
from exomuscle.recordings.segment_lengths import (PLAUSIBLE_SCALE, check_segment_lengths, nominal_lengths,
                                                  segment_scales, unit_mixup)
from exomuscle.recordings.stage import read_trial


def standing(model) -> MarkerData:
    """Ten frames of the model's markers at its neutral pose (metres, thorax frame)."""
    xyz = marker_positions(model, model.neutral, model.marker_names)
    return MarkerData(names=model.marker_names, time=np.arange(10) / 100.0, xyz=np.repeat(xyz[None], 10, 0),
                      rate_hz=100.0, source="static.trc")


@pytest.fixture(scope="module")
def static(model):
    """The study's 29 markers on the height-scaled model."""
    return standing(model)


def test_nominal_lengths_are_the_skeletons_joint_offsets():
    lengths = nominal_lengths()
    assert lengths["humerus"] == pytest.approx(np.linalg.norm([0.0061, -0.2904, -0.0123]))
    assert lengths["clavicle"] == pytest.approx(np.linalg.norm([-0.01433, 0.02007, 0.135535]))
    assert lengths["forearm"] == pytest.approx(np.linalg.norm([0.0184, -0.253503, 0.044999]))


def test_segment_scales_are_the_generating_models_scales(subject, markerset):
    # Markers on a model scaled segment by segment measure exactly its scale factors (they are placed by them).
    scales = dict(height_scales(subject), girdle=0.95, humerus=1.3, forearm=0.8)
    model = build_model(subject, scales, markerset, with_inertia=False)
    data = standing(model)
    found = segment_scales(data, markerset)
    assert {b: f["segment"] for b, f in found.items()} == {"clavicle": "clavicle", "humerus": "humerus",
                                                          "ulna": "forearm", "radius": "forearm"}
    for body, expected in (("clavicle", 0.95), ("humerus", 1.3), ("ulna", 0.8), ("radius", 0.8)):
        assert found[body]["scale"] == pytest.approx(expected, rel=1e-9)
    lengths = check_segment_lengths(data, markerset)
    assert lengths == pytest.approx({"clavicle": 0.95 * nominal_lengths()["clavicle"],
                                     "humerus": 1.3 * nominal_lengths()["humerus"],
                                     "forearm": 0.8 * nominal_lengths()["forearm"]}, rel=1e-9)


def test_metres_read_as_millimetres_name_the_file_segment_length_and_range(tmp_path, markerset, static):
    path = tmp_path / "static_in_metres.trc"
    write_trc(path, static, units="m")
    path.write_text(path.read_text().replace("\tm\t", "\tmm\t", 1))  # the header lies: says mm
    humerus = static.marker("EPI_lat") - static.marker("DELT")
    with pytest.raises(MarkerFileError) as err:
        read_trial(path, markerset=markerset)
    message = str(err.value)
    low, high = (s * nominal_lengths()["clavicle"] for s in PLAUSIBLE_SCALE)
    assert message.startswith(f"{path}: implausible clavicle length 0.000")
    assert f"plausible: {low:.3g}-{high:.3g} m" in message
    assert "1000 times too small: a recording in metres read as millimetres? give its units as 'm'" in message
    assert np.linalg.norm(humerus[0]) > 0.1  # the file itself is a real arm in metres
    assert read_trial(path, units="m", markerset=markerset).names[:29] == static.names


def test_millimetres_read_as_centimetres_pass_the_reader_and_fail_the_segments(tmp_path, markerset, static):
    # Ten times too large: a median inter-marker distance of a few metres, which the reader alone lets through.
    path = tmp_path / "static_mm.trc"
    write_trc(path, static, units="mm")
    path.write_text(path.read_text().replace("\tmm\t", "\tcm\t", 1))
    with pytest.raises(MarkerFileError, match=r"static_mm\.trc: implausible clavicle length 1\.\d+ m .*"
                                              r"10 times too large: a recording in millimetres read as centimetres"):
        read_trial(path, markerset=markerset)


def test_a_small_but_plausible_arm_passes(markerset, static):
    small = MarkerData(static.names, static.time, 0.6 * static.xyz, static.rate_hz, "child.trc")
    assert check_segment_lengths(small, markerset)["humerus"] == pytest.approx(
        0.6 * check_segment_lengths(static, markerset)["humerus"])


@pytest.mark.parametrize("scale, words", [(1e-3, "metres read as millimetres"), (1e-2, "metres read as centimetres"),
                                          (1e3, "millimetres read as metres"), (0.1, "centimetres read as millimetres"),
                                          (3.0, "check the recording's unit")])
def test_unit_mixup_words(scale, words):
    assert words in unit_mixup(scale)


def test_millimetres_read_as_metres_name_the_segment_not_corruption(tmp_path, markerset, static):
    # A thousand times too large: the reader's unit check fires, then the segment check says which segment.
    path = tmp_path / "static_big.trc"
    write_trc(path, static, units="mm")
    path.write_text(path.read_text().replace("\tmm\t", "\tm\t", 1))
    with pytest.raises(MarkerFileError, match=r"static_big\.trc: implausible clavicle length 1\d\d(\.\d+)? m .*"
                                              r"1000 times too large: a recording in millimetres read as metres\? "
                                              r"give its units as 'mm'"):
        read_trial(path, markerset=markerset)
