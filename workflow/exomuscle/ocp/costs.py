"""Muscle cost functions Ω of the study (Eq. 4.7-4.9), as CasADi expressions of the muscle forces.

Units are SI (forces in N, PCSA in m²): with them the magnitudes of the weighted terms match the study's
weights of Table 4.13 (p_Mu·Mu of the order of p_Q·Q, as its rule for the p_Mu bound requires); with PCSA in
cm² the muscle term would be 10⁴-10¹² times too small to share the forces.
Wen's cost takes the cube root of a sum of cubes that changes sign when a muscle works below its
co-contraction force; the real cube root has an infinite slope at zero, so we use the smooth, odd
s·(s² + ε²)^(-1/3), equal to cbrt(s) for |s| ≫ ε and differentiable everywhere.
"""
from __future__ import annotations

import casadi as ca

COSTS = ("cr", "fo", "wen")
COST_NAMES = {"cr": "Crowninshield", "fo": "Forster", "wen": "Wen"}
FORSTER_XS = 0.125
WEN_SLOPE, WEN_OFFSET = 6.67, 7.57  # x_s = 6.67 Q_E + 7.57 (N, with Q_E in N·m)


def smooth_cbrt(s, epsilon: float):
    return s * (s**2 + epsilon**2) ** (-1.0 / 3.0)


def crowninshield(F, pcsa):
    """Eq. 4.7: sqrt(Σ (F/PCSA)²)."""
    return ca.sqrt(ca.sumsqr(F / pcsa) + 1e-12)


def forster(F, fmax, xs: float = FORSTER_XS):
    """Eq. 4.8: Σ (F/Fmax - x_s)²."""
    return ca.sumsqr(F / fmax - xs)


def wen(F, pcsa, elbow_torque, epsilon: float):
    """Eq. 4.9: cbrt(Σ ((F - x_s)/PCSA)³) with x_s = 6.67 Q_E + 7.57."""
    xs = WEN_SLOPE * elbow_torque + WEN_OFFSET
    return smooth_cbrt(ca.sum1(((F - xs) / pcsa) ** 3), epsilon)


def muscle_cost(name: str, F, fmax, pcsa, elbow_torque, wen_epsilon: float):
    if name == "cr":
        return crowninshield(F, pcsa)
    if name == "fo":
        return forster(F, fmax)
    if name == "wen":
        return wen(F, pcsa, elbow_torque, wen_epsilon)
    raise ValueError(f"muscle cost {name!r} is not one of {COSTS}")
