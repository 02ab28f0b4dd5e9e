"""OpenSim text files (.mot/.sto/.trc) and CSV tables: layouts, round trips, malformed input."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from exomuscle.core.io import (
    TRC_HEADER_KEYS,
    StorageFileError,
    read_mot,
    write_mot,
    write_sto,
    write_table_csv,
    write_trc,
)
from exomuscle.recordings.markers import MarkerData


@pytest.fixture
def data_root() -> Path:
    """The shared data folder beside the repo clone (or $EXOMUSCLE_DATA_ROOT); skip when absent."""
    root = Path(os.environ.get("EXOMUSCLE_DATA_ROOT", Path(__file__).resolve().parents[3] / "shared"))
    if not (root / "motion").is_dir():
        pytest.skip(f"shared motion data not found under {root}")
    return root


def angles(n_rows: int = 30) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    time = 1.5 + np.arange(n_rows) / 100.0
    return time, {
        "elbow_flexion": 90 + 40 * np.sin(time),
        "pro_sup": np.full(n_rows, 1e-12),
        "shoulder_elv": np.linspace(-3.3, 120.7, n_rows),
    }


def test_mot_header_layout_and_exact_round_trip(tmp_path):
    time, columns = angles()
    path = tmp_path / "out" / "ik.mot"
    write_mot(path, time, columns, in_degrees=True, name="ik_trial")
    lines = path.read_text().splitlines()
    assert lines[:7] == [
        "ik_trial",
        "version=1",
        "nRows=30",
        "nColumns=4",
        "inDegrees=yes",
        "endheader",
        "time\telbow_flexion\tpro_sup\tshoulder_elv",
    ]
    assert len(lines) == 7 + 30
    table, header = read_mot(path)
    assert header == {"name": "ik_trial", "version": 1, "nRows": 30, "nColumns": 4, "inDegrees": True}
    assert list(table.columns) == ["time", *columns]
    np.testing.assert_array_equal(table["time"], time)
    for label, values in columns.items():
        np.testing.assert_array_equal(table[label], values)


def test_sto_from_dataframe_defaults_to_radians_and_keeps_nan(tmp_path):
    time = np.array([0.0, 0.01, 0.02])
    frame = pd.DataFrame({"biceps": [0.1, np.nan, 0.3], "triceps": [0.0, 0.5, 1.0]})
    path = tmp_path / "activations.sto"
    write_sto(path, time, frame)
    table, header = read_mot(path)
    assert header["inDegrees"] is False and header["name"] == "exomuscle"
    np.testing.assert_array_equal(table["biceps"], frame["biceps"])


def test_written_columns_are_validated(tmp_path):
    time, columns = angles(5)
    with pytest.raises(ValueError, match=r"bad\.mot: column 'pro_sup' has shape \(4,\)"):
        write_mot(tmp_path / "bad.mot", time, {**columns, "pro_sup": np.zeros(4)}, in_degrees=True)
    with pytest.raises(ValueError, match="invalid column label 'time'"):
        write_mot(tmp_path / "bad.mot", time, {"time": time}, in_degrees=True)
    with pytest.raises(ValueError, match="strictly increasing; row 3"):
        write_mot(tmp_path / "bad.mot", time[[0, 1, 2, 2, 4]], columns, in_degrees=True)


def test_read_mot_rejects_a_missing_endheader_naming_the_file(tmp_path):
    path = tmp_path / "broken.mot"
    path.write_text("ik\nversion=1\nnRows=1\ntime\tq\n0\t1\n")
    with pytest.raises(StorageFileError, match=r"broken\.mot: no 'endheader'"):
        read_mot(path)


def test_read_mot_names_a_short_or_non_numeric_row(tmp_path):
    time, columns = angles(5)
    path = tmp_path / "cut.mot"
    write_mot(path, time, columns, in_degrees=True)
    lines = path.read_text().splitlines()
    path.write_text("\n".join([*lines[:-1], lines[-1].split("\t")[0]]) + "\n")
    with pytest.raises(StorageFileError, match=r"cut\.mot line 12: 1 values, expected 4"):
        read_mot(path)
    path.write_text("\n".join([*lines[:-1], "x\t1\t2\t3"]) + "\n")
    with pytest.raises(StorageFileError, match=r"line 12: non-numeric value 'x'"):
        read_mot(path)


def test_read_mot_warns_when_rows_differ_from_nrows(tmp_path):
    time, columns = angles(5)
    path = tmp_path / "short.mot"
    write_mot(path, time, columns, in_degrees=False)
    path.write_text("\n".join(path.read_text().splitlines()[:-2]) + "\n")
    with pytest.warns(UserWarning, match=r"short\.mot: header declares nRows=5 but the file has 3"):
        table, _ = read_mot(path)
    assert len(table) == 3


OPENSIM_CHECK = """
import json, sys, opensim
table = opensim.TimeSeriesTable(sys.argv[1])
trc = opensim.TimeSeriesTableVec3(sys.argv[2])
print(json.dumps([table.getNumRows(), list(table.getColumnLabels()), trc.getNumRows()]))
"""


def test_opensim_loads_our_mot_and_trc(tmp_path):
    """In a separate interpreter: OpenSim 4.6's bundled CasADi clashes with the casadi wheel in one process."""
    if subprocess.run([sys.executable, "-c", "import opensim"], capture_output=True).returncode != 0:
        pytest.skip("opensim is not installed")
    time, columns = angles()
    write_mot(tmp_path / "ik.mot", time, columns, in_degrees=True)
    write_trc(tmp_path / "m.trc", markers_with_gap())
    out = subprocess.run([sys.executable, "-c", OPENSIM_CHECK, str(tmp_path / "ik.mot"), str(tmp_path / "m.trc")],
                         capture_output=True, text=True, check=True)
    rows, labels, trc_rows = json.loads(out.stdout.strip().splitlines()[-1])
    assert rows == 30 and labels == list(columns) and trc_rows == 4


