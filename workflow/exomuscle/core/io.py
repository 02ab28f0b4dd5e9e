"""Files OpenSim reads (.mot/.sto motions and storages, .trc markers) and the pipeline's CSV tables.

The layouts follow what OpenSim's own writers produce (tab-separated, `endheader`, exact row
lengths), so results can be opened in the OpenSim GUI or loaded with `opensim.TimeSeriesTable`.
"""

from __future__ import annotations

import errno
import os
import warnings
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from exomuscle.recordings.markers import UNIT_SCALE, MarkerData

# The eight TRC header keys, in the order OpenSim's TRCFileAdapter requires.
TRC_HEADER_KEYS = (
    "DataRate", "CameraRate", "NumFrames", "NumMarkers",
    "Units", "OrigDataRate", "OrigDataStartFrame", "OrigNumFrames",
)  # fmt: skip
_INT_HEADER_KEYS = ("version", "nRows", "nColumns")

Columns = Mapping[str, np.ndarray] | pd.DataFrame


class StorageFileError(ValueError):
    """A .mot/.sto file that cannot be read; the message names the file and line."""


def write_mot(
    path: str | Path, time: np.ndarray, columns: Columns, *, in_degrees: bool, name: str = "exomuscle"
) -> None:
    """OpenSim motion (.mot); in_degrees is required because a wrong flag silently corrupts angles."""
    _write_storage(Path(path), time, columns, in_degrees=in_degrees, name=name)


def write_sto(
    path: str | Path, time: np.ndarray, columns: Columns, *, in_degrees: bool = False, name: str = "exomuscle"
) -> None:
    """OpenSim storage (.sto), e.g. activations or forces; same layout as write_mot."""
    _write_storage(Path(path), time, columns, in_degrees=in_degrees, name=name)


def read_mot(path: str | Path) -> tuple[pd.DataFrame, dict]:
    """Read a .mot/.sto (ours or OpenSim's; tab-, comma- or space-separated).

    Returns the table with a 'time' column first and the header (name, version, nRows, nColumns as
    numbers, inDegrees as bool). A row count differing from nRows only warns: it happens in files
    cut short after export, and the rows present are still valid.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(errno.ENOENT, "storage file not found", str(path))
    lines = path.read_text(encoding="utf-8-sig").splitlines()
    end = next((i for i, line in enumerate(lines) if line.strip(" \t,").lower() == "endheader"), None)
    if end is None:
        raise StorageFileError(f"{path}: no 'endheader' line; not an OpenSim .mot/.sto file")
    header = _parse_header(lines[:end], path)
    if end + 1 >= len(lines):
        raise StorageFileError(f"{path}: no column labels after 'endheader' (line {end + 1})")
    sep = "\t" if "\t" in lines[end + 1] else ("," if "," in lines[end + 1] else None)
    labels = _cells(lines[end + 1], sep)
    if not labels or labels[0].lower() != "time":
        raise StorageFileError(f"{path} line {end + 2}: first column must be 'time', got {labels[:1]}")
    values = _parse_table(lines, end + 2, sep, len(labels), path)
    _check_declared_size(header, len(values), len(labels), path)
    return pd.DataFrame(values, columns=["time", *labels[1:]]), header


def write_trc(path: str | Path, data: MarkerData, units: str = "mm") -> None:
    """TRC v4 as OpenSim writes it; missing samples are written 'NaN' because OpenSim's tokenizer
    drops a trailing blank cell and would then reject the row as too short."""
    path = Path(path)
    if units not in UNIT_SCALE:
        raise ValueError(f"{path}: unknown TRC unit {units!r}; allowed: {', '.join(UNIT_SCALE)}")
    _require_increasing(data.time, path)
    n_frames, n_markers = len(data.time), len(data.names)
    rate = f"{data.rate_hz:.10g}"
    lines = [
        "\t".join(["PathFileType", "4", "(X/Y/Z)", path.name]),
        "\t".join(TRC_HEADER_KEYS),
        "\t".join([rate, rate, str(n_frames), str(n_markers), units, rate, "1", str(n_frames)]),
        "\t".join(["Frame#", "Time", *(f"{name}\t\t" for name in data.names)]),
        "\t".join(["", "", *(f"{axis}{i}" for i in range(1, n_markers + 1) for axis in "XYZ")]),
        "",
    ]
    values = data.xyz.reshape(n_frames, 3 * n_markers) / UNIT_SCALE[units]
    for frame, (t, row) in enumerate(zip(data.time.tolist(), values.tolist()), start=1):
        lines.append("\t".join([str(frame), _trc_number(t), *map(_trc_number, row)]))
    _write_lines(path, lines)


def write_text_atomic(path: str | Path, text: str) -> Path:
    """Write `text` to a temporary file beside `path`, then rename it over `path`: a job killed mid-write, or a full
    disk, leaves the old file or none, never a half-written one that a rerun would take as complete."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def write_table_csv(path: str | Path, df: pd.DataFrame) -> None:
    """CSV with a fixed float format, so reruns give byte-identical files and clean diffs (written atomically)."""
    write_text_atomic(path, df.to_csv(index=False, float_format="%.10g"))


