"""Marker recordings (C3D, TRC, Vicon Nexus CSV) read into one container in metres.

Every reader returns `MarkerData` in metres with NaN for missing samples, so the rest of the pipeline
never sees file units, subject prefixes or per-format missing-value conventions. Every error names
the file (and the line, column or marker) so a bad recording can be found without a debugger.
"""

from __future__ import annotations

import errno
import struct
import warnings
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import ezc3d
import numpy as np
import pandas as pd
from scipy.interpolate import CubicSpline

UNIT_SCALE = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}
# Median inter-marker distance (m) a real marker set can have; outside it the declared unit is wrong.
PLAUSIBLE_DISTANCE_M = (0.005, 50.0)
_TYPICAL_DISTANCE_M = 0.3
# No laboratory is larger: a coordinate beyond it (or infinite) is a corrupt sample, not a position. The public
# recordings in ../shared/motion stay within 3.2 m; random bytes read as floats reach 1e35. A recording read in
# the wrong unit (its median inter-marker distance far from 0.3 m) is a unit error, so the bound grows with
# CORRUPT_DISTANCE_RATIO times that distance.
PLAUSIBLE_COORDINATE_M = 100.0
CORRUPT_DISTANCE_RATIO = 1000.0
_TIME_TOL_S = 1e-9


def refuse_duplicates(source, names: Sequence[str], what: str) -> None:
    """A file naming two channels alike is ambiguous: an error listing them."""
    duplicated = sorted(name for name, count in Counter(names).items() if count > 1)
    if duplicated:
        raise MarkerFileError(f"{source}: duplicate {what}(s) {', '.join(duplicated)}")


def window_mask(source, time: np.ndarray, t0: float, t1: float, what: str) -> np.ndarray:
    """Samples of `time` with t0 <= t <= t1 (to 1e-9 s); a window reaching outside [time[0], time[-1]] is an
    error naming the file (`what` the recording is, e.g. "analog recording"), not a clip."""
    if not t0 <= t1:
        raise MarkerFileError(f"{source}: window start {t0:g} s is after its end {t1:g} s")
    first, last = time[0], time[-1]
    if t0 < first - _TIME_TOL_S or t1 > last + _TIME_TOL_S:
        raise MarkerFileError(f"{source}: window [{t0:g}, {t1:g}] s reaches outside the {what} "
                              f"[{first:g}, {last:g}] s")
    return (time >= t0 - _TIME_TOL_S) & (time <= t1 + _TIME_TOL_S)
_AXES = "XYZ"


class MarkerFileError(ValueError):
    """A marker recording that cannot be used as it is; the message names the file."""


class MarkerUnitError(MarkerFileError):
    """The recording's distances are implausible in its declared (or given) unit."""


class MarkerGapWarning(UserWarning):
    """A marker gap left missing (too long, or at an end of the recording)."""


@dataclass
class MarkerData:
    """Marker trajectories in metres: xyz[frame, marker, axis], NaN where a marker is missing."""

    names: list[str]
    time: np.ndarray
    xyz: np.ndarray
    rate_hz: float
    source: str

    def __post_init__(self) -> None:
        self.names = list(self.names)
        self.time = np.asarray(self.time, dtype=float)
        self.xyz = np.asarray(self.xyz, dtype=float)
        expected = (self.time.shape[0], len(self.names), 3)
        if self.time.ndim != 1 or self.xyz.shape != expected:
            raise MarkerFileError(
                f"{self.source}: marker array has shape {self.xyz.shape} and time {self.time.shape}; "
                f"expected xyz {expected} for {len(self.names)} markers"
            )
        refuse_duplicates(self.source, self.names, "marker name")

    def marker(self, name: str) -> np.ndarray:
        """(N, 3) trajectory of one marker (a copy, so callers cannot alter the recording)."""
        if name not in self.names:
            raise MarkerFileError(
                f"{self.source}: no marker {name!r}; the file has {', '.join(self.names)}"
            )
        return self.xyz[:, self.names.index(name), :].copy()

    def window(self, t0: float, t1: float) -> MarkerData:
        """Frames with t0 <= t <= t1; a window reaching outside the recording is an error, not a clip."""
        if len(self.time) == 0:
            raise MarkerFileError(f"{self.source}: the recording has no frames")
        keep = window_mask(self.source, self.time, t0, t1, "recording")
        if not keep.any():
            raise MarkerFileError(f"{self.source}: no frame between {t0:g} s and {t1:g} s")
        return replace(self, time=self.time[keep], xyz=self.xyz[keep])

    def subset(self, names: Sequence[str]) -> MarkerData:
        """The named markers, in the order given."""
        absent = [name for name in names if name not in self.names]
        if absent:
            raise MarkerFileError(f"{self.source}: cannot select absent marker(s) {', '.join(absent)}")
        index = [self.names.index(name) for name in names]
        return replace(self, names=list(names), xyz=self.xyz[:, index, :])


