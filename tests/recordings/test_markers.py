"""Marker readers: units, missing data, malformed files, gap filling, and the real shared recordings."""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import ezc3d
import numpy as np
import pytest
from exomuscle.core.io import write_trc
from exomuscle.recordings.markers import (
    MarkerData,
    MarkerFileError,
    MarkerGapWarning,
    c3d_declared_frames,
    fill_gaps,
    read_c3d,
    read_markers,
    read_trc,
    read_vicon_csv,
    require_markers,
)

RATE = 100.0


@pytest.fixture
def data_root() -> Path:
    """The shared data folder beside the repo clone (or $EXOMUSCLE_DATA_ROOT); skip when absent."""
    root = Path(os.environ.get("EXOMUSCLE_DATA_ROOT", Path(__file__).resolve().parents[3] / "shared"))
    if not (root / "motion").is_dir():
        pytest.skip(f"shared motion data not found under {root}")
    return root


def make_data(n_frames: int = 50, names: tuple[str, ...] = ("A", "B", "C"), source: str = "mem.trc") -> MarkerData:
    """Markers on a slow circle, ~0.1-0.3 m apart, so every unit check sees a body-sized set."""
    t = np.arange(n_frames) / RATE
    offsets = 0.1 * np.arange(len(names))
    xyz = np.stack(
        [np.stack([0.5 + d + 0.05 * np.cos(t), 0.2 + d + 0.05 * np.sin(t), 1.0 + 0.01 * t], axis=1) for d in offsets],
        axis=1,
    )
    return MarkerData(names=list(names), time=t, xyz=xyz, rate_hz=RATE, source=source)


def sinusoid(n_frames: int = 200) -> MarkerData:
    t = np.arange(n_frames) / RATE
    column = np.stack([np.sin(2 * np.pi * t), np.cos(2 * np.pi * t), 0.5 * np.sin(np.pi * t) + 1.0], axis=1)
    return MarkerData(names=["S"], time=t, xyz=column[:, None, :], rate_hz=RATE, source="sine.trc")


# --- TRC -------------------------------------------------------------------------------------------


def test_trc_round_trip_preserves_names_time_values_and_gaps(tmp_path):
    data = make_data()
    data.xyz[10:14, 1] = np.nan
    data.xyz[:, 2] = np.nan
    path = tmp_path / "trial.trc"
    write_trc(path, data)
    back = read_trc(path)
    assert back.names == data.names
    assert back.rate_hz == RATE
    np.testing.assert_allclose(back.time, data.time, atol=1e-9)
    np.testing.assert_array_equal(np.isnan(back.xyz), np.isnan(data.xyz))
    np.testing.assert_allclose(back.xyz, data.xyz, atol=1e-6, equal_nan=True)
    assert back.source == str(path)


@pytest.mark.parametrize("unit", ["mm", "cm", "m"])
def test_trc_in_any_unit_reads_as_the_same_metres(tmp_path, unit):
    data = make_data()
    path = tmp_path / f"trial_{unit}.trc"
    write_trc(path, data, units=unit)
    assert f"\t{unit}\t" in path.read_text().splitlines()[2]
    np.testing.assert_allclose(read_trc(path).xyz, data.xyz, atol=1e-6)


def test_trc_comma_separated_with_blank_cells_and_prefixes(tmp_path):
    path = tmp_path / "comma.trc"
    path.write_text(
        "PathFileType,4,(X/Y/Z),x.trc,,,,\n"
        "DataRate,CameraRate,NumFrames,NumMarkers,Units,OrigDataRate,OrigDataStartFrame,OrigNumFrames\n"
        "100,100,2,2,mm,100,0,2\n"
        "Frame#,Time,S01:A,,,S01:B,,\n"
        ",,X1,Y1,Z1,X2,Y2,Z2\n"
        ",,,,,,,\n"
        "1,0,100,200,300,400,500,600\n"
        "2,0.01,101,201,301,,,\n"
    )
    data = read_markers(path)
    assert data.names == ["A", "B"]
    np.testing.assert_allclose(data.marker("A")[1], [0.101, 0.201, 0.301])
    assert np.isnan(data.marker("B")[1]).all()


