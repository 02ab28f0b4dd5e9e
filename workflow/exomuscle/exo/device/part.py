"""The device as one part of the optimal control problem (ocp.parts): what the engine needs, nothing more.

The engine evaluates its point functions in SX, where a CasADi rootfinder cannot be called, so the loop enters as
variables with equality constraints at each collocation point (the sparse option of DESIGN.md; no nested Newton):
- algebraic blocks q_E, qd_E, qdd_E (the device's coordinates, velocities, accelerations) and two multiplier
  blocks λ_I, λ_A (n_h each), initial guesses from Newton along the task data (exo.device.loop);
- constraints h(q, q_E) = 0, h_u q̇ + h_v q̇_E = 0, h_u q̈ + h_v q̈_E + γ = 0 (so q̇_E = B q̇, q̈_E = B q̈ + Ḃ q̇),
  h_vᵀ λ_I = ID_e(q_E, q̇_E, q̈_E, g) and h_vᵀ λ_A = S Q_A + Q_springs(q_E);
- dynamics: required −h_uᵀ λ_I (= Bᵀ ID_e: the device's inertia and weight carried by the user), applied
  −h_uᵀ λ_A (= Bᵀ (S Q_A + Q_springs): the motors and springs through the constraint Jacobians);
- a control block Q_A within ± each motor's stall torque, and its torque-speed line |τ| + τ_s |ω| / ω_0 ≤ τ_s as
  four linear path constraints per motor;
- a small term p_A ∫ |Q_A|² that makes the over-actuated motor torques unique (the study's Eq. 5.6 has none; set
  p_A small); the brace wrenches λ_I − λ_A are in the solution;
- the springs (k, q0 of each torsion spring, F_TGS of each gas spring): fixed values, or, with `spring_bounds`
  (the dynamic sizing, Eq. 5.5), one parameter block `springs` of time-invariant decision variables: a spring's
  stiffness is one number for the whole motion, so the study's "controls" k, q0, F_TGS are parameters here.
A device without motors (the sizing's Control trial) has no Q_A block, torque-speed constraint or p_A term.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import casadi as ca
import numpy as np

from exomuscle.exo.device.loop import Loop
from exomuscle.exo.device.motors import MotorSpec, load_catalogue
from exomuscle.exo.device.symbolic import SymbolicDevice
from exomuscle.ocp.parts import (
    APPLIED,
    REQUIRED,
    AlgebraicBlock,
    ControlBlock,
    Dynamics,
    ParameterBlock,
    Part,
    PathConstraint,
    Term,
)


def motor_specs(sdev: SymbolicDevice, catalogue: Mapping[str, MotorSpec] | None = None) -> list[MotorSpec]:
    catalogue = catalogue or load_catalogue()
    specs = []
    for m in sdev.device.motors:
        if m.catalogue_model is None:
            raise ValueError(f"motor {m.name} has no catalogue model: the OCP needs its limits")
        specs.append(catalogue[m.catalogue_model])
    return specs


class _Guess:
    """Newton along the sampled task, computed once per sample and shared by the blocks' initial guesses."""

    def __init__(self, loop: Loop, springs):
        self.loop, self.springs, self._key, self._value = loop, springs, None, None

    def __call__(self, sample, what: str) -> np.ndarray:
        key = np.asarray(sample["time"]).tobytes()
        if key != self._key:
            order = np.argsort(sample["time"], kind="stable")
            state = self.loop.kinematics(sample["q"][order], sample["qd"][order], sample["qdd"][order])
            forces = self.loop.device_forces(state, sample["gravity"][order], springs=self.springs)
            inverse = np.argsort(order, kind="stable")
            h_v_T_inv = [np.linalg.inv(self.loop.partition(qu, qv)[2]).T for qu, qv in zip(state.q_u, state.q_v)]
            values = {"q_E": state.q_v, "qd_E": state.qd_v, "qdd_E": state.qdd_v,
                      "lambda_I": np.array([M @ f for M, f in zip(h_v_T_inv, forces["ID_e"])]),
                      "lambda_A": np.array([M @ (a + s) for M, a, s in zip(h_v_T_inv, forces["Q_A"],
                                                                             forces["Q_springs"])])}
            self._key, self._value = key, {k: v[inverse] for k, v in values.items()}
        return self._value[what]


@dataclass(frozen=True)
class SpringBounds:
    """Bounds of the springs as sizing parameters: stiffness (N·m/rad), rest angle (rad), gas-spring force (N)."""

    stiffness: tuple[float, float] = (0.0, 10.0)
    rest_angle: tuple[float, float] = (-np.pi, np.pi)
    force: tuple[float, float] = (0.0, 300.0)

    @classmethod
    def from_config(cls, cfg: Mapping) -> "SpringBounds":
        known = {"stiffness_nm_per_rad": "stiffness", "rest_angle_rad": "rest_angle", "gas_force_n": "force"}
        unknown = set(cfg) - set(known)
        if unknown:
            raise KeyError(f"exo.sizing.spring_bounds: unknown keys {sorted(unknown)}; known: {sorted(known)}")
        values = {}
        for key, field_name in known.items():
            if key in cfg:
                lo, hi = (float(v) for v in cfg[key])
                if not lo <= hi:
                    raise ValueError(f"exo.sizing.spring_bounds.{key}: lower {lo} above upper {hi}")
                values[field_name] = (lo, hi)
        return cls(**values)