def read_markers(path: str | Path, *, units: str | None = None, check_unit: bool = True) -> MarkerData:
    """Read a .c3d, .trc or Vicon .csv recording, chosen by the file suffix.

    check_unit=False leaves out the check of the unit's plausibility (MarkerUnitError), for a caller that checks
    the segment lengths with the marker set (recordings.segment_lengths) and can say more."""
    path = Path(path)
    reader = _READERS.get(path.suffix.lower())
    if reader is None:
        raise MarkerFileError(
            f"{path}: unsupported marker file type {path.suffix!r}; expected one of {', '.join(_READERS)}"
        )
    return reader(path, units=units, check_unit=check_unit)


def c3d_declared_frames(path: str | Path) -> int | None:
    """The number of frames a C3D's own header declares (words 4-5 of its first block: first and last frame),
    read from the file itself: ezc3d rewrites its header and POINT:FRAMES to the frames it could read, so a
    truncated file looks complete once parsed. None where the header cannot say (more than 65535 frames)."""
    with open(path, "rb") as f:
        header = f.read(512)
    if len(header) < 512:
        return None
    parameter_block = header[0]
    with open(path, "rb") as f:
        f.seek(512 * (parameter_block - 1) + 3)
        processor = f.read(1)
    order = ">" if processor == bytes([86]) else "<"  # 84 Intel, 85 DEC (little-endian integers), 86 MIPS
    first, last = struct.unpack(order + "HH", header[6:10])
    if last == 0xFFFF or last < first:
        return None
    return last - first + 1


def open_c3d(path: Path, *, allow_truncated: bool = False):
    """The parsed C3D (ezc3d), refused when it holds fewer frames than its own header declares unless
    allow_truncated (then a warning): one check for its markers and its analog channels alike."""
    try:
        c3d = ezc3d.c3d(str(path))
    except Exception as exc:  # ezc3d raises bare RuntimeError/IOError for corrupt files
        raise MarkerFileError(f"{path}: not a readable C3D file ({exc})") from exc
    held, declared = c3d["data"]["points"].shape[2], c3d_declared_frames(path)
    if declared is not None and held < declared:
        message = (f"{path}: holds {held} of the {declared} frames its header declares "
                   f"(truncated or corrupt; the last {declared - held} are missing)")
        if not allow_truncated:
            raise MarkerFileError(message)
        warnings.warn(message + "; keeping the frames present", stacklevel=3)
    return c3d


def read_c3d(path: str | Path, *, units: str | None = None, allow_truncated: bool = False,
             check_unit: bool = True) -> MarkerData:
    """Read the POINT data of a C3D; negative residual or an all-zero point means missing.

    A file holding fewer frames than its header declares (cut short in a copy or a transfer) is an error unless
    allow_truncated, which warns and keeps the frames present."""
    path = _existing(path)
    c3d = open_c3d(path, allow_truncated=allow_truncated)
    point = c3d["parameters"]["POINT"]
    points = c3d["data"]["points"]
    names = _c3d_labels(point, points.shape[1], path)
    raw = np.transpose(points[:3], (2, 1, 0)).astype(float)
    residuals = c3d["data"]["meta_points"]["residuals"][0].T
    raw[(residuals < 0) | np.all(raw == 0, axis=2)] = np.nan
    rate = float(point["RATE"]["value"][0])
    unit_values = point["UNITS"]["value"] if "UNITS" in point else []
    declared = unit_values[0] if unit_values else None
    time = (c3d["header"]["points"]["first_frame"] + np.arange(raw.shape[0])) / rate
    return _finish(names, time, raw, rate, path, declared, units, "POINT:UNITS", check_unit)


