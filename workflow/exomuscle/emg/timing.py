"""Timing of two signals (an EMG envelope and an estimated muscle force): correlation, lag, on/off, onset error.

Sign convention, everywhere in this module: a positive lag or timing error means the *second* signal (the
estimated force) comes *later* than the first (the EMG), i.e. second(t) ~ first(t - lag). Muscle force
follows its excitation by the electromechanical delay (tens of ms), so an EMG-driven reading of a force
estimate expects a small positive lag; a negative one means the model activates the muscle before its EMG.

On/off detection defaults (`OnOffSettings`): a sample is "on" above half the signal's range (min + 0.5 (max -
min)); runs shorter than 50 ms are rejected as spikes and gaps shorter than 50 ms inside a burst are bridged.
Half the range is chosen because, for a zero-lag envelope of a step in activation, the half-level crossing
sits at the step (the symmetric smoothing kernel's median): measured on amplitude-modulated noise bursts with
the 6 Hz envelope, it finds the onset 4.5 +- 6 ms late, where a quarter of the range leads it by 20 ms. Bursts
below half the peak go undetected; lower `threshold` to see them, at the cost of that lead.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from exomuscle.emg.envelope import normalised, settings_from_kwargs

# Muscle groups whose summed model forces face one surface-EMG channel (names: exomuscle.muscles.definition).
MUSCLE_GROUPS = {"biceps": ("BIClong", "BICshort"), "triceps": ("TRIlong", "TRIlat", "TRImed")}


@dataclass(frozen=True)
class OnOffSettings:
    threshold: float = 0.5          # fraction of the signal's range above its minimum
    min_duration_s: float = 0.05    # shorter bursts are spikes, rejected
    min_gap_s: float = 0.05         # shorter dips inside a burst are bridged

    def __post_init__(self) -> None:
        if not 0 < self.threshold < 1:
            raise ValueError(f"threshold must be a fraction in (0, 1), got {self.threshold}")
        if self.min_duration_s < 0 or self.min_gap_s < 0:
            raise ValueError("min_duration_s and min_gap_s must be >= 0")

    @classmethod
    def from_kwargs(cls, **kwargs) -> OnOffSettings:
        return settings_from_kwargs(cls, kwargs, "on/off")


@dataclass
class Lag:
    lag_s: float      # positive: the second signal lags the first
    r: float          # normalised cross-correlation (Pearson r of the overlap) at that lag
    at_bound: bool    # the maximum sits on the window's edge: the true lag may lie outside it


@dataclass
class TimingError:
    onset_error_s: float    # first onset of the second signal minus the first's (NaN if either has no burst)
    offset_error_s: float   # last offset of the second minus the first's
    bursts_first: list[tuple[float, float]]
    bursts_second: list[tuple[float, float]]


def on_common_times(t_a, a, t_b, b, dt_s: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Both signals linearly interpolated on one uniform grid over their overlap (step: dt_s, default the
    coarser of the two sampling steps)."""
    t_a, a, t_b, b = (np.asarray(v, dtype=float) for v in (t_a, a, t_b, b))
    for name, t, x in (("first", t_a, a), ("second", t_b, b)):
        if t.shape != x.shape or t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0):
            raise ValueError(f"{name} signal: times must be increasing and match the values' shape")
    start, stop = max(t_a[0], t_b[0]), min(t_a[-1], t_b[-1])
    if not stop > start:
        raise ValueError(f"the signals do not overlap in time: [{t_a[0]:g}, {t_a[-1]:g}] and "
                         f"[{t_b[0]:g}, {t_b[-1]:g}] s")
    dt = dt_s if dt_s is not None else max(np.median(np.diff(t_a)), np.median(np.diff(t_b)))
    t = start + dt * np.arange(int(np.floor((stop - start) / dt + 1e-9)) + 1)
    return t, np.interp(t, t_a, a), np.interp(t, t_b, b)


