"""Analog channels of C3D files: a written file read back, errors naming file and channel, the box lift."""
from __future__ import annotations

import os
from pathlib import Path

import ezc3d
import numpy as np
import pytest
from exomuscle.emg.envelope import envelope_table, linear_envelope
from exomuscle.recordings.analogs import read_analogs
from exomuscle.recordings.markers import MarkerFileError, read_c3d

DATA_ROOT = Path(os.environ.get("EXOMUSCLE_DATA_ROOT", Path(__file__).resolve().parents[2].parent / "shared"))
BOX_LIFT = DATA_ROOT / "motion" / "pyomeca_box_lift" / "markers_analogs.c3d"
needs_box_lift = pytest.mark.skipif(not BOX_LIFT.is_file(), reason=f"no box-lift recording under {DATA_ROOT}")


def write_c3d(path: Path, n_frames=10, point_rate=100.0, analog_rate=1000.0, first_frame=0,
              labels=("Biceps.EMG4", "Triceps.EMG5"), units=("V", "V")) -> np.ndarray:
    c3d = ezc3d.c3d()
    c3d["parameters"]["POINT"]["RATE"]["value"] = [point_rate]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = ("S:A", "S:B", "S:C")
    c3d["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    c3d["parameters"]["ANALOG"]["RATE"]["value"] = [analog_rate]
    c3d["parameters"]["ANALOG"]["LABELS"]["value"] = tuple(labels)
    c3d["parameters"]["ANALOG"]["UNITS"]["value"] = tuple(units)
    c3d["header"]["points"]["first_frame"] = first_frame
    points = np.ones((4, 3, n_frames))
    points[:3] = 100.0 * np.arange(3)[None, :, None] + np.arange(3)[:, None, None] * 150.0
    c3d["data"]["points"] = points
    n = int(n_frames * analog_rate / point_rate)
    analogs = np.stack([np.sin(np.arange(n) / 7.0) * (k + 1) for k in range(len(labels))])[None]
    c3d["data"]["analogs"] = analogs
    c3d.write(str(path))
    return analogs[0].T


def test_written_file_read_back_on_the_marker_time_axis(tmp_path):
    path = tmp_path / "emg.c3d"
    expected = write_c3d(path, first_frame=5)
    data = read_analogs(path)
    assert data.labels == ["Biceps.EMG4", "Triceps.EMG5"] and data.units == ["V", "V"]
    assert data.rate_hz == 1000.0 and data.point_rate_hz == 100.0
    np.testing.assert_allclose(data.values, expected, rtol=1e-6)
    markers = read_c3d(path)
    assert data.time[0] == pytest.approx(markers.time[0])
    np.testing.assert_allclose(data.time[::10], markers.time)  # the frames' first analog samples
    np.testing.assert_allclose(np.diff(data.time), 1e-3)


def test_channels_by_label_or_name_and_missing_ones_listed(tmp_path):
    path = tmp_path / "emg.c3d"
    write_c3d(path, units=("V", ""))
    data = read_analogs(path, ["Triceps", "Biceps.EMG4"])
    assert data.labels == ["Triceps.EMG5", "Biceps.EMG4"] and data.unit("Biceps") == "V"
    assert read_analogs(path).unit("Triceps") is None
    np.testing.assert_allclose(data.channel("Triceps"), 2 * data.channel("Biceps"), rtol=1e-6)
    with pytest.raises(MarkerFileError) as err:
        read_analogs(path, ["Brachialis", "Biceps"])
    message = str(err.value)
    assert str(path) in message and "'Brachialis'" in message and "Biceps.EMG4, Triceps.EMG5" in message
    with pytest.raises(MarkerFileError, match="outside the analog recording"):
        data.window(0.0, 5.0)
    assert data.window(0.02, 0.05).time[[0, -1]] == pytest.approx([0.02, 0.05])


def test_unreadable_and_absent_files(tmp_path):
    bad = tmp_path / "bad.c3d"
    bad.write_bytes(b"not a c3d")
    with pytest.raises(MarkerFileError, match="bad.c3d"):
        read_analogs(bad)
    with pytest.raises(FileNotFoundError):
        read_analogs(tmp_path / "absent.c3d")


@pytest.fixture(scope="module")
def box_lift():
    if not BOX_LIFT.is_file():
        pytest.skip(f"no box-lift recording under {DATA_ROOT}")
    return read_analogs(BOX_LIFT)


@pytest.mark.shared
@needs_box_lift
def test_box_lift_channels_rates_and_sample_count(box_lift):
    assert box_lift.rate_hz == 2000.0 and box_lift.point_rate_hz == 100.0
    assert box_lift.label_of("Biceps") == "Biceps.EMG4" and box_lift.label_of("Triceps") == "Triceps.EMG5"
    assert box_lift.unit("Biceps") == box_lift.unit("Triceps") == "V"
    assert len(box_lift.labels) == 38
    n_frames = read_c3d(BOX_LIFT).time.size  # 580
    assert box_lift.values.shape == (n_frames * int(box_lift.rate_hz / box_lift.point_rate_hz), 38)
    assert box_lift.time[0] == 0.0 and box_lift.time[-1] == pytest.approx((n_frames * 20 - 1) / 2000.0)


@pytest.mark.shared
@needs_box_lift
def test_box_lift_envelopes_peak_at_one(box_lift):
    frames = read_c3d(BOX_LIFT).time
    for muscle in ("Biceps", "Triceps"):
        emg = box_lift.channel(muscle)
        assert np.std(emg) > 0  # a live channel, not one of the file's all-zero unused sensors
        native = linear_envelope(emg, box_lift.rate_hz, time=box_lift.time)
        assert native.values.max() == pytest.approx(1.0)
        kinematic = linear_envelope(emg, box_lift.rate_hz, time=box_lift.time, out_time=frames)
        assert kinematic.values.shape == frames.shape
        assert kinematic.values.max() == pytest.approx(1.0, abs=2e-3)
        assert kinematic.reference == pytest.approx(native.reference)


@pytest.mark.shared
@needs_box_lift
def test_box_lift_envelope_table_on_the_frames(box_lift):
    frames = read_c3d(BOX_LIFT).time
    table, references = envelope_table(box_lift, {"biceps": "Biceps", "triceps": "Triceps.EMG5"}, frames)
    assert list(table.columns) == ["time", "biceps", "triceps"] and len(table) == frames.size
    assert set(references) == {"biceps", "triceps"} and all(r > 0 for r in references.values())
    assert table[["biceps", "triceps"]].max().to_numpy() == pytest.approx([1.0, 1.0], abs=2e-3)