def read_trc(
    path: str | Path, *, units: str | None = None, allow_truncated: bool = False, check_unit: bool = True
) -> MarkerData:
    """Read a TRC (PathFileType 4), tab- or comma-separated; blank cells are missing.

    A file with fewer data rows than its NumFrames is an error unless allow_truncated, which
    warns and keeps the rows present (some published TRC files were cut short after export).
    """
    path = _existing(path)
    lines = _read_lines(path)
    if len(lines) < 5 or not lines[0].startswith("PathFileType"):
        raise MarkerFileError(f"{path}: not a TRC file (line 1 must start with PathFileType)")
    sep = "\t" if "\t" in lines[0] else ","
    header = _trc_header(lines, sep)
    n_markers = int(_header_number(header, "NumMarkers", path))
    n_frames = int(_header_number(header, "NumFrames", path))
    rate = _header_number(header, "DataRate", path)
    names = [_strip_prefix(cell) for cell in lines[3].split(sep)[2:] if cell.strip()]
    if len(names) != n_markers:
        raise MarkerFileError(
            f"{path} line 4: {len(names)} marker names but the header declares NumMarkers={n_markers}"
        )
    rows = _data_rows(lines, 5, len(lines), sep)
    values = _parse_rows(rows, ["Frame#", "Time"], names, path)
    if len(rows) != n_frames:
        last_line = rows[-1][0] if rows else 5
        message = (
            f"{path}: header declares NumFrames={n_frames} but {len(rows)} data rows follow "
            f"(last data at line {last_line})"
        )
        if not (allow_truncated and len(rows) < n_frames):
            raise MarkerFileError(message + "; the file looks truncated or its header is wrong")
        warnings.warn(message + "; keeping the rows present", stacklevel=2)
    time = values[:, 1]
    raw = values[:, 2:].reshape(len(rows), n_markers, 3)
    return _finish(names, time, raw, rate, path, header.get("Units"), units, "Units header", check_unit)


def read_vicon_csv(path: str | Path, *, units: str | None = None, check_unit: bool = True) -> MarkerData:
    """Read the "Trajectories" section of a Vicon Nexus CSV export (it ends at the first blank line)."""
    path = _existing(path)
    lines = _read_lines(path)
    start = next((i for i, line in enumerate(lines) if line.split(",")[0].strip() == "Trajectories"), None)
    if start is None:
        raise MarkerFileError(f"{path}: no 'Trajectories' section; not a Vicon Nexus CSV export")
    if len(lines) < start + 5:
        raise MarkerFileError(f"{path}: the Trajectories header ends at line {len(lines)}; expected 5 lines")
    rate = _parse_float(lines[start + 1].split(",")[0], path, start + 2, "frame rate")
    names = _vicon_names(lines[start + 2], path, start + 3)
    if not lines[start + 3].startswith("Frame"):
        raise MarkerFileError(f"{path} line {start + 4}: expected the 'Frame,Sub Frame,X,Y,Z,...' row")
    declared = _vicon_unit(lines[start + 4], len(names), path, start + 5)
    end = next((i for i in range(start + 5, len(lines)) if _is_blank(lines[i], ",")), len(lines))
    rows = _data_rows(lines, start + 5, end, ",")
    values = _parse_rows(rows, ["Frame", "Sub Frame"], names, path)
    time = (values[:, 0] - 1) / rate
    raw = values[:, 2:].reshape(len(rows), len(names), 3)
    return _finish(names, time, raw, rate, path, declared, units, "units row", check_unit)


