"""Compliant braces: each brace a six-degree-of-freedom linear bushing (the stiffness of OpenSim's `BushingForce`) in
place of the rigid body cut, to show how much of the validation's result the rigid braces create.

With rigid braces the device's coordinates follow from the user's (loop.Loop). With bushings they are free, held on
the user by the braces' stiffness:
- brace deflection δ(q_u, q_E) (`brace_deflection`): the brace point's displacement from the segment's (m), as in the
  body cut's residual, and the relative rotation E as 2 tan(θ/2) times its axis (the doubled Gibbs vector,
  4 vee(skew E) / (1 + tr E)), both in the segment's frame. To first order it is the rotation vector θ·axis, the
  small-rotation coordinate of a BushingForce; unlike the body cut's sin θ·axis its restoring moment keeps rising
  beyond 45°, stiffening as soft tissue does (Schiebl et al. fit exponentials), so a large twist is not a false
  equilibrium;
- brace wrench on the user w = K δ (force in N, moment in N·m), K diagonal in the segment's frame (`Bushing`); its
  potential ½ δᵀ K δ gives the generalised forces −h_uᵀ w on the user and −h_vᵀ w on the device;
- quasi-static deflection: the device moves with the user at each instant as the rigid loop would from its deflected
  configuration (δ̇ = 0, δ̈ = 0: h_u q̇ + h_v q̇_E = 0, h_u q̈ + h_v q̈_E + γ = 0), and its equations of motion hold
  there: Tᵀ [ID_e(q_E, q̇_E, q̈_E, g) − S Q_A − Q_springs + h_vᵀ w] = 0, one square system per collocation point.
  As K grows, δ → 0 and the rigid braces' equations are recovered (a test checks it on an OCP).

Why quasi-static, not the device's own states: with bushings of the measured stiffness the device's modes on the arm
are at 10-15 Hz (ω h ≈ 4-6 on the default grid), and with states q_E, q̇_E the collocation does not resolve them:
the motor torques alternate between neighbouring points and the user's residual torques depend on the grid. A
prototype on E.FE with bushings 1000 times stiffer than measured (so nearly rigid) gave Q 6.6 times the rigid braces'
on 4 intervals and 1.8 times on 12, where the quasi-static form gives the rigid braces' solution (the prototype was
not kept, so those two figures cannot be rerun).

The device's internal loop (the four-bar's ball cut) stays rigid. It is a parallelogram, so its coordinates are a
linear function of the others: q_E = T z (`internal_coupling`, checked at random configurations), and the variables
are the independent z. Tᵀ removes the cut's reaction from the equations (h_int,v T = 0), so no multiplier is needed.
The direct flexion drive has no internal loop (T = I).

The stiffness is that of the upper-arm physical interface measured by Schiebl et al. 2025 (config/README.md,
exo.bushing); the forearm brace gets the same figures, as no measurement of a forearm interface is at hand. It enters
the NLP as a parameter (the part's constant STIFFNESS), so a solve can step it down from a stiff, nearly rigid
bushing to the measured one on one build (`CompliantBraces.solve`, exo.bushing.continuation).
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import casadi as ca
import numpy as np

from exomuscle.exo.device.definition import Cut
from exomuscle.exo.device.loop import Loop
from exomuscle.exo.device.motors import MotorSpec
from exomuscle.exo.device.part import Motors, _Guess
from exomuscle.exo.device.symbolic import SymbolicDevice, vee_skew
from exomuscle.ocp.parts import APPLIED, AlgebraicBlock, Constant, Dynamics, Part, PathConstraint
from exomuscle.ocp.strategies import continuation, start_from

RIGID, BUSHING = "rigid", "bushing"
# the part's constant: K (6 per brace), an NLP parameter, so the continuation's steps rebuild nothing
STIFFNESS = "bushing_stiffness"
COUPLING_TOLERANCE = 1e-9  # |h_int(T z)|∞ at the random check configurations (m)


@dataclass(frozen=True)
class Bushing:
    """A linear bushing's diagonal stiffness in the segment's frame (x, y, z): translational (N/m) and rotational
    (N·m/rad). No damping: with a quasi-static deflection (δ̇ = 0) it would have no effect. `continuation`: the
    factors on that stiffness a solve steps down through from the rigid braces' solution before the stiffness itself
    (e.g. (100, 10)), each solve starting from the last (CompliantBraces.warm_start says why)."""

    translational_stiffness: tuple[float, float, float]
    rotational_stiffness: tuple[float, float, float]
    continuation: tuple[float, ...] = ()

    KEYS = {"translational_stiffness_n_per_m": "translational_stiffness",
            "rotational_stiffness_nm_per_rad": "rotational_stiffness"}
    OPTIONAL = ("continuation",)

    @classmethod
    def from_config(cls, cfg: Mapping) -> "Bushing":
        """From `exo.bushing` (three numbers per key); a clear error naming the key otherwise."""
        unknown = set(cfg) - set(cls.KEYS) - set(cls.OPTIONAL)
        if unknown:
            raise KeyError(f"exo.bushing: unknown keys {sorted(unknown)}; known: {sorted([*cls.KEYS, *cls.OPTIONAL])}")
        values = {}
        for key, field_name in cls.KEYS.items():
            if key not in cfg:
                continue
            triple = tuple(float(v) for v in cfg[key])
            if len(triple) != 3 or any(not np.isfinite(v) or v < 0 for v in triple):
                raise ValueError(f"exo.bushing.{key}: {list(cfg[key])} is not three finite values >= 0 (x, y, z)")
            values[field_name] = triple
        missing = [k for k in cls.KEYS if k not in cfg]
        if missing:
            raise KeyError(f"exo.bushing: {', '.join(missing)} missing")
        factors = tuple(float(v) for v in cfg.get("continuation", ()))
        if any(not np.isfinite(f) or f <= 1.0 for f in factors) or list(factors) != sorted(factors, reverse=True):
            raise ValueError(f"exo.bushing.continuation: {list(cfg['continuation'])} must be factors > 1 in "
                             f"decreasing order (the stiffness steps down to exo.bushing's own)")
        bushing = cls(**values, continuation=factors)
        if min(bushing.stiffness) <= 0:
            raise ValueError("exo.bushing: every stiffness must be > 0 (a zero one leaves the device free to drift)")
        return bushing

    @property
    def stiffness(self) -> np.ndarray:
        return np.r_[self.translational_stiffness, self.rotational_stiffness]

    def scaled(self, factor: float) -> "Bushing":
        """The same bushing `factor` times stiffer (no continuation of its own)."""
        return Bushing(tuple(factor * np.asarray(self.translational_stiffness)),
                       tuple(factor * np.asarray(self.rotational_stiffness)))


def internal_coupling(sdev: SymbolicDevice, samples: int = 20, seed: int = 0) -> tuple[np.ndarray, list[int]]:
    """(T (n_v, n_z), the independent coordinates' indices): q_E = T z closes the device's internal cuts for every z.
    The dependent coordinates are the last ones each internal cut's equations involve; T comes from the cuts'
    Jacobian at the reference assembly and is checked at `samples` random configurations within the joint ranges
    (a ValueError if the internal loops are not linear, i.e. not parallelograms)."""
    device = sdev.device
    internal = [c for c in device.cuts if not c.other_is_user]
    n_v = sdev.n_v
    if not internal:
        return np.eye(n_v), list(range(n_v))
    h = ca.vertcat(*[sdev.cut_residual(c) for c in internal])
    residual = ca.Function("internal_cuts", [sdev.q_v], [h, ca.jacobian(h, sdev.q_v)])
    _, H = (np.asarray(x) for x in residual(np.zeros(n_v)))
    involved = [j for j in range(n_v) if np.any(np.abs(H[:, j]) > 1e-12)]
    dependent = involved[-H.shape[0]:]
    independent = [j for j in range(n_v) if j not in dependent]
    T = np.zeros((n_v, len(independent)))
    T[independent, np.arange(len(independent))] = 1.0
    T[dependent] = -np.linalg.solve(H[:, dependent], H[:, independent])
    rng = np.random.default_rng(seed)
    lower, upper = np.maximum(device.lower, -1.0), np.minimum(device.upper, 1.0)
    for _ in range(samples):
        z = rng.uniform(lower[independent], upper[independent])
        error = np.abs(np.asarray(residual(T @ z)[0])).max()
        if error > COUPLING_TOLERANCE:
            raise ValueError(f"device {device.name}: its internal loop is not linear in its coordinates (residual "
                             f"{error:.2g} m at a random configuration), so compliant braces cannot reduce it; they "
                             "support the parallelogram four-bar and the direct flexion drive")
    return T, independent


def brace_deflection(sdev: SymbolicDevice, cut: Cut) -> ca.SX:
    """δ of one brace (6): the body cut's position residual, then 2 tan(θ/2)·axis of the relative rotation."""
    position = sdev.cut_residual(cut)[:3]
    R_l, _ = sdev.link_pose(cut.link)
    R_o, _ = sdev.user.body_pose(cut.other)
    F = ca.DM(np.asarray(cut.frame))
    E = F.T @ R_o.T @ R_l @ ca.DM(np.asarray(cut.rotation)) @ F
    return ca.vertcat(position, 4 * vee_skew(E) / (1 + ca.trace(E)))


def rotation_deg(delta_rotation: np.ndarray) -> np.ndarray:
    """θ (degrees) of deflections' rotation parts 2 tan(θ/2)·axis, (N, 3) -> (N,)."""
    return np.degrees(2 * np.arctan(np.linalg.norm(np.atleast_2d(delta_rotation), axis=1) / 2))


class CompliantBraces:
    """The device on its user through bushings: the symbolic pieces, the OCP part, and the brace wrenches of a
    solution. Build once per device and user."""

    def __init__(self, sdev: SymbolicDevice, bushing: Bushing):
        self.sdev, self.bushing = sdev, bushing
        device = sdev.device
        self.braces = [c for c in device.cuts if c.other_is_user]
        if not self.braces or any(c.n_equations != 6 for c in self.braces):
            raise ValueError(f"device {device.name}: compliant braces need six-equation body cuts to the user")
        self.T, self.independent = internal_coupling(sdev)
        self.names = tuple(device.coordinate_names[i] for i in self.independent)
        self.dependent = [j for j in range(sdev.n_v) if j not in self.independent]
        h_b = ca.vertcat(*[brace_deflection(sdev, c) for c in self.braces])
        self.deflection = ca.Function("brace_deflection", [sdev.q_u, sdev.q_v],
                                      [h_b, ca.jacobian(h_b, sdev.q_u), ca.jacobian(h_b, sdev.q_v)],
                                      ["q_u", "q_v"], ["delta", "h_u", "h_v"])
        qd_u, qd_v = ca.SX.sym("qd_u", sdev.n_u), ca.SX.sym("qd_v", sdev.n_v)
        q, qd = ca.vertcat(sdev.q_u, sdev.q_v), ca.vertcat(qd_u, qd_v)
        self.bias = ca.Function("brace_bias", [sdev.q_u, sdev.q_v, qd_u, qd_v],
                                [ca.jtimes(ca.jtimes(h_b, q, qd), q, qd)])  # γ_b: δ̈ = h_u q̈ + h_v q̈_E + γ_b
        # what the OCP part differentiates: δ's rates as forward directional derivatives and the wrench's generalised
        # forces hᵀ w as one reverse sweep (the explicit Jacobians above are the numeric side's; see
        # SymbolicDevice.loop_rates for why)
        qdd_u, qdd_v = ca.SX.sym("qdd_u", sdev.n_u), ca.SX.sym("qdd_v", sdev.n_v)
        delta_dot = ca.jtimes(h_b, q, qd)
        delta_ddot = ca.jtimes(delta_dot, ca.vertcat(q, qd), ca.vertcat(qd, ca.vertcat(qdd_u, qdd_v)))
        self.rates = ca.Function("brace_deflection_rates", [sdev.q_u, sdev.q_v, qd_u, qd_v, qdd_u, qdd_v],
                                 [delta_dot, delta_ddot])
        w = ca.SX.sym("w", h_b.shape[0])
        both = ca.jtimes(h_b, q, w, True)
        self.transposed = ca.Function("brace_wrench_forces", [sdev.q_u, sdev.q_v, w],
                                      [both[:sdev.n_u], both[sdev.n_u:]])  # (h_uᵀ w, h_vᵀ w)
        self.delta = ca.Function("brace_deflection_only", [sdev.q_u, sdev.q_v], [h_b])
        self.K = np.tile(bushing.stiffness, len(self.braces))  # the default of the part's constant STIFFNESS

    def full(self, z):
        """q_E (n_v) from the independent coordinates z (n_z): symbolic or numeric, one configuration."""
        return ca.DM(self.T) @ z if isinstance(z, (ca.SX, ca.MX)) else self.T @ np.asarray(z, float)

    def wrench(self, q, z, K=None):
        """(w, h_u, h_v) at one configuration: the braces' wrench on the user (K δ, stacked 6 per brace), with the
        bushing's stiffness unless K is given (the part's constant, symbolic)."""
        delta, h_u, h_v = self.deflection(q, self.full(z))
        return (ca.DM(self.K) if K is None else K) * delta, h_u, h_v

    def stiffness(self, factor: float = 1.0) -> dict[str, np.ndarray]:
        """OCP.solve's `constants` for the bushing `factor` times stiffer than its own."""
        return {STIFFNESS: factor * self.K}

    def part(self, name: str = "exoskeleton", springs=None, catalogue: Mapping[str, MotorSpec] | None = None,
             motor_weight: str = "p_A", velocity_bound: float = 20.0, motor_limits: bool = True) -> Part:
        """The device as an OCP part on the user's coordinates: algebraic z, ż, z̈ (the independent device
        coordinates, their velocities and accelerations), the motors (part.Motors; `motor_limits` False: no
        torque-speed lines), the quasi-static deflection's velocity and acceleration constraints, the device's
        equations of motion and the bushings' generalised forces on the user; initial guess the rigid braces' Newton
        solution along the task."""
        sdev, device, T = self.sdev, self.sdev.device, ca.DM(self.T)
        ind = self.independent
        motors = Motors(sdev, catalogue, motor_limits)
        k, q0, F = springs if springs is not None else sdev.default_spring_values()
        guess = _Guess(Loop(sdev), (k, q0, F))

        def block(label, lower, upper, scale=1.0, columns=None):
            return AlgebraicBlock(label, self.names, lower, upper, lambda sample: guess(sample, label)[:, ind],
                                  scale=scale, columns=columns)

        blocks = (block("q_E", device.lower[ind], device.upper[ind], columns=tuple(f"exo_{n}" for n in self.names)),
                  block("qd_E", -velocity_bound, velocity_bound, columns=tuple(f"exo_{n}_vel" for n in self.names)),
                  block("qdd_E", -np.inf, np.inf, scale=10.0))

        def full(pt, label):
            return T @ pt[label]

        def wrench(pt):
            """K δ: the braces' wrench on the user."""
            return pt.constant(STIFFNESS) * self.delta(pt["q"], full(pt, "q_E"))

        def rates(pt):
            return self.rates(pt["q"], full(pt, "q_E"), pt["qd"], full(pt, "qd_E"), pt["qdd"], full(pt, "qdd_E"))

        def equations_of_motion(pt):
            q_e = full(pt, "q_E")
            _, on_device = self.transposed(pt["q"], q_e, wrench(pt))
            return T.T @ (sdev.inverse_dynamics(q_e, full(pt, "qd_E"), full(pt, "qdd_E"), pt.data("gravity"))
                          - motors.forces(pt) - sdev.spring_forces(q_e, k, q0, F) + on_device)

        zeros = np.zeros(len(ind))
        constraints = (PathConstraint("brace_deflection_velocity", lambda pt: rates(pt)[0], zeros, zeros),
                       PathConstraint("brace_deflection_acceleration", lambda pt: rates(pt)[1], zeros, zeros),
                       PathConstraint("device_equations_of_motion", equations_of_motion, zeros, zeros))
        if self.dependent:
            dep = self.dependent
            constraints += (PathConstraint("coupled_joint_ranges", lambda pt: full(pt, "q_E")[dep],
                                           device.lower[dep], device.upper[dep]),)
        constraints += motors.constraints(lambda pt: full(pt, "qd_E"))
        dynamics = (Dynamics(f"{name}_bushings", APPLIED,
                             lambda pt: -self.transposed(pt["q"], full(pt, "q_E"), wrench(pt))[0]),)
        return Part(name, algebraic=blocks, controls=motors.controls(), terms=motors.terms(motor_weight),
                    dynamics=dynamics, constraints=constraints,
                    responses=(motors.responses, self.deflection_responses),
                    constants=(Constant(STIFFNESS, self.K),))

    def warm_start(self, ocp, rigid) -> dict:
        """A start for `ocp` (this part's problem) from a solution with rigid braces of the same problem: every block
        they share, the device's coordinates, velocities and accelerations restricted to the independent ones.

        Why: with soft braces the force sharing is flat and has local optima. On E.FE (AMM, Crowninshield, study
        weights) the declared initial guess ended at C = 69 % after 148 iterations. Started from the rigid braces'
        solution, or by continuation from stiffer bushings, it ended at 48 % after 80, with a 0.2 % lower objective
        (tests/exo/test_exo_compliant.py)."""
        return start_from(ocp, rigid, {name: self.independent for name in ("q_E", "qd_E", "qdd_E")})

    def solve(self, ocp, weights: Mapping[str, float], rigid=None, primal_dual: bool = True):
        """`ocp` (this part's problem) solved at the bushing's stiffness, stepping down through its continuation
        factors first (ocp.strategies.continuation): the stiffest from `rigid` (a rigid braces' solution of the same
        problem; None or failed: the declared guess). Returns the last solution and one record per step
        (stiffness_factor, status, iterations, wall_s, success)."""
        start = self.warm_start(ocp, rigid) if rigid is not None and rigid.success else None
        factors = (*self.bushing.continuation, 1.0)
        sol, records = continuation(ocp, weights, [self.stiffness(f) for f in factors], start, primal_dual)
        return sol, [{"stiffness_factor": f, **r} for f, r in zip(factors, records)]

    # --- what a solution gives ----------------------------------------------------------------------------------
    def device_coordinates(self, sol) -> np.ndarray:
        """q_E (P, n_v) at the collocation points."""
        return (self.T @ sol.trajectory.points["q_E"]).T

    def wrenches(self, sol) -> tuple[np.ndarray, np.ndarray]:
        """(wrench on the user (P, 6 per brace), deflection δ (P, 6 per brace)) at the collocation points."""
        traj = sol.trajectory
        q, z = traj.points["q"].T, traj.points["q_E"].T
        delta = np.array([np.asarray(self.deflection(q[i], self.T @ z[i])[0]).ravel() for i in range(len(q))])
        return delta * np.asarray(sol.constants.get(STIFFNESS, self.K)), delta

    def by_brace(self, stacked: np.ndarray) -> dict[str, np.ndarray]:
        """Split (P, 6 per brace) into brace name -> (P, 6)."""
        return {c.name: stacked[:, 6 * i:6 * i + 6] for i, c in enumerate(self.braces)}

    def deflection_responses(self, sol) -> dict:
        """Per brace, the RMS over the task of its deflection's translation (mm) and rotation (degrees)."""
        _, delta = self.wrenches(sol)
        out = {"brace_deflection_rms_mm": {}, "brace_rotation_rms_deg": {}}
        for brace, d in self.by_brace(delta).items():
            out["brace_deflection_rms_mm"][brace] = float(1e3 * np.sqrt(np.mean(np.sum(d[:, :3] ** 2, axis=1))))
            out["brace_rotation_rms_deg"][brace] = float(np.sqrt(np.mean(rotation_deg(d[:, 3:]) ** 2)))
        return out