def markers_with_gap() -> MarkerData:
    xyz = np.array([[[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]]] * 4)
    xyz[2, 1] = np.nan
    return MarkerData(names=["A", "B"], time=np.arange(4) / 100.0, xyz=xyz, rate_hz=100.0, source="mem")


def test_trc_layout_is_what_opensims_reader_expects(tmp_path):
    path = tmp_path / "sub" / "markers.trc"
    write_trc(path, markers_with_gap())
    lines = path.read_text().splitlines()
    assert lines[0] == "PathFileType\t4\t(X/Y/Z)\tmarkers.trc"
    assert tuple(lines[1].split("\t")) == TRC_HEADER_KEYS
    assert lines[2].split("\t") == ["100", "100", "4", "2", "mm", "100", "1", "4"]
    assert [cell for cell in lines[3].split("\t") if cell] == ["Frame#", "Time", "A", "B"]
    assert [cell for cell in lines[4].split("\t") if cell] == ["X1", "Y1", "Z1", "X2", "Y2", "Z2"]
    assert lines[5] == ""
    assert lines[8].split("\t") == ["3", "0.02", "100", "200", "300", "NaN", "NaN", "NaN"]
    assert len(lines) == 6 + 4


def test_trc_rejects_an_unknown_unit(tmp_path):
    with pytest.raises(ValueError, match="unknown TRC unit 'in'"):
        write_trc(tmp_path / "m.trc", markers_with_gap(), units="in")


def test_table_csv_has_fixed_float_format_and_no_index(tmp_path):
    path = tmp_path / "a" / "b" / "table.csv"
    write_table_csv(path, pd.DataFrame({"trial": ["efe", "es"], "rmse_m": [1 / 3, 2e-7]}, index=[5, 6]))
    assert path.read_text().splitlines() == ["trial,rmse_m", "efe,0.3333333333", "es,2e-07"]


def test_a_write_that_fails_midway_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    """A killed job or a full disk must never leave a half-written artifact a rerun would take as complete."""
    path = tmp_path / "table.csv"
    write_table_csv(path, pd.DataFrame({"a": [1.0]}))
    before = path.read_text()

    def full_disk(self, *args, **kwargs):
        Path.write_bytes(self, b"a\n0.5")  # part of the new content reaches the disk
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Path, "write_text", full_disk)
    with pytest.raises(OSError, match="No space left"):
        write_table_csv(path, pd.DataFrame({"a": [0.5, 0.25]}))
    monkeypatch.undo()
    assert path.read_text() == before and [p.name for p in tmp_path.iterdir()] == ["table.csv"]


@pytest.mark.shared
def test_real_opensim_ik_mot(data_root):
    path = data_root / "motion/pyomeca_box_lift/inverse_kin.mot"
    with pytest.warns(UserWarning, match="nRows=250 but the file has 88"):
        table, header = read_mot(path)
    assert header["name"] == "Coordinates" and header["inDegrees"] is True and header["nColumns"] == 26
    assert table.shape == (88, 26)
    assert {"elbow_flexion", "pro_sup", "shoulder_ele"} <= set(table.columns)
    assert table["time"].iloc[0] == pytest.approx(1.56)
    np.testing.assert_allclose(np.diff(table["time"]), 0.01, atol=1e-9)
