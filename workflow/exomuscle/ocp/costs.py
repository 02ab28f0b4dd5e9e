"""Muscle cost functions Ω of the study (Eq. 4.7-4.9), as CasADi expressions of the muscle forces.

Units are SI (forces in N, PCSA in m²): with them the magnitudes of the weighted terms match the study's
weights of Table 4.13 (p_Mu·Mu of the order of p_Q·Q, as its rule for the p_Mu bound requires); with PCSA in
cm² the muscle term would be 10⁴-10¹² times too small to share the forces.
Wen's cost takes the cube root of a sum of cubes that changes sign when a muscle works below its
co-contraction force; the real cube root has an infinite slope at zero, so we use the smooth, odd
s·(s² + ε²)^(-1/3), equal to cbrt(s) for |s| ≫ ε and differentiable everywhere.
Wen's cost is also not convex (cubes of the muscles below that force are concave in F): IPOPT's Newton model
of it is made convex (`wen_convex_hessian`), which changes the steps, never the optimality conditions.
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


def wen_stresses(F, pcsa, elbow_torque):
    """σ = (F - x_s)/PCSA with x_s = 6.67 Q_E + 7.57: each muscle's stress above its co-contraction force."""
    return (F - (WEN_SLOPE * elbow_torque + WEN_OFFSET)) / pcsa


def wen(F, pcsa, elbow_torque, epsilon: float):
    """Eq. 4.9: cbrt(Σ σ³)."""
    return smooth_cbrt(ca.sum1(wen_stresses(F, pcsa, elbow_torque) ** 3), epsilon)


def wen_convex_hessian(F, pcsa, elbow_torque, epsilon: float):
    """A positive semi-definite stand-in for the Hessian of Wen's cost in F, for IPOPT's Newton model.

    With c the (smoothed) cube root and S = Σ σ_i³, σ_i = (F_i - x_s)/PCSA_i, the exact Hessian is
    c'(S) diag(6 σ_i / PCSA_i²) + c''(S) ∇S ∇Sᵀ: indefinite wherever a muscle is below its co-contraction force
    (σ_i < 0) and, for S > 0, along ∇S. Taking |σ_i| and dropping a negative c'' keeps what is exact where the
    cost is convex and makes the model convex elsewhere; the gradient, hence the solution, stays exact."""
    sigma = wen_stresses(F, pcsa, elbow_torque)
    s = ca.SX.sym("s")
    c = smooth_cbrt(s, epsilon)
    dc = ca.gradient(c, s)
    derivatives = ca.Function("cbrt_derivatives", [s], [dc, ca.gradient(dc, s)])
    d1, d2 = derivatives(ca.sum1(sigma**3))
    grad_s = 3 * sigma**2 / pcsa
    return d1 * ca.diag(6 * ca.fabs(sigma) / pcsa**2) + ca.fmax(d2, 0) * ca.mtimes(grad_s, grad_s.T)


def muscle_cost(name: str, F, fmax, pcsa, elbow_torque, wen_epsilon: float):
    if name == "cr":
        return crowninshield(F, pcsa)
    if name == "fo":
        return forster(F, fmax)
    if name == "wen":
        return wen(F, pcsa, elbow_torque, wen_epsilon)
    raise ValueError(f"muscle cost {name!r} is not one of {COSTS}")
