"""Is the device neither over- nor under-constrained along a task? The mobility count and a frame-by-frame check.

The count (Device.mobility) says whether h_v is square; the check says whether it is regular where the task
goes: at every frame, Newton closes the loop (|h|∞), h_v is square with full rank and a finite condition number
(2-norm; h mixes metres and sines of angles, q_v metres and radians, so the number is relative to that choice of
units), and every device joint is inside its range.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from exomuscle.exo.device.loop import Loop, LoopDidNotClose


@dataclass
class AssemblyReport:
    frames: pd.DataFrame  # frame, residual, condition, rank, in_range, joints_out_of_range
    q_v: np.ndarray
    square: bool

    @property
    def ok(self) -> bool:
        return bool(self.square and self.frames["in_range"].all() and (self.frames["rank"] == self.n).all())

    @property
    def n(self) -> int:
        return self.q_v.shape[1]

    def summary(self) -> dict:
        f = self.frames
        return {"frames": int(len(f)), "square": self.square, "ok": self.ok,
                "max_residual": float(f["residual"].max()), "max_condition": float(f["condition"].max()),
                "min_condition": float(f["condition"].min()), "frames_out_of_range": int((~f["in_range"]).sum())}


def check_assembly(loop: Loop, q_u: np.ndarray, q_v0: np.ndarray | None = None,
                   range_margin: float = 0.0, keep_going: bool = False) -> AssemblyReport:
    """Close the loop along q_u (N, n_u) and report, per frame, the residual, h_v's condition number and rank,
    and the joints outside [lower + margin, upper − margin]. `keep_going`: a frame where Newton finds no closure
    keeps Newton's last iterate (its residual says how far from closed), is reported out of range, and the next
    frame starts from the last closed one."""
    device = loop.sdev.device
    square = device.n_q == device.n_equations
    q_v = _closed_path(loop, np.atleast_2d(q_u), q_v0) if keep_going else loop.solve_path(q_u, q_v0)
    rows = []
    names = np.array(device.coordinate_names)
    for k, (qu, qv) in enumerate(zip(np.atleast_2d(q_u), q_v)):
        h, _, h_v = (np.asarray(x) for x in loop.sdev.loop_jacobians(qu, qv))
        out = (qv < device.lower + range_margin) | (qv > device.upper - range_margin) \
            | (np.abs(h).max(initial=0.0) > 1e3 * loop.tolerance)
        rows.append({"frame": k, "residual": float(np.abs(h).max(initial=0.0)),
                     "condition": float(np.linalg.cond(h_v)) if square else np.inf,
                     "rank": int(np.linalg.matrix_rank(h_v)), "in_range": not out.any(),
                     "joints_out_of_range": " ".join(names[out])})
    return AssemblyReport(pd.DataFrame(rows), q_v, square)


def _closed_path(loop: Loop, q_u: np.ndarray, q_v0) -> np.ndarray:
    guess = loop.from_reference(q_u[0]) if q_v0 is None else np.asarray(q_v0, float)
    out = np.empty((q_u.shape[0], loop.sdev.n_v))
    for k, qu in enumerate(q_u):
        try:
            guess = out[k] = loop.solve(qu, guess)
        except LoopDidNotClose:
            out[k] = np.asarray(loop._newton(guess, qu)).ravel()
    return out
