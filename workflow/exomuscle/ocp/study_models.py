"""The study's two models as compositions of engine parts (Eq. 4.1-4.9): the arm-only model (AOM) and the
arm-and-muscles model (AMM) with one muscle cost.

- `arm`: states q (joint limits) and q̇ (velocity bound), algebraic q̈ (implicit dynamics: inverse dynamics
  must equal the applied torques at every collocation point, which avoids factorising the mass matrix inside the
  NLP; a prototype measured it several times faster than the explicit M⁻¹ form, for the same solution), the
  tracking term T = ∫ |q − q_id|², and the arm's inverse dynamics as the generalised force the motion requires;
- `joint_torques`: a generalised force Q_H on every coordinate, a reserve or a residual, and its term
  Q = ∫ Σ (Q_H/τ_opt)² (ocp.pricing: Eq. 4.5's β = 1/τ_opt², or an optimal torque per role; `torque_weights`
  overrides β on the coordinates it names); its responses, and the muscles' with it, say how the joints' torque
  is shared (muscles.sharing: the elbow's antagonist share, the muscles' share of each residual coordinate they
  cross, each reserve's peak share, the peak activation);
- `muscles` (AMM): the seven forces F_M in [0, F_max], the muscle term Mu = ∫ Ω(F) with Ω Crowninshield's,
  Forster's or Wen's cost (ocp.costs), applied through the moment arms as D(q)ᵀ F; and the force-rate term
  dF ≈ ∫ Σ (Ḟ/F_max)² dt over neighbouring control samples (parts.RateTerm), weighted by p_dF, a setting rather
  than a design weight: `force_rate_weight` is its value at the study's weights, and p_dF follows p_Mu
  (p_dF = force_rate_weight · p_Mu / p_Mu at the study's weights), so the smoothing keeps its small share of the
  muscle term at whatever weights a calibration finds (an absolute p_dF decided the sharing at weights where
  p_Mu·Mu is small).
`prepare_ocp(model, data, settings)` builds the engine on one of them (bioptim's factory, here from the config).
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields

import casadi as ca
import numpy as np

from exomuscle.core.vocabulary import ARM_ONLY, COSTS, MODELS, parse_variant, variant_of
from exomuscle.model.definition import Model
from exomuscle.model.symbolic import SymbolicModel
from exomuscle.muscles.definition import MUSCLES, load_parameters
from exomuscle.muscles.geometry import MuscleGeometry
from exomuscle.ocp.costs import muscle_cost, wen_convex_hessian
from exomuscle.ocp.engine import OCP, Solution, Transcription
from exomuscle.muscles import sharing
from exomuscle.ocp.parts import (
    APPLIED,
    REQUIRED,
    AlgebraicBlock,
    ControlBlock,
    Dynamics,
    NewtonModel,
    Part,
    Problem,
    RateTerm,
    StateBlock,
    Term,
)
from exomuscle.ocp.pricing import RESERVE, Pricing
from exomuscle.ocp.roughness import roughness
from exomuscle.ocp.task_data import TaskData

ELBOW = "elbow_flexion"
# The forces' initial guess: `floor`, every muscle at 1 % of F_max and the generalised forces carrying inverse
# dynamics; `elbow_sharing`, the elbow's inverse-dynamics torque shared among the muscles that produce its sign as
# Crowninshield's optimum on the elbow alone shares it (F ∝ d·PCSA², StudyModel.elbow_sharing), the generalised
# forces carrying the rest.
INITIAL_FORCES = ("floor", "elbow_sharing")
FORCE_FLOOR = 0.01  # of F_max: the floor guess, and the least force of the elbow-sharing one
WEN_TORQUES = ("inverse_dynamics", "control")
WEN_HESSIANS = ("convex", "exact")
# Wen's cost is not convex (a cube root of a sum of cubes, flat in the forces); with its exact Hessian IPOPT
# corrects the inertia at almost every step and creeps (284 iterations, 22 s on E.FE at the study's weights).
# With the convex Newton model (OCPSettings.wen_hessian) the monotone barrier update from IPOPT's mu_init 0.1
# takes 108 iterations, 4.4 s; from mu_init 1e-3, 70 and 2.9 s, to a lower minimum (most forces end at their
# zero bound, where a small barrier starts them). Over the study's Wen design: 52 s against 75 s (mu_init 0.1)
# and 261 s (exact Hessian), the lowest of the three at 10 of 15 points, at most 0.9 % above the lowest at the
# others (benchmarks/ocp_levers.py --sections wen).
COST_IPOPT = {"wen": {"mu_strategy": "monotone", "mu_init": 1e-3}}
# The AMM Hessian pays for -Og; the others compile at -O0 (ocp.compile_cache says why).
COMPILE_LEVELS = {"amm": {"hess": "-Og"}, "aom": {}}
# A muscle counts as active, for the roughness figure stats.json summarises, above 1 % of its peak force (RMS).
ACTIVE_RRMS_FM_PCT = 1.0
# The study's muscle weights (Table 4.13), the reference of force_rate_weight: p_dF = force_rate_weight · p_Mu /
# STUDY_P_MU[cost]. A published constant rather than ocp.study_weights, so that editing the weights of the
# study-weights solves does not change every other solve's smoothing.
STUDY_P_MU = {"cr": 8.9e-9, "fo": 8.0e-4, "wen": 9.9e-9}


@dataclass
class OCPSettings(Transcription):
    """The config's `ocp` and `muscles` settings of one solve of the study's models, on top of the transcription's
    (grid, IPOPT options, derivative path: engine.Transcription)."""

    model: str = "amm"
    cost: str = "cr"
    pricing: Pricing = field(default_factory=Pricing)  # what each Q_H stands for and its optimal torque
    wen_epsilon: float = 1e6  # (N/m²)³: the cube root is smoothed where the net stress is below 1e2 N/m²
    wen_torque: str = "inverse_dynamics"  # or "control": x_s from the residual elbow torque Q_H,E
    wen_hessian: str = "convex"  # IPOPT's Newton model of Wen's term: convexified (costs.wen_convex_hessian) or exact
    muscle_variant: str = "corrected"
    conditional_switch_deg: float = 2.0
    velocity_bound: float = 20.0     # rad/s
    torque_bound: float = 500.0      # N·m
    force_rate_weight: float = 1e-3  # p_dF of the force-rate term dF = ∫ Σ (Ḟ/F_max)² dt (s⁻¹) at STUDY_P_MU; AMM only
    force_rate_order: int = 2  # 1: first differences of F; 2: second differences (parts.RateTerm)
    initial_forces: str = "floor"  # the forces' initial guess: INITIAL_FORCES
    # β of the named coordinates in Q = ∫ Σ β Q_H² (the others keep theirs): the sizing's option of pricing only the
    # joints the device assists (exo.sizing.torque_weights); empty in every study model
    torque_weights: dict[str, float] = field(default_factory=dict)

    def __post_init__(self):
        if self.model not in MODELS:
            raise ValueError(f"OCP model {self.model!r} is not one of {MODELS}")
        if self.model != ARM_ONLY and self.cost not in COSTS:
            raise ValueError(f"muscle cost {self.cost!r} is not one of {COSTS}")
        if self.wen_torque not in WEN_TORQUES:
            raise ValueError(f"wen_torque {self.wen_torque!r} is not one of {WEN_TORQUES}")
        if self.initial_forces not in INITIAL_FORCES:
            raise ValueError(f"initial_forces {self.initial_forces!r} is not one of {INITIAL_FORCES}")
        if self.wen_hessian not in WEN_HESSIANS:
            raise ValueError(f"wen_hessian {self.wen_hessian!r} is not one of {WEN_HESSIANS}")
        if self.derivatives == "plain" and self.model == "amm" and self.cost == "wen" and self.wen_hessian != "exact":
            raise ValueError("derivatives 'plain' let nlpsol differentiate the NLP: it needs wen_hessian 'exact'")
        super().__post_init__()  # the grid and derivative settings

    @property
    def variant(self) -> str:
        return variant_of(self.model, None if self.model == ARM_ONLY else self.cost)

    @property
    def force_rate_per_p_mu(self) -> float:
        """p_dF / p_Mu: the force-rate weight at the study's muscle weight of this cost, divided by it."""
        return self.force_rate_weight / STUDY_P_MU[self.cost]

    def transcription(self) -> Transcription:
        """The transcription part alone (what the engine reads)."""
        return Transcription(**{f.name: getattr(self, f.name) for f in fields(Transcription)})


