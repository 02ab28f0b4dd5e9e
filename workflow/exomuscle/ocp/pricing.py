"""What each coordinate's generalised force Q_H stands for, and its price in the torque term Q = ∫ Σ (Q_H/τ_opt)².

With muscles in the model, a coordinate's Q_H is either
- a *reserve*: the model's muscles actuate the coordinate (the elbow), and Q_H only makes up what they cannot; kept
  weak (a small optimal torque τ_opt), so that the muscles carry the joint;
- a *residual*: the model has no muscle of its own there (thorax, girdle, shoulder, wrist), and Q_H stands in for
  the muscles left out; priced low enough that the modelled muscles that merely cross the joint (BIClong and
  TRIlong at the shoulder) are not handed its job.
Without muscles (the arm-only model) every Q_H is a residual.

This is OpenSim's and Moco's convention: an actuator of optimal force τ_opt costs (Q/τ_opt)², a muscle (F/F_max)².
Here the torque term keeps the study's weight p_Q in front: τ_opt is in N·m against 1 N·m, so that
`pricing: study` (Eq. 4.5: β = beta_elbow on the elbow when muscles act, 1 elsewhere) is τ_opt = 1/√β N·m on the
elbow and 1 N·m on every other coordinate, and the study's weights (Table 4.13) keep their meaning. `optimal_force`
prices each role by its own τ_opt (config ocp.generalised_forces), and any coordinate by name.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

PRICINGS = ("study", "optimal_force")
RESERVE, RESIDUAL = "reserve", "residual"


@dataclass(frozen=True)
class Pricing:
    """The config's ocp.generalised_forces (and beta_elbow, Eq. 4.5's β of the study's pricing)."""

    pricing: str = "study"
    reserves: tuple[str, ...] = ("elbow_flexion",)
    reserve_nm: float = 0.01
    residual_nm: float = 1.0
    coordinates: Mapping[str, float] = field(default_factory=dict)
    beta_elbow: float = 1000.0

    def __post_init__(self):
        if self.pricing not in PRICINGS:
            raise ValueError(f"ocp.generalised_forces.pricing: {self.pricing!r} is not one of {PRICINGS}")
        for what, value in (("optimal_force_nm.reserve", self.reserve_nm),
                            ("optimal_force_nm.residual", self.residual_nm), ("beta_elbow", self.beta_elbow),
                            *((f"coordinates.{k}", v) for k, v in self.coordinates.items())):
            if not value > 0:
                raise ValueError(f"ocp.generalised_forces.{what}: must be positive, got {value!r}")
        if self.pricing == "study" and self.coordinates:
            raise ValueError("ocp.generalised_forces.coordinates price Q_H by its optimal torque: set pricing: "
                             "optimal_force (the study's Eq. 4.5 has none)")
        object.__setattr__(self, "reserves", tuple(self.reserves))
        object.__setattr__(self, "coordinates", dict(self.coordinates))

    @classmethod
    def from_config(cls, ocp_cfg: Mapping) -> "Pricing":
        g = ocp_cfg.get("generalised_forces") or {}
        tau = g.get("optimal_force_nm") or {}
        return cls(pricing=g.get("pricing", cls.pricing), reserves=tuple(g.get("reserves", cls.reserves)),
                   reserve_nm=float(tau.get(RESERVE, cls.reserve_nm)),
                   residual_nm=float(tau.get(RESIDUAL, cls.residual_nm)),
                   coordinates={k: float(v) for k, v in (g.get("coordinates") or {}).items()},
                   beta_elbow=float(ocp_cfg.get("beta_elbow", cls.beta_elbow)))

    def roles(self, names: Sequence[str], muscles: bool) -> list[str]:
        """Each coordinate's role: a reserve where the muscles act and the config names it, else a residual."""
        self._check_names(names)
        return [RESERVE if muscles and n in self.reserves else RESIDUAL for n in names]

    def optimal_forces(self, names: Sequence[str], muscles: bool, elbow: str = "elbow_flexion") -> np.ndarray:
        """τ_opt (N·m) of each coordinate's generalised force."""
        roles = self.roles(names, muscles)
        if self.pricing == "study":
            return np.array([1.0 / np.sqrt(self.beta_elbow) if muscles and n == elbow else 1.0 for n in names])
        tau = np.array([self.reserve_nm if r == RESERVE else self.residual_nm for r in roles])
        for name, value in self.coordinates.items():
            tau[list(names).index(name)] = value
        return tau

    def _check_names(self, names: Sequence[str]) -> None:
        for key, given in (("reserves", self.reserves), ("coordinates", tuple(self.coordinates))):
            unknown = sorted(set(given) - set(names))
            if unknown:
                raise KeyError(f"ocp.generalised_forces.{key}: {unknown} are not coordinates of the model "
                               f"({', '.join(names)})")
