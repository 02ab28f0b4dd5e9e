"""How rough a control is: RMS of its second difference over its time-ordered samples, relative to its RMS.

A muscle force that alternates between neighbouring collocation points (a flat minimum with the controls free at
every point: an artefact of the transcription, not a muscle's behaviour) has a second difference of the order of
the force itself; a force that varies smoothly over the trial has one of order (h·ω)² of it, h the sample spacing
and ω the motion's frequency. So

    roughness(x) = RMS_i(Δ²x_i) / RMS_i(x_i),
    Δ²x_i = 2·(x̄_i − x_i),  x̄_i = the straight line through (t_{i−1}, x_{i−1}) and (t_{i+1}, x_{i+1}) at t_i,

over the interior samples i = 1 ... n−2 (numerator) and all n samples (denominator). On evenly spaced samples Δ²x_i
is the plain second difference x_{i−1} − 2 x_i + x_{i+1}: an alternating ±1 sequence gives 4 (n ≥ 3), a straight
line 0. On unevenly spaced ones, such as Radau points (three per interval at 0.155, 0.645 and 1 of it), the
neighbours are interpolated at the sample's own time, so a force that is linear in time still gives 0 and only
what departs from the line through its neighbours counts: the points of a Radau interval and those of its
neighbours are one time-ordered sequence, nothing distinguishes an interval's boundary. Controls constant per
interval are one sample per interval, taken at its midpoint (RadauGrid.control_times): a steady step from one
interval to the next is not rough, an alternation between intervals is. A signal that is zero throughout has
roughness 0; fewer than three samples have no second difference, and give 0 too.
"""
from __future__ import annotations

import numpy as np


def second_difference(x: np.ndarray, times: np.ndarray | None = None) -> np.ndarray:
    """Δ²x over the last axis (length n -> n − 2) at the samples' times (None: evenly spaced)."""
    x = np.asarray(x, float)
    n = x.shape[-1]
    if n < 3:
        return np.zeros(x.shape[:-1] + (0,))
    if times is None:
        return x[..., :-2] - 2 * x[..., 1:-1] + x[..., 2:]
    t = np.asarray(times, float)
    if t.shape != (n,) or np.any(np.diff(t) <= 0):
        raise ValueError(f"times must be {n} increasing values, one per sample")
    before, after = t[1:-1] - t[:-2], t[2:] - t[1:-1]
    line = (x[..., :-2] * after + x[..., 2:] * before) / (before + after)
    return 2 * (line - x[..., 1:-1])


def roughness(x: np.ndarray, times: np.ndarray | None = None) -> np.ndarray | float:
    """RMS(Δ²x) / RMS(x) of each row of x (samples along the last axis, in time order; module docstring)."""
    x = np.asarray(x, float)
    d2 = second_difference(x, times)
    if d2.shape[-1] == 0:
        out = np.zeros(x.shape[:-1])
    else:
        rms_x = np.sqrt(np.mean(x**2, axis=-1))
        rms_d2 = np.sqrt(np.mean(d2**2, axis=-1))
        out = np.divide(rms_d2, rms_x, out=np.zeros_like(rms_x), where=rms_x > 0)
    return float(out) if out.ndim == 0 else out
