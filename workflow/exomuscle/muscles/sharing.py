"""How a solve shares a joint's torque between muscles and generalised forces: what a physiologist checks before
believing the forces (beside the solver's convergence).

Each function takes plain arrays along the motion (rows: instants) so that a solve's responses, the functional
tasks and the exoskeleton's validation measure the same way:
- `antagonist_share_pct`: the muscles whose moment about a coordinate opposes the muscles' net moment are its
  antagonists; their share of the total absolute moment, integrated over the motion. 0 when every active muscle
  pulls the way the joint turns (Crowninshield's cost never pays for an opposing force), up to 50 % when the
  opposing moments cancel the agonists';
- `muscle_share_pct`: the RMS of the muscles' net moment about a coordinate over the RMS of the torque the user's
  actuators deliver there (muscles plus generalised force). At a *residual* coordinate, whose own muscles the
  model leaves out (the shoulder), it is how much of that joint's job the modelled muscles were handed;
- `peak_share_pct`: a generalised force's peak over the peak of the coordinate's torque, OpenSim's check of a
  *reserve* (peak reserve torque under 10 % of the peak joint torque, its simulation guidelines);
- `peak_activation`: the largest F/F_max of any muscle at any instant.
"""
from __future__ import annotations

import numpy as np

#: The scalar sharing responses of every solve with muscles (stats.json, responses.csv, the tasks' tables).
RESPONSES = ("antagonist_share_pct", "residual_muscle_share_pct", "reserve_peak_share_pct", "peak_activation")


def _integral(values: np.ndarray, weights: np.ndarray | None) -> float:
    return float(np.sum(values) if weights is None else np.dot(weights, values))


def antagonist_share_pct(moments: np.ndarray, weights: np.ndarray | None = None) -> float | None:
    """moments (instants, muscles) about one coordinate, N·m; weights: the quadrature weight of each instant (None:
    equal). None where no muscle produces a moment."""
    m = np.atleast_2d(np.asarray(moments, float))
    net = m.sum(axis=1, keepdims=True)
    opposing = np.where(np.sign(m) * np.sign(net) < 0, np.abs(m), 0.0).sum(axis=1)
    total = _integral(np.abs(m).sum(axis=1), weights)
    return None if total <= 0 else 100.0 * _integral(opposing, weights) / total


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.asarray(x, float) ** 2)))


def muscle_share_pct(muscle_torque: np.ndarray, delivered_torque: np.ndarray) -> float | None:
    """RMS of the muscles' net moment over RMS of the delivered torque (%); None where that torque is zero."""
    total = _rms(delivered_torque)
    return None if total <= 0 else 100.0 * _rms(muscle_torque) / total


def peak_share_pct(generalised_force: np.ndarray, delivered_torque: np.ndarray) -> float | None:
    """Peak |generalised force| over peak |delivered torque| (%); None where that torque is zero."""
    peak = float(np.max(np.abs(delivered_torque))) if np.size(delivered_torque) else 0.0
    return None if peak <= 0 else 100.0 * float(np.max(np.abs(generalised_force))) / peak


def peak_activation(forces: np.ndarray, fmax: np.ndarray) -> tuple[float, int]:
    """(largest F/F_max, the index of its muscle); forces (instants, muscles)."""
    ratio = np.atleast_2d(np.asarray(forces, float)) / np.asarray(fmax, float)
    per_muscle = ratio.max(axis=0)
    k = int(np.argmax(per_muscle))
    return float(per_muscle[k]), k