def require_markers(data: MarkerData, required: Sequence[str]) -> None:
    """Fail early, listing every required marker that is absent or never tracked, with the file."""
    absent = [name for name in required if name not in data.names]
    untracked = [name for name in required if name in data.names and np.isnan(data.marker(name)).all()]
    if not (absent or untracked):
        return
    problems = []
    if absent:
        problems.append(f"absent: {', '.join(absent)}")
    if untracked:
        problems.append(f"present but missing in every frame: {', '.join(untracked)}")
    raise MarkerFileError(f"{data.source}: required marker(s) unusable; {'; '.join(problems)}")


def fill_gaps(data: MarkerData, max_gap_frames: int) -> tuple[MarkerData, pd.DataFrame]:
    """Fill short interior gaps by a cubic spline through the marker's valid samples.

    Longer gaps and gaps touching either end stay NaN (the fit then ignores those frames) and are
    reported with a MarkerGapWarning. Frame numbers in the report are 0-based indices into `data`.
    """
    if max_gap_frames < 0:
        raise ValueError(f"max_gap_frames must be >= 0, got {max_gap_frames}")
    xyz = data.xyz.copy()
    n_frames = len(data.time)
    records = []
    for m, name in enumerate(data.names):
        missing = np.isnan(xyz[:, m]).any(axis=1)
        xyz[missing, m] = np.nan
        gaps = _runs(missing)
        fillable = [(s, n) for s, n in gaps if n <= max_gap_frames and s > 0 and s + n < n_frames]
        if fillable:
            spline = CubicSpline(data.time[~missing], xyz[~missing, m], axis=0)
            for s, n in fillable:
                xyz[s : s + n, m] = spline(data.time[s : s + n])
        excluded = [gap for gap in gaps if gap not in fillable]
        if excluded:
            warnings.warn(_gap_message(data, name, excluded, max_gap_frames), MarkerGapWarning, stacklevel=2)
        records += [(name, s, n, "interpolated" if (s, n) in fillable else "excluded") for s, n in gaps]
    report = pd.DataFrame(records, columns=["marker", "start_frame", "n_frames", "action"])
    return replace(data, xyz=xyz), report.astype({"start_frame": int, "n_frames": int})