class StudyModel:
    """The study's arm (AOM) or arm and muscles (AMM) on a subject model, as engine parts; it also carries what
    the parts' responses and the stage's figures need (symbolic model, muscle geometry, F_max, PCSA)."""

    def __init__(self, model: Model, settings: OCPSettings):
        self.model, self.settings = model, settings
        self.names = list(model.coordinate_names)
        self.n = model.n_q
        self.elbow = self.names.index(ELBOW)
        self.sym = SymbolicModel(model)
        self.muscles = settings.model != ARM_ONLY
        params = load_parameters()
        self.fmax = np.array([params[m].peak_force for m in MUSCLES])
        self.pcsa = np.array([params[m].pcsa for m in MUSCLES]) * 1e-4  # cm² -> m²
        self.geometry = MuscleGeometry(self.sym, settings.muscle_variant, settings.conditional_switch_deg)
        self._wrist = self.sym.point_function("radius", model.joint("radiocarpal").location, "wrist")
        self.roles = settings.pricing.roles(self.names, self.muscles)
        self.prices = self._prices()
        if self.muscles:
            self._check_reserves(model)

    def _prices(self) -> np.ndarray:
        """β of each Q_H in Q = ∫ Σ β Q_H²: 1/τ_opt² from the pricing, or `torque_weights`' β where it names one."""
        beta = 1.0 / self.settings.pricing.optimal_forces(self.names, self.muscles) ** 2
        unknown = sorted(set(self.settings.torque_weights) - set(self.names))
        if unknown:
            raise KeyError(f"torque_weights: {unknown} are not coordinates of the model ({', '.join(self.names)})")
        for name, weight in self.settings.torque_weights.items():
            beta[self.names.index(name)] = float(weight)
        return beta

    @property
    def generalised_forces(self) -> dict[str, dict]:
        """{coordinate: {role, optimal_force_nm}} of the solves' Q_H, as stats.json records them (τ_opt = 1/√β;
        None for a Q_H left free, β = 0)."""
        return {n: {"role": r, "optimal_force_nm": float(b ** -0.5) if b > 0 else None}
                for n, r, b in zip(self.names, self.roles, self.prices)}

    def _check_reserves(self, model: Model) -> None:
        """A reserve stands beside muscles: a coordinate that no muscle crosses can only have a residual."""
        arms = np.asarray(self.geometry.moment_arms(model.neutral)).reshape(len(MUSCLES), self.n)
        idle = [n for n, r, crossed in zip(self.names, self.roles, np.any(np.abs(arms) > 1e-9, axis=0))
                if r == RESERVE and not crossed]
        if idle:
            raise ValueError(f"ocp.generalised_forces.reserves: no muscle of the model crosses {idle}; their "
                             "generalised forces are residuals")

    def problem(self) -> Problem:
        s = self.settings
        parts = [self.arm_part(), self.joint_torque_part()] + ([self.muscle_part()] if self.muscles else [])
        cost = s.cost if self.muscles else None
        return Problem(name=s.model, coordinates=tuple(self.names), parts=tuple(parts),
                       ipopt=COST_IPOPT.get(cost, {}), optimise=COMPILE_LEVELS[s.model],
                       info={"model": s.model, "cost": cost,
                             "muscle_variant": s.muscle_variant if self.muscles else None,
                             "pricing": s.pricing.pricing, "generalised_forces": self.generalised_forces},
                       context=self)

    # --- the parts --------------------------------------------------------------------------------------
    def arm_part(self) -> Part:
        names, v = tuple(self.names), self.settings.velocity_bound
        q = StateBlock("q", names, self.model.lower, self.model.upper, lambda s: s["q"], columns=names,
                       sto_columns=names, derivative="qd")
        qd = StateBlock("qd", names, -v, v, lambda s: s["qd"], columns=tuple(f"{n}_vel" for n in names),
                        derivative="qdd")
        qdd = AlgebraicBlock("qdd", names, -np.inf, np.inf, lambda s: s["qdd"])
        tracking = Term("T", "p_T", lambda pt: ca.sumsqr(pt["q"] - pt.data("q")))
        dynamics = Dynamics("arm_inverse_dynamics", REQUIRED,
                            lambda pt: self.sym.inverse_dynamics(pt["q"], pt["qd"], pt["qdd"], pt.data("gravity")))
        return Part("arm", states=(q, qd), algebraic=(qdd,), terms=(tracking,), dynamics=(dynamics,),
                    responses=(self.tracking_responses,))

    def joint_torque_part(self) -> Part:
        names, bound = tuple(self.names), self.settings.torque_bound
        beta = self.prices
        torques = ControlBlock("Q_H", names, -bound, bound, lambda smp: self.initial_split(smp)[1],
                               columns=tuple(f"{n}_torque" for n in names),
                               sto_columns=tuple(f"{n}_moment" for n in names))
        term = Term("Q", "p_Q", lambda pt: ca.sum1(beta * pt["Q_H"] ** 2))
        applied = Dynamics("joint_torques", APPLIED, lambda pt: pt["Q_H"])
        return Part("joint_torques", controls=(torques,), terms=(term,), dynamics=(applied,),
                    responses=(self.torque_responses,))

    def muscle_part(self) -> Part:
        s = self.settings
        fmax, pcsa = self.fmax, self.pcsa
        forces = ControlBlock("F_M", tuple(MUSCLES), 0.0, fmax, lambda smp: self.initial_split(smp)[0],
                              columns=tuple(MUSCLES), sto_columns=tuple(MUSCLES))
        newton = None
        rate = RateTerm("dF", "p_dF", "F_M", scale=fmax, default=s.force_rate_per_p_mu, relative_to="p_Mu",
                        order=s.force_rate_order)
        if s.cost == "wen" and s.wen_hessian == "convex":
            # in F only (with wen_torque "control" the curvature in Q_E is left out as well)
            newton = NewtonModel("F_M", lambda pt: wen_convex_hessian(pt["F_M"], pcsa, self._wen_torque(pt),
                                                                      s.wen_epsilon))
        term = Term("Mu", "p_Mu", lambda pt: muscle_cost(s.cost, pt["F_M"], fmax, pcsa, self._wen_torque(pt),
                                                         s.wen_epsilon), newton_model=newton)
        applied = Dynamics("muscles", APPLIED, lambda pt: self.geometry.moment_arms(pt["q"]).T @ pt["F_M"])
        return Part("muscles", controls=(forces,), terms=(term,), rate_terms=(rate,), dynamics=(applied,),
                    responses=(self.muscle_responses, self.sharing_responses))

    def initial_split(self, smp) -> tuple[np.ndarray | None, np.ndarray]:
        """The initial guess of the forces (K, 7) and of the generalised forces (K, n) at the task data `smp`: the
        generalised forces carry what the guessed forces leave of inverse dynamics (forces None without muscles)."""
        tau = np.asarray(smp["tau"], float)
        if not self.muscles:
            return None, tau
        if self.settings.initial_forces == "floor":
            return np.tile(FORCE_FLOOR * self.fmax, (tau.shape[0], 1)), tau
        forces, arms = self.elbow_sharing(np.asarray(smp["q"], float), tau[:, self.elbow])
        return forces, tau - np.einsum("kmn,km->kn", arms, forces)

    def elbow_sharing(self, q: np.ndarray, elbow_torque: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Crowninshield's optimum on the elbow alone at each sample: min Σ (F_i/PCSA_i)² with Σ d_i F_i = τ and
        F ≥ 0 gives F_i = λ d_i PCSA_i² over the muscles whose moment arm d_i has τ's sign (λ = τ / Σ d_i² PCSA_i²),
        bounded to [FORCE_FLOOR F_max, F_max]. Returns the forces (K, 7) and the moment arms (K, 7, n)."""
        arms = np.stack([np.asarray(self.geometry.moment_arms(qk)).reshape(len(MUSCLES), self.n) for qk in q])
        d = arms[:, :, self.elbow]
        share = np.where(d * np.sign(elbow_torque)[:, None] > 0, d * self.pcsa**2, 0.0)
        denominator = np.sum(share * d, axis=1)
        lam = np.divide(elbow_torque, denominator, out=np.zeros_like(elbow_torque), where=denominator > 0)
        return np.clip(lam[:, None] * share, FORCE_FLOOR * self.fmax, self.fmax), arms

    def _wen_torque(self, pt):
        """The elbow torque in Wen's x_s: the identified one, or the residual control Q_H,E."""
        return pt.data("tau")[self.elbow] if self.settings.wen_torque == "inverse_dynamics" else pt["Q_H"][self.elbow]

    # --- what a solution gives (Eq. 4.11, 4.16, 4.17) ---------------------------------------------------
    def wrist_positions(self, q: np.ndarray) -> np.ndarray:
        """Wrist (radiocarpal) centre in the thorax frame, (N, 3), for q (N, n)."""
        return np.asarray(self._wrist.map(q.shape[0])(q.T)).T

    def tracking_responses(self, sol: Solution) -> dict:
        """RMSE_traj (mm): RMS distance between the wrist centre of the solution and that of the identified
        kinematics, at every state point (the first node and all collocation points)."""
        time = sol.ocp.grid.state_times
        q = sol.trajectory.states_at_state_times("q").T
        error = np.linalg.norm(self.wrist_positions(q) - self.wrist_positions(sol.ocp.data.at(time)["q"]), axis=1)
        return {"rmse_traj_mm": float(1000 * np.sqrt(np.mean(error**2)))}

    def torque_responses(self, sol: Solution) -> dict:
        return {"residual_elbow_torque_rms_nm":
                float(np.sqrt(np.mean(sol.trajectory.controls["Q_H"][self.elbow] ** 2)))}

    def muscle_moments(self, sol: Solution) -> np.ndarray:
        """Each muscle's moment d_k(q) F_k about each coordinate at the collocation points, (P, muscles, n)."""
        qc = sol.trajectory.points["q"].T
        D = np.asarray(self.geometry.moment_arms.map(qc.shape[0])(qc.T)).reshape(len(MUSCLES), qc.shape[0], self.n)
        F = sol.trajectory.controls_at_points("F_M").T
        return np.transpose(D, (1, 0, 2)) * F[:, :, None]

    def sharing_responses(self, sol: Solution) -> dict:
        """How each joint's torque is shared (muscles.sharing), from the muscles' moments and Q_H at the collocation
        points: the antagonist share of the elbow moment; the muscles' share of the residual coordinates' torque,
        per coordinate they cross and over all of them (RMS over the coordinates and the motion); each reserve's
        peak over its joint's peak torque, and the largest of them; the peak activation and its muscle. The torque
        a joint gets is the muscles' moment plus its Q_H (with a device, what the user delivers)."""
        moments = self.muscle_moments(sol)
        by_muscles = moments.sum(axis=1)
        delivered = by_muscles + sol.trajectory.controls_at_points("Q_H").T
        crossed = np.any(np.abs(moments) > 0, axis=(0, 1))
        residual = [j for j, r in enumerate(self.roles) if r != RESERVE and crossed[j]]
        reserves = [j for j, r in enumerate(self.roles) if r == RESERVE]
        reserve_peak = {self.names[j]: sharing.peak_share_pct(delivered[:, j] - by_muscles[:, j], delivered[:, j])
                        for j in reserves}
        peak, k = sharing.peak_activation(sol.trajectory.controls_at_points("F_M").T, self.fmax)
        known = [v for v in reserve_peak.values() if v is not None]
        return {
            "antagonist_share_pct": sharing.antagonist_share_pct(moments[:, :, self.elbow], sol.ocp.grid.quadrature),
            "residual_muscle_share_pct": sharing.muscle_share_pct(by_muscles[:, residual], delivered[:, residual])
            if residual else None,
            "reserve_peak_share_pct": max(known) if known else None,
            "peak_activation": peak,
            "sharing": {"muscle_share_pct": {self.names[j]: sharing.muscle_share_pct(by_muscles[:, j], delivered[:, j])
                                             for j in residual},
                        "reserve_peak_share_pct": reserve_peak, "peak_activation_muscle": MUSCLES[k]},
        }

    def muscle_elbow_torque(self, sol: Solution) -> tuple[np.ndarray, np.ndarray]:
        """(Σ d_k F_k about the elbow, moment arms (P, 7)) at the collocation points."""
        qc = sol.trajectory.points["q"].T
        D = np.asarray(self.geometry.moment_arms.map(qc.shape[0])(qc.T)).reshape(len(MUSCLES), qc.shape[0], self.n)
        d_elbow = D[:, :, self.elbow].T
        F = sol.trajectory.controls_at_points("F_M").T
        return np.sum(d_elbow * F, axis=1), d_elbow

    def muscle_responses(self, sol: Solution) -> dict:
        """rRMSE_Q (%): inverse-dynamics elbow torque against the muscles' Σ d_k F_k, relative to the RMS of the
        former; rRMS_FM (%): RMS of each muscle force over the motion (its control samples), relative to its peak
        force; the roughness of each force over its control samples and of the muscles' elbow torque over the
        collocation points (ocp.roughness), and the largest force roughness among the muscles whose rRMS_FM
        exceeds ACTIVE_RRMS_FM_PCT (None if none does)."""
        tau_muscles, _ = self.muscle_elbow_torque(sol)
        tau_id = sol.ocp.sample["tau"][:, self.elbow]
        F = sol.trajectory.controls["F_M"]
        rrmse_q = 100 * np.sqrt(np.mean((tau_id - tau_muscles) ** 2)) / np.sqrt(np.mean(tau_id**2))
        rrms = dict(zip(MUSCLES, rrms_fm_pct(F, self.fmax).tolist()))
        rough = dict(zip(MUSCLES, roughness(F, sol.ocp.grid.control_times).tolist()))
        active = [rough[m] for m in MUSCLES if rrms[m] > ACTIVE_RRMS_FM_PCT]
        return {"rrmse_q_pct": float(rrmse_q), "rrms_fm_pct": rrms, "force_roughness": rough,
                "force_roughness_max_active": max(active) if active else None,
                "muscle_elbow_torque_roughness": roughness(tau_muscles, sol.ocp.grid.t_points)}


def rrms_fm_pct(forces: np.ndarray, fmax: np.ndarray) -> np.ndarray:
    """rRMS_FM (Eq. 4.17, %): each muscle's RMS force over its control samples (rows: muscles) relative to its
    peak isometric force. The samples are the collocation points, the same in every interval, so their plain mean
    weighs every interval alike."""
    forces = np.atleast_2d(np.asarray(forces, dtype=float))
    return 100.0 * np.sqrt(np.mean(forces**2, axis=1)) / np.asarray(fmax, dtype=float)


def prepare_ocp(model: Model, data: TaskData, settings: OCPSettings) -> OCP:
    """The engine on the study's AOM or AMM (settings.model, settings.cost), built and ready to solve."""
    return OCP(StudyModel(model, settings).problem(), data, settings.transcription())


def solver_settings(variant: str, solver_cfg: dict, muscles_cfg: dict) -> OCPSettings:
    """The settings of one variant's solves from the config's `ocp` and `muscles` sections."""
    model, cost = parse_variant(variant)
    return OCPSettings(model=model, cost=cost or "cr", n_intervals=solver_cfg["n_intervals"],
                       degree=solver_cfg["degree"], controls=solver_cfg["controls"],
                       pricing=Pricing.from_config(solver_cfg), wen_epsilon=solver_cfg["wen"]["epsilon"],
                       wen_torque=solver_cfg["wen"]["torque"], wen_hessian=solver_cfg["wen"]["hessian"],
                       muscle_variant=muscles_cfg["variant"],
                       conditional_switch_deg=muscles_cfg["conditional_switch_deg"],
                       velocity_bound=solver_cfg["bounds"]["velocity_rad_s"],
                       torque_bound=solver_cfg["bounds"]["torque_nm"], ipopt=dict(solver_cfg["ipopt"]),
                       force_rate_weight=solver_cfg.get("force_rate_weight", OCPSettings.force_rate_weight),
                       force_rate_order=solver_cfg.get("force_rate_order", OCPSettings.force_rate_order),
                       initial_forces=solver_cfg.get("initial_forces", OCPSettings.initial_forces))


def build(inputs: dict, variant: str, solver_cfg: dict, muscles_cfg: dict, lab_up_axis: str,
          gravity_m_s2: float) -> OCP:
    """The OCP of one variant on a task's identified motion (inputs: model, kinematics, torques, thorax)."""
    model = Model.from_json(inputs["model"])
    data = TaskData.from_files(inputs["kinematics"], inputs["torques"], inputs["thorax"], model.coordinate_names,
                               lab_up_axis, gravity_m_s2)
    return prepare_ocp(model, data, solver_settings(variant, solver_cfg, muscles_cfg))
