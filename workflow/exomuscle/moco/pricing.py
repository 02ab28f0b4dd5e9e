"""Moco's reserves priced as our Crowninshield solve prices its generalised forces (moco.reserves.pricing: ours).

Ours minimises, at each instant, p_Q Σ_j (Q_j/τ_j)² + p_Mu N with N = √Σ_k (F_k/PCSA_k)² (Eq. 4.7, SI units);
MocoInverse minimises Σ_k (F_k/F_max,k)² + Σ_j (Q_j/τ_M,j)². Both split a joint torque between muscles and
generalised forces where their marginal prices meet. Their optimality conditions are the same, up to one factor on
the multipliers, when

    τ_M,j = τ_j · κ · √(p_Mu / (2 p_Q N)),   κ = F_max/PCSA (the same for every muscle, Table 3.1: within 2.4 %).

N is our solution's stress norm, which changes along the motion, and τ_M must be one number per actuator: it is
taken at N's time mean (`stress_norm`), exact for a motion at constant effort. Between muscles the two costs share
alike at every instant (F ∝ d·PCSA²), so this is the one setting where the two can differ, now priced alike.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

def stress_norm(forces: pd.DataFrame, muscles: Sequence[str], pcsa_cm2: Sequence[float]) -> np.ndarray:
    """N = √Σ (F/PCSA)² (N/m²) at each row of `forces` (one column per muscle, N)."""
    stress = forces[list(muscles)].to_numpy() / (np.asarray(pcsa_cm2, dtype=float) * 1e-4)
    return np.sqrt(np.sum(stress**2, axis=1))


def equivalent_reserves(weights: Mapping[str, float], optimal_forces_nm: Mapping[str, float], mean_norm: float,
                        fmax_over_pcsa: float) -> dict[str, float]:
    """τ_M (N·m) of each coordinate's reserve: the module docstring's formula. weights: p_Q and p_Mu of our solve;
    optimal_forces_nm: our τ_opt per coordinate (stats.json generalised_forces); mean_norm in N/m²;
    fmax_over_pcsa in N/m²."""
    p_q, p_mu = float(weights.get("p_Q") or 0.0), float(weights.get("p_Mu") or 0.0)
    if not (p_q > 0 and p_mu > 0):
        raise ValueError(f"moco.reserves.pricing: ours needs positive p_Q and p_Mu in our solve, got p_Q {p_q!r}, "
                         f"p_Mu {p_mu!r} (set moco.reserves.pricing: fixed)")
    if not (mean_norm > 0 and fmax_over_pcsa > 0):
        raise ValueError(f"moco.reserves.pricing: ours needs muscles that act (mean stress norm {mean_norm!r} N/m²)")
    factor = fmax_over_pcsa * np.sqrt(p_mu / (2.0 * p_q * mean_norm))
    return {name: float(tau * factor) for name, tau in optimal_forces_nm.items()}


def reserves_from_solve(stats: Mapping, forces: pd.DataFrame, muscles: Sequence[str], fmax: Sequence[float],
                        pcsa_cm2: Sequence[float]) -> tuple[dict[str, float], dict]:
    """Moco's reserve optimal forces from one of our solves (its stats.json and forces), and how they were found."""
    if stats.get("cost") != "cr":
        raise ValueError(f"moco.reserves.pricing: ours prices Moco's reserves from a Crowninshield solve (Moco's "
                         f"sum of squares matches Eq. 4.7's norm only), but moco.variant solves {stats.get('cost')!r}; "
                         f"set moco.variant: amm-cr or moco.reserves.pricing: fixed")
    taus = {name: g["optimal_force_nm"] for name, g in stats["generalised_forces"].items()}
    norm = stress_norm(forces, muscles, pcsa_cm2)
    kappa = float(np.mean(np.asarray(fmax, dtype=float) / (np.asarray(pcsa_cm2, dtype=float) * 1e-4)))
    reserves = equivalent_reserves(stats["weights"], taus, float(np.mean(norm)), kappa)
    return reserves, {"pricing": "ours", "mean_stress_norm_n_m2": float(np.mean(norm)),
                      "fmax_over_pcsa_n_m2": kappa, "p_Q": stats["weights"]["p_Q"], "p_Mu": stats["weights"]["p_Mu"],
                      "our_optimal_forces_nm": taus}
