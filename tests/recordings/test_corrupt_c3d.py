"""A corrupt C3D (not only a truncated one) is refused naming the file: a damaged parameter section is unreadable,
and a damaged data block, which ezc3d reads without a word as floats of any size, is caught by its coordinates."""
from __future__ import annotations

import numpy as np
import pytest
from exomuscle.core.io import write_trc
from exomuscle.recordings.markers import MarkerFileError, read_c3d, read_trc
from test_markers import make_data, write_c3d


@pytest.fixture
def whole(tmp_path):
    data = make_data(n_frames=400)
    path = tmp_path / "whole.c3d"
    write_c3d(path, ["A", "B", "C"], np.transpose(data.xyz * 1000, (2, 1, 0)), np.zeros((3, 400)))
    return path, data


def damaged(path, start: int, stop: int, name: str):
    raw = bytearray(path.read_bytes())
    raw[start:stop] = np.random.default_rng(0).integers(0, 256, stop - start, dtype=np.uint8).tobytes()
    out = path.with_name(name)
    out.write_bytes(bytes(raw))
    return out


def test_a_damaged_data_block_is_refused_naming_file_marker_frame_and_value(whole):
    path, data = whole
    size = path.stat().st_size
    bad = damaged(path, size // 2, size // 2 + 2000, "damaged_data.c3d")
    with pytest.raises(MarkerFileError, match=r"damaged_data\.c3d: corrupt marker data: \d+ coordinates in \d+ "
                                              r"frames are infinite or beyond ±1[04]\d m \(first: marker [ABC], frame "
                                              r"\d+ at t \d+\.\d{3} s, [XYZ] = .* m\); the file is damaged"):
        read_c3d(bad)
    assert read_c3d(path).xyz.shape == data.xyz.shape  # the undamaged file reads


def test_a_damaged_parameter_section_is_refused_naming_the_file(whole):
    path, _ = whole
    with pytest.raises(MarkerFileError, match=r"damaged_parameters\.c3d: not a readable C3D file"):
        read_c3d(damaged(path, 516, 1024, "damaged_parameters.c3d"))


def test_an_infinite_coordinate_in_a_trc_is_refused_too(tmp_path):
    data = make_data(n_frames=20)
    data.xyz[7, 1, 2] = np.inf
    path = tmp_path / "inf.trc"
    write_trc(path, data, units="mm")
    with pytest.raises(MarkerFileError, match=r"inf\.trc: corrupt marker data: 1 coordinates in 1 frames .*"
                                              r"marker B, frame 7 at t 0\.070 s, Z = inf m"):
        read_trc(path)