def spring_labels(device) -> tuple[str, ...]:
    """The springs block's components: each torsion spring's stiffness, then their rest angles, then each gas
    spring's force (the order of SymbolicDevice.spring_forces' k, q0, F)."""
    return (tuple(f"{s.name}_stiffness" for s in device.torsion_springs)
            + tuple(f"{s.name}_rest_angle" for s in device.torsion_springs)
            + tuple(f"{s.name}_force" for s in device.tension_springs))


def split_springs(device, values) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(k, q0, F) from a springs vector in spring_labels' order."""
    n_t = len(device.torsion_springs)
    return values[:n_t], values[n_t:2 * n_t], values[2 * n_t:]


def spring_block(device, bounds: SpringBounds, start) -> ParameterBlock:
    """The springs as time-invariant decision variables (the dynamic sizing's k, q0 and F_TGS, Eq. 5.5), in
    spring_labels' order, started from `start` (k, q0, F) within `bounds`."""
    n_t, n_g = len(device.torsion_springs), len(device.tension_springs)
    lower = np.r_[np.full(n_t, bounds.stiffness[0]), np.full(n_t, bounds.rest_angle[0]), np.full(n_g, bounds.force[0])]
    upper = np.r_[np.full(n_t, bounds.stiffness[1]), np.full(n_t, bounds.rest_angle[1]), np.full(n_g, bounds.force[1])]
    guess = np.clip(np.r_[tuple(start)], lower, upper)
    return ParameterBlock("springs", spring_labels(device), lower, upper, lambda sample: guess[None, :],
                          scale=np.r_[np.ones(2 * n_t), np.full(n_g, 100.0)])


class Motors:
    """The device's motors as OCP pieces, shared by the rigid (device_part) and the compliant (CompliantBraces) parts:
    the control block Q_A within ± each stall torque, its torque-speed line |τ| + τ_s |ω| / ω_0 ≤ τ_s as four linear
    path constraints per motor, the p_A term, S Q_A on the device's coordinates and the responses (RMS torque
    against nominal). A device without motors gives no block, constraint or term. `limits` False leaves out the
    torque-speed lines: for torques another solve designed (OCP.fix_control), which a motor on another device or
    motion may not be able to give; `torque_speed_usage` then says by how much."""

    def __init__(self, sdev: SymbolicDevice, catalogue: Mapping[str, MotorSpec] | None = None, limits: bool = True):
        self.device, self.n_v, self.limits = sdev.device, sdev.n_v, limits
        self.specs = motor_specs(sdev, catalogue)
        self.stall = np.array([s.stall_torque for s in self.specs])
        self.slope = self.stall / np.array([s.no_load_speed for s in self.specs]) if self.specs else self.stall
        self.S = ca.DM(sdev.motor_selection)
        self.rows = [self.device.joint_index(m.joint) for m in self.device.motors]

    def controls(self) -> tuple[ControlBlock, ...]:
        if not self.specs:
            return ()
        motors = self.device.motors
        return (ControlBlock("Q_A", tuple(m.name for m in motors), -self.stall, self.stall,
                             lambda sample: np.zeros((len(sample["time"]), len(motors))),
                             columns=tuple(f"{m.name}_motor_torque" for m in motors),
                             sto_columns=tuple(f"{m.name}_motor_moment" for m in motors)),)

    def forces(self, pt) -> ca.SX:
        """S Q_A: the motor torques on the device's coordinates."""
        return self.S @ pt["Q_A"] if self.specs else ca.DM.zeros(self.n_v)

    def constraints(self, joint_velocities) -> tuple[PathConstraint, ...]:
        """The torque-speed lines; `joint_velocities(pt)` gives every device coordinate's velocity (n_v)."""
        if not self.specs or not self.limits:
            return ()
        stall, slope = self.stall, self.slope

        def torque_speed(pt):
            qd = joint_velocities(pt)
            tau, omega = pt["Q_A"], ca.vertcat(*[qd[i] for i in self.rows])
            return ca.vertcat(tau + slope * omega, tau - slope * omega, -tau + slope * omega, -tau - slope * omega) \
                - ca.vertcat(stall, stall, stall, stall)

        n = 4 * len(self.specs)
        return (PathConstraint("motor_torque_speed", torque_speed, np.full(n, -np.inf), np.zeros(n)),)

    def torque_speed_usage(self, torques: np.ndarray, joint_velocities: np.ndarray) -> np.ndarray:
        """(|τ| + τ_s |ω| / ω_0) / τ_s per motor and sample, torques (n_motors, N) and the device's joint velocities
        (n_v, N): above 1 where the torque-speed line cannot give the torque."""
        omega = np.asarray(joint_velocities, float)[self.rows]
        return (np.abs(torques) + self.slope[:, None] * np.abs(omega)) / self.stall[:, None]

    def terms(self, motor_weight: str) -> tuple[Term, ...]:
        return (Term("A", motor_weight, lambda pt: ca.sumsqr(pt["Q_A"])),) if self.specs else ()

    def responses(self, sol) -> dict:
        if not self.specs:
            return {"motor_rms_torque_nm": {}, "motor_rms_over_nominal": {}}
        tau = sol.trajectory.controls_at_points("Q_A")
        rms = np.sqrt(np.mean(tau**2, axis=1))
        motors = self.device.motors
        return {"motor_rms_torque_nm": {m.name: float(r) for m, r in zip(motors, rms)},
                "motor_rms_over_nominal": {m.name: float(r / s.nominal_torque)
                                           for m, r, s in zip(motors, rms, self.specs)}}