def _trc_lines(tmp_path, data=None) -> tuple[Path, list[str]]:
    path = tmp_path / "t.trc"
    write_trc(path, data or make_data(n_frames=10))
    return path, path.read_text().splitlines()


def test_trc_with_fewer_rows_than_declared_fails_naming_file_and_counts(tmp_path):
    path, lines = _trc_lines(tmp_path)
    path.write_text("\n".join(lines[:-3]) + "\n")
    with pytest.raises(MarkerFileError, match=r"t\.trc.*NumFrames=10 but 7 data rows"):
        read_trc(path)
    with pytest.warns(UserWarning, match="NumFrames=10 but 7"):
        assert len(read_trc(path, allow_truncated=True).time) == 7


def test_trc_row_cut_mid_way_names_the_line(tmp_path):
    path, lines = _trc_lines(tmp_path)
    lines[-1] = lines[-1][: len(lines[-1]) // 2]
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(MarkerFileError, match=rf"t\.trc line {len(lines)}: \d+ columns, expected 11"):
        read_trc(path)


def test_trc_non_numeric_cell_names_line_and_marker(tmp_path):
    path, lines = _trc_lines(tmp_path)
    cells = lines[8].split("\t")
    cells[6] = "oops"
    lines[8] = "\t".join(cells)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(MarkerFileError, match=r"t\.trc line 9: B Y: non-numeric value 'oops'"):
        read_trc(path)


def test_unknown_unit_in_file_or_argument_is_named_with_the_allowed_ones(tmp_path):
    path, lines = _trc_lines(tmp_path)
    lines[2] = lines[2].replace("\tmm\t", "\tinch\t")
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(MarkerFileError, match=r"t\.trc: unknown unit 'inch'.*allowed: mm, cm, m"):
        read_trc(path)
    with pytest.raises(MarkerFileError, match=r"unknown unit 'ft' in the units argument"):
        read_trc(path, units="ft")
    assert read_trc(path, units="mm").names == ["A", "B", "C"]


def test_metres_labelled_mm_fail_the_plausibility_check_and_the_override_fixes_it(tmp_path):
    data = make_data()
    path = tmp_path / "mislabelled.trc"
    write_trc(path, data, units="m")
    path.write_text(path.read_text().replace("\tm\t", "\tmm\t", 1))
    with pytest.raises(MarkerFileError, match=r"mislabelled\.trc: the unit looks wrong.*units='m'"):
        read_trc(path)
    np.testing.assert_allclose(read_trc(path, units="m").xyz, data.xyz, atol=1e-6)


def test_mm_labelled_m_fail_the_plausibility_check(tmp_path):
    path = tmp_path / "big.trc"
    write_trc(path, make_data(), units="mm")
    path.write_text(path.read_text().replace("\tmm\t", "\tm\t", 1))
    with pytest.raises(MarkerFileError, match=r"unit looks wrong: read as 'm'.*units='mm'"):
        read_trc(path)


# --- C3D -------------------------------------------------------------------------------------------


def write_c3d(path: Path, labels: list[str], points_mm: np.ndarray, residuals: np.ndarray, unit: str = "mm") -> None:
    """points_mm: (3, M, N)."""
    c3d = ezc3d.c3d()
    c3d["parameters"]["POINT"]["RATE"]["value"] = [RATE]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = labels
    c3d["parameters"]["POINT"]["UNITS"]["value"] = [unit]
    n_markers, n_frames = points_mm.shape[1:]
    c3d["data"]["points"] = np.concatenate([points_mm, np.ones((1, n_markers, n_frames))])
    c3d["data"]["meta_points"] = {
        "residuals": residuals[None].astype(float),
        "camera_masks": np.zeros((7, n_markers, n_frames), dtype=bool),
    }
    c3d.write(str(path))


def test_c3d_in_metres_with_negative_residual_and_zero_points_missing(tmp_path):
    data = make_data(n_frames=6)
    points = np.transpose(data.xyz * 1000, (2, 1, 0))
    residuals = np.zeros((3, 6))
    residuals[1, 2] = -1
    points[:, 2, 4] = 0.0
    path = tmp_path / "trial.c3d"
    write_c3d(path, ["Subj:A", "Subj:B", "*21"], points, residuals)
    back = read_markers(path)
    assert back.names == ["A", "B", "*21"]
    assert back.rate_hz == RATE
    np.testing.assert_allclose(back.time, np.arange(6) / RATE)
    expected = data.xyz.copy()
    expected[2, 1] = np.nan
    expected[4, 2] = np.nan
    np.testing.assert_allclose(back.xyz, expected, atol=1e-5, equal_nan=True)


def test_c3d_unit_parameter_sets_the_scale(tmp_path):
    data = make_data(n_frames=4)
    path = tmp_path / "cm.c3d"
    write_c3d(path, ["A", "B", "C"], np.transpose(data.xyz * 100, (2, 1, 0)), np.zeros((3, 4)), unit="cm")
    np.testing.assert_allclose(read_c3d(path).xyz, data.xyz, atol=1e-6)


def test_corrupt_c3d_is_a_marker_file_error(tmp_path):
    path = tmp_path / "bad.c3d"
    path.write_bytes(b"not a c3d")
    with pytest.raises(MarkerFileError, match=r"bad\.c3d"):
        read_c3d(path)


def test_a_truncated_c3d_is_refused_with_the_frames_it_holds(tmp_path):
    """ezc3d reads what it can of a cut file and rewrites its header to match: the header on disk says how many
    frames there should be."""
    data = make_data(n_frames=400)
    path = tmp_path / "whole.c3d"
    write_c3d(path, ["A", "B", "C"], np.transpose(data.xyz * 1000, (2, 1, 0)), np.zeros((3, 400)))
    assert c3d_declared_frames(path) == 400 and read_c3d(path).xyz.shape[0] == 400
    cut = tmp_path / "cut.c3d"
    cut.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    with pytest.raises(MarkerFileError, match=r"cut\.c3d: holds (\d+) of the 400 frames its header declares"):
        read_c3d(cut)
    with pytest.warns(UserWarning, match="keeping the frames present"):
        kept = read_c3d(cut, allow_truncated=True)
    assert 100 < kept.xyz.shape[0] < 400
    np.testing.assert_allclose(kept.xyz, data.xyz[: kept.xyz.shape[0]], atol=1e-5)


# --- Vicon CSV -------------------------------------------------------------------------------------

VICON_ROWS = [
    "Trajectories",
    "100",
    ",,ADL099:RSHO1,,,ADL099:LEP,,,ADL099:STRN,,,",
    "Frame,Sub Frame,X,Y,Z,X,Y,Z,X,Y,Z",
    ",,mm,mm,mm,mm,mm,mm,mm,mm,mm",
    "1,0,100.5,200,300,,,,10,20,900",
    "2,0,101.5,201,301,,,,11,21,901",
    "3,0,,,,,,,12,22,902",
    "",
    "Model Outputs",
    "100",
    ",,ADL099:RElbowAngles,,",
    "Frame,Sub Frame,X,Y,Z",
    ",,deg,deg,deg",
    "1,0,10,20,30",
]


def write_vicon(path: Path, rows: list[str]) -> Path:
    path.write_bytes(("\ufeff" + "\n".join(rows) + "\n").encode("utf-8"))
    return path


def test_vicon_csv_with_bom_prefix_blanks_and_trailing_section(tmp_path):
    data = read_markers(write_vicon(tmp_path / "ADL099FR1.csv", VICON_ROWS))
    assert data.names == ["RSHO1", "LEP", "STRN"]
    assert data.rate_hz == RATE
    np.testing.assert_allclose(data.time, [0.0, 0.01, 0.02])
    np.testing.assert_allclose(data.marker("RSHO1")[:2], [[0.1005, 0.2, 0.3], [0.1015, 0.201, 0.301]])
    assert np.isnan(data.marker("RSHO1")[2]).all()
    assert np.isnan(data.marker("LEP")).all()
    np.testing.assert_allclose(data.marker("STRN")[2], [0.012, 0.022, 0.902])


def test_vicon_csv_malformed_row_names_the_line(tmp_path):
    rows = VICON_ROWS.copy()
    rows[6] = "2,0,101.5,201"
    with pytest.raises(MarkerFileError, match=r"short\.csv line 7: 4 columns, expected 11"):
        read_vicon_csv(write_vicon(tmp_path / "short.csv", rows))
    rows = VICON_ROWS.copy()
    rows[7] = "3,0,1,2,x,,,,12,22,902"
    with pytest.raises(MarkerFileError, match=r"text\.csv line 8: RSHO1 Z: non-numeric value 'x'"):
        read_vicon_csv(write_vicon(tmp_path / "text.csv", rows))


def test_csv_without_trajectories_section_is_rejected(tmp_path):
    path = tmp_path / "angles.csv"
    path.write_text("Finger Velocity,Scap_X\n1,2\n")
    with pytest.raises(MarkerFileError, match=r"angles\.csv: no 'Trajectories' section"):
        read_markers(path)


def test_missing_file_and_unknown_suffix(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.c3d"):
        read_markers(tmp_path / "nope.c3d")
    with pytest.raises(MarkerFileError, match=r"\.xyz.*\.c3d, \.trc, \.csv"):
        read_markers(tmp_path / "trial.xyz")


# --- MarkerData ------------------------------------------------------------------------------------


def test_marker_window_and_subset():
    data = make_data(n_frames=50)
    with pytest.raises(MarkerFileError, match=r"mem\.trc: no marker 'ZZ'"):
        data.marker("ZZ")
    part = data.window(0.1, 0.3)
    np.testing.assert_allclose(part.time, np.arange(10, 31) / RATE)
    np.testing.assert_array_equal(part.xyz, data.xyz[10:31])
    with pytest.raises(MarkerFileError, match=r"outside the recording \[0, 0\.49\] s"):
        data.window(0.2, 0.6)
    with pytest.raises(MarkerFileError, match="no frame between"):
        data.window(0.101, 0.105)
    picked = data.subset(["C", "A"])
    assert picked.names == ["C", "A"]
    np.testing.assert_array_equal(picked.marker("A"), data.marker("A"))
    with pytest.raises(MarkerFileError, match="absent marker"):
        data.subset(["A", "Q"])


def test_require_markers_lists_file_and_every_missing_marker():
    data = make_data()
    data.xyz[:, 1] = np.nan
    require_markers(data, ["A", "C"])
    with pytest.raises(MarkerFileError) as err:
        require_markers(data, ["A", "EPI_lat", "B", "MAN"])
    message = str(err.value)
    for part in ("mem.trc", "EPI_lat", "MAN", "B"):
        assert part in message


# --- gap filling -----------------------------------------------------------------------------------


def test_short_gap_is_interpolated_accurately():
    data = sinusoid()
    truth = data.xyz.copy()
    data.xyz[60:65] = np.nan
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        filled, report = fill_gaps(data, max_gap_frames=10)
    error = np.abs(filled.xyz[60:65] - truth[60:65]) / np.abs(truth).max()
    assert error.max() < 1e-3
    assert np.isnan(data.xyz[60:65]).all()  # input untouched
    assert report.to_dict("records") == [{"marker": "S", "start_frame": 60, "n_frames": 5, "action": "interpolated"}]


def test_long_and_leading_gaps_stay_missing_and_warn():
    data = sinusoid()
    data.xyz[:3] = np.nan
    data.xyz[100:140] = np.nan
    data.xyz[150:152, 0, 1] = np.nan  # one coordinate missing makes the frame missing
    with pytest.warns(MarkerGapWarning, match=r"sine\.trc: marker S .*frames 0-2 .*frames 100-139 \(40 frames"):
        filled, report = fill_gaps(data, max_gap_frames=10)
    assert np.isnan(filled.xyz[:3]).all()
    assert np.isnan(filled.xyz[100:140]).all()
    assert np.isfinite(filled.xyz[150:152]).all()
    assert report[["start_frame", "n_frames", "action"]].values.tolist() == [
        [0, 3, "excluded"],
        [100, 40, "excluded"],
        [150, 2, "interpolated"],
    ]


# --- real shared recordings ------------------------------------------------------------------------


@pytest.mark.shared
def test_real_static_c3d_is_in_metres(data_root):
    data = read_markers(data_root / "motion/bioptim_exo_wu_adl/martin_statique.c3d")
    require_markers(data, ["MAN", "C7", "EPI_lat", "EPI_med", "RADIUS", "ULNA"])
    assert data.rate_hz == 100.0
    assert data.xyz.shape == (272, 21, 3)
    assert not np.isnan(data.xyz).any()
    distance = np.linalg.norm(data.marker("MAN") - data.marker("C7"), axis=1)
    assert 0.1 < np.median(distance) < 0.3


@pytest.mark.shared
def test_real_c3d_cut_to_100_kb_is_refused(data_root, tmp_path):
    """martin_dynamique.c3d cut to its first 100 kB: ezc3d reads 271 of its 837 frames without a word."""
    cut = tmp_path / "martin_dynamique_100kB.c3d"
    cut.write_bytes((data_root / "motion/bioptim_exo_wu_adl/martin_dynamique.c3d").read_bytes()[:100_000])
    with pytest.raises(MarkerFileError, match="holds 271 of the 837 frames its header declares"):
        read_markers(cut)
    from exomuscle.recordings.analogs import read_analogs

    with pytest.raises(MarkerFileError, match="holds 271 of the 837 frames"):  # its analog channels too
        read_analogs(cut)


@pytest.mark.shared
def test_real_c3d_keeps_unlabelled_trajectories(data_root):
    data = read_markers(data_root / "motion/bioptim_exo_wu_adl/martin_dynamique.c3d")
    assert "*21" in data.names
    assert np.isnan(data.marker("*21")).mean() > 0.9


@pytest.mark.shared
def test_real_vicon_csv_dynamic_trial(data_root):
    data = read_markers(data_root / "motion/ue_adldatabase_ADL007/ADL007FR1.csv")
    assert len(data.names) == 49
    assert data.xyz.shape[0] == 405
    assert np.isnan(data.marker("RLEP")).all() and np.isnan(data.marker("LLEP")).all()
    assert np.isfinite(data.marker("RSHO1")).all()
    with pytest.raises(MarkerFileError, match="RLEP"):
        require_markers(data, ["RSHO1", "RLEP"])


@pytest.mark.shared
def test_real_vicon_csv_static_trial_has_the_landmarks(data_root):
    data = read_markers(data_root / "motion/ue_adldatabase_ADL007/ADL007_static.csv")
    require_markers(data, ["RLEP", "RMEP", "RSPR", "RSPU", "RGTH", "STRN"])
    assert data.time[0] == pytest.approx(0.89)  # the export starts at frame 90


@pytest.mark.shared
def test_real_trc_is_shorter_than_its_header(data_root):
    path = data_root / "motion/pyomeca_box_lift/markers.trc"
    with pytest.raises(MarkerFileError, match="NumFrames=652 but 93 data rows"):
        read_trc(path)
    with pytest.warns(UserWarning, match="keeping the rows present"):
        data = read_trc(path, allow_truncated=True)
    assert len(data.names) == 51 and data.xyz.shape[0] == 93
    assert {"STER", "EPICl", "EPICm", "STYLu"} <= set(data.names)
    np.testing.assert_allclose(data.time[:3], [0.0, 0.01, 0.02])
    assert 0.1 < np.nanmedian(np.linalg.norm(data.marker("STER") - data.marker("T10"), axis=1)) < 0.4