def pearson(a, b) -> float:
    """Pearson correlation coefficient of two equally sampled signals."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape or a.ndim != 1 or a.size < 2:
        raise ValueError(f"expected two 1-D signals of the same length, got {a.shape} and {b.shape}")
    a, b = a - a.mean(), b - b.mean()
    denominator = np.sqrt((a @ a) * (b @ b))
    if denominator == 0:
        raise ValueError("a constant signal has no correlation")
    return float(a @ b / denominator)


def best_lag(first, second, dt_s: float, max_lag_s: float = 0.25) -> Lag:
    """The lag in [-max_lag_s, max_lag_s] maximising the Pearson r of the overlapping parts.

    first, second: sampled at the same times, step dt_s. The integer-sample maximum is refined by a parabola
    through it and its neighbours (sub-sample lags). Positive: second(t) ~ first(t - lag).
    """
    a, b = np.asarray(first, dtype=float), np.asarray(second, dtype=float)
    if a.shape != b.shape or a.ndim != 1:
        raise ValueError(f"expected two 1-D signals of the same length, got {a.shape} and {b.shape}")
    k_max = int(np.floor(max_lag_s / dt_s + 1e-9))
    if k_max < 1 or a.size - k_max < 3:
        raise ValueError(f"max_lag_s={max_lag_s:g} s must cover at least one sample ({dt_s:g} s) and leave "
                         f"3 samples of overlap in {a.size}")
    lags = np.arange(-k_max, k_max + 1)
    r = np.array([_overlap_r(a, b, k) for k in lags])
    if np.isnan(r).all():
        raise ValueError("a constant signal has no correlation at any lag")
    i = int(np.nanargmax(r))
    shift = 0.0
    if 0 < i < lags.size - 1 and np.isfinite(r[i - 1 : i + 2]).all():
        curvature = r[i - 1] - 2 * r[i] + r[i + 1]
        if curvature < 0:
            shift = 0.5 * (r[i - 1] - r[i + 1]) / curvature
    return Lag(lag_s=float((lags[i] + shift) * dt_s), r=float(r[i]), at_bound=i in (0, lags.size - 1))


def _overlap_r(a: np.ndarray, b: np.ndarray, k: int) -> float:
    """Pearson r of a(t) and b(t + k dt) where both exist (k > 0: b is compared later than a)."""
    x, y = (a[: a.size - k], b[k:]) if k >= 0 else (a[-k:], b[: b.size + k])
    x, y = x - x.mean(), y - y.mean()
    denominator = np.sqrt((x @ x) * (y @ y))
    return float(x @ y / denominator) if denominator > 0 else np.nan


def on_off(time, x, **settings) -> list[tuple[float, float]]:
    """(on_s, off_s) of each burst above the threshold, crossings linearly interpolated between samples.

    A burst already on at the first sample starts there, one still on at the last ends there.
    settings: fields of `OnOffSettings`.
    """
    cfg = OnOffSettings.from_kwargs(**settings)
    t, x = np.asarray(time, dtype=float), np.asarray(x, dtype=float)
    if t.shape != x.shape or t.ndim != 1 or t.size < 2 or not np.isfinite(x).all():
        raise ValueError("on_off needs finite 1-D values with one time per sample")
    low, high = float(x.min()), float(x.max())
    if high == low:
        return []
    level = low + cfg.threshold * (high - low)
    above = x > level
    edges = np.diff(np.concatenate(([0], above.astype(np.int8), [0])))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1  # first and last sample above
    bursts = [[_crossing(t, x, s - 1, level) if s > 0 else t[0],
               _crossing(t, x, e, level) if e < t.size - 1 else t[-1]] for s, e in zip(starts, ends)]
    merged: list[list[float]] = []
    for burst in bursts:
        if merged and burst[0] - merged[-1][1] < cfg.min_gap_s:
            merged[-1][1] = burst[1]
        else:
            merged.append(burst)
    return [(float(on), float(off)) for on, off in merged if off - on >= cfg.min_duration_s]


def _crossing(t: np.ndarray, x: np.ndarray, i: int, level: float) -> float:
    """Where the segment between samples i and i+1 crosses `level`."""
    return float(t[i] + (level - x[i]) / (x[i + 1] - x[i]) * (t[i + 1] - t[i]))


def timing_error(time, first, second, **settings) -> TimingError:
    """Onset (first burst) and offset (last burst) of `second` minus those of `first`, on the same times."""
    a, b = on_off(time, first, **settings), on_off(time, second, **settings)
    if not (a and b):
        return TimingError(np.nan, np.nan, a, b)
    return TimingError(onset_error_s=b[0][0] - a[0][0], offset_error_s=b[-1][1] - a[-1][1],
                       bursts_first=a, bursts_second=b)


def group_forces(forces: pd.DataFrame, groups: dict[str, tuple[str, ...]] | None = None) -> pd.DataFrame:
    """Summed muscle forces per group (N), one column per group, e.g. biceps = BIClong + BICshort.

    forces: one column per muscle (as the OCP's controls.csv), other columns ignored.
    """
    groups = MUSCLE_GROUPS if groups is None else groups
    absent = sorted({m for members in groups.values() for m in members} - set(forces.columns))
    if absent:
        raise KeyError(f"muscle force column(s) {absent} absent; the table has {list(forces.columns)}")
    return pd.DataFrame({g: forces[list(members)].sum(axis=1) for g, members in groups.items()},
                        index=forces.index)


def normalised_groups(forces: pd.DataFrame, groups: dict[str, tuple[str, ...]] | None = None,
                      references: dict[str, float] | None = None) -> pd.DataFrame:
    """Group forces normalised like the envelopes: each by its peak over the table, or by references[group]."""
    summed = group_forces(forces, groups)
    references = references or {}
    return pd.DataFrame({g: normalised(summed[g].to_numpy(), references.get(g))[0] for g in summed},
                        index=summed.index)