def device_part(sdev: SymbolicDevice, name: str = "exoskeleton", springs=None,
                catalogue: Mapping[str, MotorSpec] | None = None, motor_weight: str = "p_A",
                velocity_bound: float = 20.0, spring_bounds: SpringBounds | None = None,
                motor_limits: bool = True) -> Part:
    """The device on the user's coordinates (the problem's coordinates must be the user model's, in order).
    `springs` (k, q0, F): their fixed values, or with `spring_bounds` the initial guess of the springs block.
    `motor_limits` False: no torque-speed lines (Motors)."""
    device = sdev.device
    nv, nh = sdev.n_v, sdev.n_h
    motors = Motors(sdev, catalogue, motor_limits)
    k, q0, F = springs if springs is not None else sdev.default_spring_values()
    guess = _Guess(Loop(sdev), (k, q0, F))
    names, eq = tuple(device.coordinate_names), tuple(device.equation_names)
    labels = spring_labels(device)
    free_springs = spring_bounds is not None and len(labels) > 0
    parameters = (spring_block(device, spring_bounds, (k, q0, F)),) if free_springs else ()

    def spring_values(pt):
        return split_springs(device, pt["springs"]) if free_springs else (k, q0, F)

    def block(label, labels, lower, upper, scale=1.0, columns=None):
        return AlgebraicBlock(label, labels, lower, upper, lambda sample: guess(sample, label), scale=scale,
                              columns=columns)

    blocks = (block("q_E", names, device.lower, device.upper, columns=tuple(f"exo_{n}" for n in names)),
              block("qd_E", names, -velocity_bound, velocity_bound, columns=tuple(f"exo_{n}_vel" for n in names)),
              block("qdd_E", names, -np.inf, np.inf, scale=10.0),
              block("lambda_I", eq, -np.inf, np.inf, scale=10.0),
              block("lambda_A", eq, -np.inf, np.inf, scale=10.0))

    def rates(pt):
        return sdev.loop_rates(pt["q"], pt["q_E"], pt["qd"], pt["qd_E"], pt["qdd"], pt["qdd_E"])

    def transposed(pt, multiplier):
        return sdev.loop_transposed(pt["q"], pt["q_E"], pt[multiplier])

    def inertial(pt):
        return transposed(pt, "lambda_I")[1] - sdev.inverse_dynamics(pt["q_E"], pt["qd_E"], pt["qdd_E"],
                                                                      pt.data("gravity"))

    def actuation(pt):
        return transposed(pt, "lambda_A")[1] - (motors.forces(pt) + sdev.spring_forces(pt["q_E"], *spring_values(pt)))

    zeros_h, zeros_v = np.zeros(nh), np.zeros(nv)
    constraints = (PathConstraint("loop_position", lambda pt: sdev.loop(pt["q"], pt["q_E"]), zeros_h, zeros_h),
                   PathConstraint("loop_velocity", lambda pt: rates(pt)[0], zeros_h, zeros_h),
                   PathConstraint("loop_acceleration", lambda pt: rates(pt)[1], zeros_h, zeros_h),
                   PathConstraint("brace_inertial", inertial, zeros_v, zeros_v),
                   PathConstraint("brace_actuation", actuation, zeros_v, zeros_v))
    constraints += motors.constraints(lambda pt: pt["qd_E"])
    dynamics = (Dynamics(f"{name}_inertia_gravity", REQUIRED, lambda pt: -transposed(pt, "lambda_I")[0]),
                Dynamics(f"{name}_motors_springs", APPLIED, lambda pt: -transposed(pt, "lambda_A")[0]))

    def motor_responses(sol) -> dict:
        values = sol.trajectory.parameters["springs"][:, 0] if free_springs else np.r_[k, q0, F]
        return {"springs": dict(zip(labels, values.tolist())), **motors.responses(sol)}

    return Part(name, algebraic=blocks, controls=motors.controls(), parameters=parameters,
                terms=motors.terms(motor_weight), dynamics=dynamics, constraints=constraints,
                responses=(motor_responses,))
