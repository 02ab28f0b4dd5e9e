"""Estimated muscle forces against EMG envelopes: the timing of each muscle group, and co-contraction.

For one solve (a cost at a hand load) and each group (biceps = BIClong + BICshort, triceps = the three heads):
Pearson r of the summed force against the group's envelope on the envelope's times (the force interpolated
there), the lag maximising their cross-correlation (positive: the force after the EMG; `timing.best_lag`), and
the onset/offset of the first/last burst above `onoff.threshold` of each signal's range (`timing.timing_error`).

Each row also gives the total variation per second of the envelope and of the force (over their peaks): a force
whose variation is many times its envelope's chatters between collocation points, and its timing means little.

A group whose force never exceeds `silent_fraction` of its summed peak isometric force is *silent*: its shape
is solver noise around zero, so r, lag and on/off are left NaN and the row says so; ranking the costs counts a
silent group as r = 0 (it does not follow a burst its EMG has).

Co-contraction, per signal pair (EMG or one solve's forces), two ways:
- `overlap_s`: time during which both groups are above `cocontraction_threshold` of their own range at once
  (the issue's definition). The onset threshold (half the range) would hide any antagonist activity below half its
  peak, which is where co-activation sits, so it has a threshold of its own;
- `antagonist_level`: the mean of each group's peak-normalised signal during the other group's bursts (at the
  onset threshold): 0 when the antagonist is silent, whatever threshold one picks.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from exomuscle.emg.envelope import normalised
from exomuscle.emg.timing import MUSCLE_GROUPS, best_lag, on_off, pearson, timing_error

GROUPS = tuple(MUSCLE_GROUPS)  # ("biceps", "triceps")


@dataclass(frozen=True)
class ComparisonSettings:
    max_lag_s: float = 0.3
    onoff: dict | None = None               # timing.OnOffSettings fields (onset/offset of the bursts)
    cocontraction_threshold: float = 0.2    # fraction of each signal's range, both above at once
    silent_fraction: float = 0.01           # of the group's summed peak isometric force

    @classmethod
    def from_config(cls, cfg: dict) -> ComparisonSettings:
        return cls(max_lag_s=cfg["max_lag_s"], onoff=dict(cfg["onoff"]),
                   cocontraction_threshold=cfg["cocontraction_threshold"], silent_fraction=cfg["silent_fraction"])


def group_rows(emg: pd.DataFrame, forces: pd.DataFrame, fmax: dict[str, float],
               settings: ComparisonSettings) -> list[dict]:
    """One row per group: timing of the group's summed force against its envelope.

    emg: time and one column per group (normalised envelopes); forces: time and one column per muscle (N);
    fmax: muscle -> peak isometric force (N).
    """
    onoff = settings.onoff or {}
    t, force_t = emg["time"].to_numpy(), forces["time"].to_numpy()
    inside = (t >= force_t[0] - 1e-9) & (t <= force_t[-1] + 1e-9)
    t = t[inside]
    dt = float(np.median(np.diff(t)))
    rows = []
    for group, muscles in MUSCLE_GROUPS.items():
        e = emg[group].to_numpy()[inside]
        f = np.interp(t, force_t, forces[list(muscles)].sum(axis=1).to_numpy())
        peak, floor = float(np.max(f)), settings.silent_fraction * sum(fmax[m] for m in muscles)
        own = forces[list(muscles)].sum(axis=1).to_numpy()
        row = {"muscle_group": group, "n_samples": int(t.size), "force_peak_n": peak, "force_silent": peak < floor,
               "emg_window_peak": float(np.max(e)), "emg_variation_per_s": variation_per_s(t, e),
               "force_variation_per_s": variation_per_s(force_t, own)}
        if peak < floor:
            row.update(correlation=np.nan, lag_s=np.nan, lag_r=np.nan, lag_at_bound=False, onset_error_s=np.nan,
                       offset_error_s=np.nan, emg_onset_s=_first_on(t, e, onoff), force_onset_s=np.nan,
                       emg_offset_s=_last_off(t, e, onoff), force_offset_s=np.nan)
        else:
            lag = best_lag(e, f, dt, settings.max_lag_s)
            timing = timing_error(t, e, f, **onoff)
            row.update(correlation=pearson(e, f), lag_s=lag.lag_s, lag_r=lag.r, lag_at_bound=lag.at_bound,
                       onset_error_s=timing.onset_error_s, offset_error_s=timing.offset_error_s,
                       emg_onset_s=_first_on(t, e, onoff), force_onset_s=_first_on(t, f, onoff),
                       emg_offset_s=_last_off(t, e, onoff), force_offset_s=_last_off(t, f, onoff))
        rows.append(row)
    return rows


def torque_correlations(emg: pd.DataFrame, torques: pd.DataFrame, joint: str = "elbow_flexion") -> dict[str, float]:
    """Pearson r of the joint's inverse-dynamics torque against each group's envelope, on the envelope's times within
    the torques' span: its flexion part (positive) against the biceps, its extension part against the triceps.

    A solve that carries the recorded motion's load without co-contraction gives each group a force proportional to
    that part of the torque (one muscle group per sign), so these are what such a solve follows the EMG by: a low r
    here says the load model (what the motion's inverse dynamics assumes acts on the hand), not the cost, is what
    disagrees with the EMG."""
    t, tt = emg["time"].to_numpy(), torques["time"].to_numpy()
    inside = (t >= tt[0] - 1e-9) & (t <= tt[-1] + 1e-9)
    tau = np.interp(t[inside], tt, torques[joint].to_numpy())
    parts = {"biceps": np.maximum(tau, 0.0), "triceps": np.maximum(-tau, 0.0)}
    return {g: pearson(emg[g].to_numpy()[inside], parts[g]) if np.ptp(parts[g]) > 0 else np.nan for g in GROUPS}


def variation_per_s(time, x) -> float:
    """Total variation of x over its peak, per second: about 2 per burst-second for a smooth burst; tens when a
    solve's forces chatter between collocation points (a numerical artefact, not a force estimate)."""
    t, x = np.asarray(time, float), np.asarray(x, float)
    peak = float(np.max(np.abs(x)))
    return float(np.sum(np.abs(np.diff(x))) / peak / (t[-1] - t[0])) if peak > 0 else 0.0


def cocontraction(time, biceps, triceps, settings: ComparisonSettings, silent: dict[str, bool] | None = None) -> dict:
    """Both ways of measuring co-contraction (module docstring) for one pair of signals on the same times.
    A silent group (`silent[group]`) is never on, and its level is 0."""
    t = np.asarray(time, float)
    signals = {"biceps": np.asarray(biceps, float), "triceps": np.asarray(triceps, float)}
    silent = silent or {}
    level = {g: (np.zeros_like(x) if silent.get(g) else _peak_normalised(x)) for g, x in signals.items()}
    low = {g: ([] if silent.get(g) else on_off(t, x, threshold=settings.cocontraction_threshold,
                                                 **_durations(settings)))
           for g, x in signals.items()}
    bursts = {g: ([] if silent.get(g) else on_off(t, x, **(settings.onoff or {}))) for g, x in signals.items()}
    overlap = _intersections(low["biceps"], low["triceps"])
    out = {"overlap_s": float(sum(b - a for a, b in overlap)), "overlap_fraction":
           float(sum(b - a for a, b in overlap) / (t[-1] - t[0])), "overlap_intervals_s": overlap}
    for agonist, antagonist in (("biceps", "triceps"), ("triceps", "biceps")):
        mask = _within(t, bursts[agonist])
        out[f"{antagonist}_during_{agonist}"] = float(level[antagonist][mask].mean()) if mask.any() else np.nan
    return out


def _peak_normalised(x: np.ndarray) -> np.ndarray:
    return normalised(x)[0] if np.max(x) > 0 else np.zeros_like(x)


def _durations(settings: ComparisonSettings) -> dict:
    onoff = settings.onoff or {}
    return {k: onoff[k] for k in ("min_duration_s", "min_gap_s") if k in onoff}


def _within(t: np.ndarray, bursts: list[tuple[float, float]]) -> np.ndarray:
    mask = np.zeros(t.shape, bool)
    for on, off in bursts:
        mask |= (t >= on) & (t <= off)
    return mask


def _intersections(a: list[tuple[float, float]], b: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Where two sets of disjoint intervals overlap."""
    out = []
    for a0, a1 in a:
        for b0, b1 in b:
            lo, hi = max(a0, b0), min(a1, b1)
            if hi > lo:
                out.append((float(lo), float(hi)))
    return sorted(out)


def _first_on(t, x, onoff) -> float:
    bursts = on_off(t, x, **onoff)
    return bursts[0][0] if bursts else np.nan


def _last_off(t, x, onoff) -> float:
    bursts = on_off(t, x, **onoff)
    return bursts[-1][1] if bursts else np.nan


def rank_costs(table: pd.DataFrame) -> pd.DataFrame:
    """Per cost: the mean correlation over groups and hand loads (a silent group counts as 0), of converged solves
    only, with the number of solves left out; best first."""
    usable = table[table["solve_success"]].copy()
    usable["r_for_ranking"] = usable["correlation"].where(~usable["force_silent"], 0.0)
    ranked = usable.groupby("cost").agg(mean_correlation=("r_for_ranking", "mean"),
                                        min_correlation=("r_for_ranking", "min"),
                                        mean_abs_lag_s=("lag_s", lambda s: float(np.nanmean(np.abs(s)))
                                                        if s.notna().any() else np.nan),
                                        mean_abs_onset_error_s=("onset_error_s", lambda s: float(np.nanmean(np.abs(s)))
                                                                if s.notna().any() else np.nan),
                                        silent_groups=("force_silent", "sum"))
    left_out = table[~table["solve_success"]].groupby("cost").size()
    ranked["non_converged_left_out"] = left_out.reindex(ranked.index).fillna(0).astype(int)
    return ranked.sort_values("mean_correlation", ascending=False).reset_index()