def _write_storage(path: Path, time: np.ndarray, columns: Columns, *, in_degrees: bool, name: str) -> None:
    time = np.asarray(time, dtype=float)
    if time.ndim != 1:
        raise ValueError(f"{path}: time must be 1-D, got shape {time.shape}")
    _require_increasing(time, path)
    labels, matrix = _column_matrix(columns, len(time), path)
    lines = [
        name,
        "version=1",
        f"nRows={len(time)}",
        f"nColumns={len(labels) + 1}",
        f"inDegrees={'yes' if in_degrees else 'no'}",
        "endheader",
        "\t".join(["time", *labels]),
    ]
    # repr() is the shortest text that reads back to the same double.
    lines += ["\t".join(map(repr, row)) for row in np.column_stack([time, matrix]).tolist()]
    _write_lines(path, lines)


def _column_matrix(columns: Columns, n_rows: int, path: Path) -> tuple[list[str], np.ndarray]:
    """Labels and an (n_rows, C) float matrix, rejecting what OpenSim would misread."""
    if isinstance(columns, pd.DataFrame):
        pairs = [(str(label), columns[label].to_numpy(dtype=float)) for label in columns.columns]
    else:
        pairs = [(str(label), np.asarray(values, dtype=float)) for label, values in columns.items()]
    for label, values in pairs:
        if label.lower() == "time" or not label.strip() or any(ch in label for ch in "\t\r\n"):
            raise ValueError(f"{path}: invalid column label {label!r} (reserved, empty or with a tab/newline)")
        if values.shape != (n_rows,):
            raise ValueError(f"{path}: column {label!r} has shape {values.shape}, expected ({n_rows},) like time")
    matrix = np.column_stack([values for _, values in pairs]) if pairs else np.empty((n_rows, 0))
    return [label for label, _ in pairs], matrix


def _require_increasing(time: np.ndarray, path: Path) -> None:
    """OpenSim refuses tables whose time column does not strictly increase."""
    bad = np.flatnonzero(~np.isfinite(time) | np.concatenate(([False], np.diff(time) <= 0)))
    if bad.size:
        raise ValueError(f"{path}: time must be finite and strictly increasing; row {bad[0]} has {time[bad[0]]!r}")


def _trc_number(value: float) -> str:
    return "NaN" if np.isnan(value) else f"{value:.10g}"


def _write_lines(path: Path, lines: list[str]) -> None:
    write_text_atomic(path, "\n".join(lines) + "\n")


def _cells(line: str, sep: str | None) -> list[str]:
    """Cells of a line, without the trailing empty ones that CSV re-saves and OpenSim leave."""
    cells = [cell.strip() for cell in (line.split(sep) if sep else line.split())]
    while cells and not cells[-1]:
        cells.pop()
    return cells


def _parse_header(lines: list[str], path: Path) -> dict:
    """key=value lines; the first line without '=' is the name, other free text is ignored."""
    header: dict = {}
    for line_no, line in enumerate(lines, start=1):
        text = line.strip(" \t,")
        if "=" in text:
            key, value = (part.strip() for part in text.split("=", 1))
            header[key] = _header_value(key, value, path, line_no)
        elif text and "name" not in header:
            header["name"] = text
    return header


def _header_value(key: str, value: str, path: Path, line_no: int) -> bool | int | str:
    if key == "inDegrees":
        if value.lower() not in ("yes", "no"):
            raise StorageFileError(f"{path} line {line_no}: inDegrees must be yes or no, got {value!r}")
        return value.lower() == "yes"
    if key in _INT_HEADER_KEYS:
        try:
            return int(value)
        except ValueError:
            raise StorageFileError(f"{path} line {line_no}: {key} must be an integer, got {value!r}") from None
    return value


def _parse_table(lines: list[str], start: int, sep: str | None, width: int, path: Path) -> np.ndarray:
    rows = []
    for line_no, line in enumerate(lines[start:], start=start + 1):
        cells = _cells(line, sep)
        if not cells:
            continue
        if len(cells) != width:
            raise StorageFileError(f"{path} line {line_no}: {len(cells)} values, expected {width} columns")
        try:
            rows.append([float(cell) for cell in cells])
        except ValueError:
            bad = next(cell for cell in cells if not _is_float(cell))
            raise StorageFileError(f"{path} line {line_no}: non-numeric value {bad!r}") from None
    return np.array(rows, dtype=float).reshape(len(rows), width)


def _is_float(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def _check_declared_size(header: dict, n_rows: int, n_columns: int, path: Path) -> None:
    for key, found in (("nRows", n_rows), ("nColumns", n_columns)):
        if key in header and header[key] != found:
            warnings.warn(f"{path}: header declares {key}={header[key]} but the file has {found}", stacklevel=3)