def _gap_message(data: MarkerData, name: str, gaps: list[tuple[int, int]], max_gap: int) -> str:
    """One warning per marker, listing each unfilled gap with frames, times and why."""
    n_frames = len(data.time)
    parts = []
    for s, n in gaps:
        if n == n_frames:
            reason = "missing in every frame"
        elif s == 0 or s + n == n_frames:
            reason = "at an end of the recording"
        else:
            reason = f"longer than max_gap_frames={max_gap}"
        parts.append(
            f"frames {s}-{s + n - 1} ({n} frames, t {data.time[s]:.3f}-{data.time[s + n - 1]:.3f} s, {reason})"
        )
    return f"{data.source}: marker {name} left missing, excluded from the fit: {'; '.join(parts)}"


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(start, length) of each run of True."""
    edges = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return list(zip(starts.tolist(), (ends - starts).tolist()))


def _existing(path: str | Path) -> Path:
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(errno.ENOENT, "marker file not found", str(path))
    return path


def _read_lines(path: Path) -> list[str]:
    """Text lines without a BOM; Vicon on Windows may write Latin-1 marker names."""
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    return text.splitlines()


def _strip_prefix(label: str) -> str:
    """'ADL007:RSHO1' -> 'RSHO1' (Vicon writes 'Subject:Marker')."""
    return label.strip().split(":", 1)[-1]


def _is_blank(line: str, sep: str) -> bool:
    return not line.strip(sep + " \r")


def _data_rows(lines: list[str], start: int, end: int, sep: str) -> list[tuple[int, list[str]]]:
    """(1-based line number, cells) of the non-blank lines in lines[start:end]."""
    return [(i + 1, lines[i].split(sep)) for i in range(start, end) if not _is_blank(lines[i], sep)]


def _parse_rows(
    rows: list[tuple[int, list[str]]], leading: list[str], names: list[str], path: Path
) -> np.ndarray:
    """Numeric table of the data rows; blank marker cells become NaN, anything else malformed fails."""
    labels = leading + [f"{name} {axis}" for name in names for axis in _AXES]
    width = len(labels)
    values = np.empty((len(rows), width))
    for r, (line_no, cells) in enumerate(rows):
        if len(cells) > width and not any(cell.strip() for cell in cells[width:]):
            cells = cells[:width]
        if len(cells) != width:
            raise MarkerFileError(
                f"{path} line {line_no}: {len(cells)} columns, expected {width} "
                f"({len(leading)} + 3 x {len(names)} markers); the row is truncated or malformed"
            )
        for c, cell in enumerate(cells):
            if cell.strip() or c < len(leading):
                values[r, c] = _parse_float(cell, path, line_no, labels[c])
            else:
                values[r, c] = np.nan
    return values


def _parse_float(cell: str, path: Path, line_no: int, what: str) -> float:
    try:
        return float(cell)
    except ValueError:
        raise MarkerFileError(f"{path} line {line_no}: {what}: non-numeric value {cell!r}") from None


def _trc_header(lines: list[str], sep: str) -> dict[str, str]:
    """Lines 2-3 of a TRC: header keys and their values, column by column."""
    keys, values = lines[1].split(sep), lines[2].split(sep)
    return {key.strip(): value.strip() for key, value in zip(keys, values) if key.strip()}


def _header_number(header: dict[str, str], key: str, path: Path) -> float:
    if key not in header:
        raise MarkerFileError(f"{path}: TRC header (lines 2-3) has no {key}")
    return _parse_float(header[key], path, 3, key)


def _c3d_labels(point: dict, n_points: int, path: Path) -> list[str]:
    """POINT:LABELS, continued in LABELS2, LABELS3... when a file has more than 255 points."""
    labels = list(point["LABELS"]["value"])
    k = 2
    while len(labels) < n_points and f"LABELS{k}" in point:
        labels += point[f"LABELS{k}"]["value"]
        k += 1
    if len(labels) < n_points:
        raise MarkerFileError(f"{path}: POINT:LABELS names {len(labels)} of {n_points} points")
    return [_strip_prefix(label) for label in labels[:n_points]]


def _vicon_names(line: str, path: Path, line_no: int) -> list[str]:
    """Marker names sit in every third column from column 3."""
    cells = line.split(",")
    filled = [i for i, cell in enumerate(cells) if cell.strip()]
    if not filled or filled != list(range(2, 2 + 3 * len(filled), 3)):
        raise MarkerFileError(
            f"{path} line {line_no}: marker names must be in every third column from column 3"
        )
    return [_strip_prefix(cells[i]) for i in filled]


def _vicon_unit(line: str, n_markers: int, path: Path, line_no: int) -> str | None:
    found = {cell.strip() for cell in line.split(",")[2 : 2 + 3 * n_markers] if cell.strip()}
    if len(found) > 1:
        raise MarkerFileError(f"{path} line {line_no}: mixed units {', '.join(sorted(found))}")
    return found.pop() if found else None


def _finish(
    names: list[str],
    time: np.ndarray,
    raw: np.ndarray,
    rate: float,
    path: Path,
    declared: str | None,
    override: str | None,
    unit_origin: str,
    check_unit: bool = True,
) -> MarkerData:
    """Scale to metres, then check what every reader must guarantee."""
    if not np.isfinite(rate) or rate <= 0:
        raise MarkerFileError(f"{path}: frame rate {rate!r} Hz is not positive")
    if len(time) == 0:
        raise MarkerFileError(f"{path}: no data rows")
    unit = _resolve_unit(declared, override, path, unit_origin)
    xyz = raw * UNIT_SCALE[unit]
    if check_unit:
        _check_unit_plausible(xyz, unit, path)
    _refuse_corrupt_samples(xyz, names, time, path)
    return MarkerData(names=names, time=time, xyz=xyz, rate_hz=rate, source=str(path))


def _refuse_corrupt_samples(xyz: np.ndarray, names: list[str], time: np.ndarray, path: Path) -> None:
    """Infinite coordinates, or coordinates beyond PLAUSIBLE_COORDINATE_M, are corrupt data (a damaged data block
    reads as floats of any size): an error naming the file, how many, and the first marker, frame and value. The
    bound is CORRUPT_DISTANCE_RATIO x the median inter-marker distance when that is larger (a unit error)."""
    bound = max(PLAUSIBLE_COORDINATE_M, CORRUPT_DISTANCE_RATIO * (_median_marker_distance(xyz) or 0.0))
    with np.errstate(invalid="ignore"):
        bad = np.isinf(xyz) | (np.abs(xyz) > bound)
    if not bad.any():
        return
    frame, marker, axis = (int(i[0]) for i in np.nonzero(bad))
    frames = np.flatnonzero(bad.any(axis=(1, 2)))
    raise MarkerFileError(
        f"{path}: corrupt marker data: {int(bad.sum())} coordinates in {frames.size} frames are infinite or beyond "
        f"±{bound:.3g} m (first: marker {names[marker]}, frame {frame} at t {time[frame]:.3f} s, "
        f"{_AXES[axis]} = {xyz[frame, marker, axis]:.3g} m); the file is damaged")


def _resolve_unit(declared: str | None, override: str | None, path: Path, origin: str) -> str:
    """The override wins over the file's unit; either must be one of UNIT_SCALE."""
    unit, where = (override, "units argument") if override is not None else (declared, f"file's {origin}")
    allowed = ", ".join(UNIT_SCALE)
    if unit is None:
        raise MarkerFileError(f"{path}: the file declares no unit; pass units= one of {allowed}")
    if unit.strip().lower() not in UNIT_SCALE:
        raise MarkerFileError(f"{path}: unknown unit {unit!r} in the {where}; allowed: {allowed}")
    return unit.strip().lower()


