"""Analog channels of a C3D (EMG, force sensors) on the time axis of its marker frames.

The C3D stores ANALOG:RATE / POINT:RATE analog samples per marker frame, the first one taken at that frame's
instant, so analog sample k of a file whose first frame is f0 sits at f0 / point_rate + k / analog_rate: the
same origin as `exomuscle.recordings.markers.read_c3d`'s frame times, and EMG and kinematics line up without an
offset. Values are in the file's units as ezc3d returns them (it applies ANALOG:OFFSET, SCALE and GEN_SCALE).
Errors are `MarkerFileError`s (a recording that cannot be used), and name the file and the channel.

Channel labels of the box-lift recording (motion/pyomeca_box_lift/markers_analogs.c3d, Vicon Nexus with a
Delsys Trigno): "Biceps.EMG4" and "Triceps.EMG5" are the biceps and triceps surface EMG (V, 2000 Hz); Nexus
writes "<name>.<device channel>", so `channel("Biceps")` finds "Biceps.EMG4".
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from exomuscle.recordings.markers import MarkerFileError, _existing, open_c3d, refuse_duplicates, window_mask



@dataclass
class AnalogData:
    """values[sample, channel] in the file's units; time (s) on the marker frames' axis."""

    labels: list[str]
    time: np.ndarray
    values: np.ndarray
    rate_hz: float
    units: list[str | None]
    source: str
    point_rate_hz: float | None = None

    def __post_init__(self) -> None:
        self.labels = list(self.labels)
        self.units = list(self.units)
        self.time = np.asarray(self.time, dtype=float)
        self.values = np.asarray(self.values, dtype=float)
        expected = (self.time.shape[0], len(self.labels))
        if self.time.ndim != 1 or self.values.shape != expected or len(self.units) != len(self.labels):
            raise MarkerFileError(
                f"{self.source}: analog array has shape {self.values.shape}, time {self.time.shape} and "
                f"{len(self.units)} units; expected values {expected} for {len(self.labels)} channels"
            )
        refuse_duplicates(self.source, self.labels, "analog label")

    def label_of(self, name: str) -> str:
        """The full label: `name` itself, or the one label whose part before the first '.' is `name`."""
        label, problem = self._lookup(name)
        if problem:
            raise MarkerFileError(f"{self.source}: {problem}")
        return label

    def _lookup(self, name: str) -> tuple[str, str | None]:
        if name in self.labels:
            return name, None
        matches = [label for label in self.labels if label.split(".", 1)[0].strip() == name]
        if len(matches) == 1:
            return matches[0], None
        if matches:
            return "", f"analog channel {name!r} is ambiguous: {', '.join(matches)}"
        return "", f"no analog channel {name!r}; the file has {', '.join(self.labels)}"

    def channel(self, name: str) -> np.ndarray:
        """(N,) samples of one channel (a copy)."""
        return self.values[:, self.labels.index(self.label_of(name))].copy()

    def unit(self, name: str) -> str | None:
        return self.units[self.labels.index(self.label_of(name))]

    def subset(self, names: Sequence[str]) -> AnalogData:
        """The named channels, in the order given (every missing one listed in the error)."""
        found = [self._lookup(name) for name in names]
        problems = [problem for _, problem in found if problem]
        if problems:
            raise MarkerFileError(f"{self.source}: {'; '.join(problems)}")
        resolved = [label for label, _ in found]
        index = [self.labels.index(label) for label in resolved]
        return replace(self, labels=resolved, values=self.values[:, index], units=[self.units[i] for i in index])

    def window(self, t0: float, t1: float) -> AnalogData:
        """Samples with t0 <= t <= t1; a window reaching outside the recording is an error, not a clip."""
        keep = window_mask(self.source, self.time, t0, t1, "analog recording")
        return replace(self, time=self.time[keep], values=self.values[keep])


def read_analogs(path: str | Path, channels: Sequence[str] | None = None) -> AnalogData:
    """The analog channels of a C3D (all, or the named ones: full labels or the name before the '.')."""
    path = _existing(path)
    c3d = open_c3d(path)
    analog = c3d["parameters"]["ANALOG"]
    values = np.asarray(c3d["data"]["analogs"], dtype=float)[0].T  # (1, channels, samples) -> (samples, channels)
    n_samples, n_channels = values.shape
    if n_channels == 0:
        raise MarkerFileError(f"{path}: the file has no analog channels")
    labels = _analog_labels(analog, n_channels, path)
    rate = float(analog["RATE"]["value"][0])
    point_rate = float(c3d["parameters"]["POINT"]["RATE"]["value"][0])
    if not (np.isfinite(rate) and rate > 0 and np.isfinite(point_rate) and point_rate > 0):
        raise MarkerFileError(f"{path}: analog rate {rate!r} Hz or point rate {point_rate!r} Hz is not positive")
    per_frame = rate / point_rate
    n_frames = c3d["data"]["points"].shape[2]
    if abs(per_frame - round(per_frame)) > 1e-9 or (n_frames and n_samples != round(per_frame) * n_frames):
        raise MarkerFileError(
            f"{path}: {n_samples} analog samples at {rate:g} Hz do not fill {n_frames} frames at {point_rate:g} Hz "
            f"(expected a whole number of samples per frame)"
        )
    t0 = c3d["header"]["points"]["first_frame"] / point_rate
    data = AnalogData(labels=labels, time=t0 + np.arange(n_samples) / rate, values=values, rate_hz=rate,
                      units=_analog_units(analog, n_channels), source=str(path), point_rate_hz=point_rate)
    return data.subset(channels) if channels is not None else data


def _analog_labels(analog: dict, n_channels: int, path: Path) -> list[str]:
    """ANALOG:LABELS, continued in LABELS2, LABELS3... when a file has more than 255 channels."""
    labels = list(analog["LABELS"]["value"]) if "LABELS" in analog else []
    k = 2
    while len(labels) < n_channels and f"LABELS{k}" in analog:
        labels += analog[f"LABELS{k}"]["value"]
        k += 1
    if len(labels) < n_channels:
        raise MarkerFileError(f"{path}: ANALOG:LABELS names {len(labels)} of {n_channels} analog channels")
    return [label.strip() for label in labels[:n_channels]]


def _analog_units(analog: dict, n_channels: int) -> list[str | None]:
    """ANALOG:UNITS per channel; None where the file gives none (or a list of the wrong length)."""
    units = list(analog["UNITS"]["value"]) if "UNITS" in analog else []
    if len(units) != n_channels:
        return [None] * n_channels
    return [u.strip() or None for u in units]