def _check_unit_plausible(xyz: np.ndarray, unit: str, path: Path) -> None:
    """A unit mislabel (metres written as mm, say) scales everything by 1000: catch it at the door."""
    distance = _median_marker_distance(xyz)
    low, high = PLAUSIBLE_DISTANCE_M
    if distance is None or low <= distance <= high:
        return
    raw = distance / UNIT_SCALE[unit]
    candidates = [u for u in UNIT_SCALE if low <= raw * UNIT_SCALE[u] <= high]
    advice = (
        f"if the file's unit is wrong, pass units={_closest_unit(raw, candidates)!r}"
        if candidates
        else "no unit gives a plausible size; check the file"
    )
    raise MarkerUnitError(
        f"{path}: the unit looks wrong: read as {unit!r}, the median inter-marker distance is "
        f"{distance:.3g} m (plausible: {low:g}-{high:g} m); {advice}"
    )


def _closest_unit(raw_distance: float, candidates: list[str]) -> str:
    return min(candidates, key=lambda u: abs(np.log(raw_distance * UNIT_SCALE[u] / _TYPICAL_DISTANCE_M)))


def _median_marker_distance(xyz: np.ndarray) -> float | None:
    """Median distance between marker pairs over up to 20 evenly spread frames; None if undefined."""
    if xyz.shape[1] < 2:
        return None
    frames = xyz[np.unique(np.linspace(0, len(xyz) - 1, min(len(xyz), 20)).astype(int))]
    i, j = np.triu_indices(xyz.shape[1], k=1)
    distances = np.linalg.norm(frames[:, i] - frames[:, j], axis=-1)
    distances = distances[np.isfinite(distances)]
    return float(np.median(distances)) if distances.size else None


_READERS = {".c3d": read_c3d, ".trc": read_trc, ".csv": read_vicon_csv}
