"""The device with its kinematics solved once along the identified motion: coordinate partitioning (the study's
Eq. 2.15-2.17) done outside the NLP, so that the device enters the optimal control problem as known, time-varying
coefficients of the user's equation.

Why: in the coupled formulation (exo.device.part) every collocation point carries the device's coordinates, their
rates and the loop's multipliers as variables, and IPOPT evaluates the Hessian of the loop's second time derivative
and of the device's inverse dynamics at every point of every iteration: that, not the linear algebra, is what a
solve with the device costs (`benchmarks/exo_point_functions.py`, `benchmarks/exo_validation.py`). Here Newton
closes the loop along the task's own frames (exo.device.loop), and the user's equation gains
    required  Bᵀ ID_e(q_E, q̇_E, q̈_E, g)        applied  Bᵀ S Q_A + Bᵀ Q_springs(q_E)
with B, ID_e and Q_springs evaluated on the identified motion: data channels of the task, linear in the motor
torques, so a solve costs about the arm's. ID_e is affine in the device's accelerations, q̈_E = B q̈_u + Ḃ q̇_u, so the
load keeps the solved accelerations exactly: Bᵀ ID_e = Bᵀ M_E B q̈_u + b, with the device's mass matrix M_E and the
rest b (velocity products, weight) prescribed; accelerations are where a tracked motion departs most from the
identified one.

What it assumes: the solved motion stays on the identified one, so that the device's configuration, and with it
Bᵀ ID_e and Bᵀ S, are those of the identified motion. The OCP tracks that motion (RMSE_traj of a millimetre or so), and
`prescription_error` measures the assumption on every solution: the loop closed again by Newton on the solved motion,
and the device's load on the user there against the prescribed one. The coupled part remains for what needs the
device's coordinates free: compliant braces (exo.device.compliant).

Free springs (the dynamic sizing's k, q0 and F_TGS as decision variables, Eq. 5.5) stay cheap: Q_springs is linear
in (k, k∘q0, F) at a prescribed q_E (a torsion spring's −k q_j + k q0_j on its joint, a gas spring's −F ∂ℓ/∂q_E), so
one more channel holds Bᵀ of its three columns and the NLP multiplies it by those products of its parameters.
"""
from __future__ import annotations

from collections.abc import Mapping

import casadi as ca
import numpy as np
from scipy.interpolate import CubicSpline

from exomuscle.exo.device.loop import Loop, LoopState
from exomuscle.exo.device.motors import MotorSpec
from exomuscle.exo.device.part import Motors, SpringBounds, spring_block, spring_labels, split_springs
from exomuscle.exo.device.symbolic import SymbolicDevice
from exomuscle.ocp.parts import APPLIED, REQUIRED, Dynamics, Part
from exomuscle.ocp.task_data import TaskData

REQUIRED_CHANNEL, SPRINGS_CHANNEL = "exo_required", "exo_springs"  # b = Bᵀ ID_e − Bᵀ M_E B q̈_u, Bᵀ Q_springs (n_u)
INERTIA_CHANNEL = "exo_inertia"  # Bᵀ M_E B (n_u × n_u, column-major): the device's inertia seen by the user
TRANSMISSION_CHANNEL = "exo_transmission"  # Bᵀ S (n_u × n_motors, column-major)
VELOCITY_CHANNEL = "exo_qd_E"  # q̇_E = B q̇_u (n_v): the motors' speeds
SPRING_BASIS_CHANNEL = "exo_spring_basis"  # Bᵀ ∂Q_springs/∂(k, k∘q0, F) (n_u × n_springs, column-major): free springs


class PrescribedDevice:
    """One device on one user with its kinematics prescribed by the task: the channels it adds to the task data, the
    OCP part that reads them, and the check of a solution. Build once per device and user."""

    def __init__(self, sdev: SymbolicDevice, springs=None, catalogue: Mapping[str, MotorSpec] | None = None,
                 spring_bounds: SpringBounds | None = None, motor_limits: bool = True):
        """`springs` (k, q0, F): their fixed values, or with `spring_bounds` the start of the free springs.
        `motor_limits` False: no torque-speed lines (part.Motors)."""
        self.sdev, self.loop = sdev, Loop(sdev)
        self.motors = Motors(sdev, catalogue, motor_limits)
        self.springs = springs if springs is not None else sdev.default_spring_values()
        self.spring_bounds = spring_bounds if spring_bounds is not None and spring_labels(sdev.device) else None
        if self.spring_bounds is not None:  # the springs' load comes from the basis channel, times the NLP's values
            k, q0, F = self.springs
            self._fixed_springs = (np.zeros_like(k), np.zeros_like(q0), np.zeros_like(F))
        else:
            self._fixed_springs = self.springs
        q, qd, qdd, g = (ca.SX.sym(n, k) for n, k in (("q", sdev.n_v), ("qd", sdev.n_v), ("qdd", sdev.n_v), ("g", 3)))
        self._mass = ca.Function("device_mass_matrix", [q], [ca.jacobian(sdev.inverse_dynamics(q, qd, qdd, g), qdd)])

    def user_inertia(self, state: LoopState) -> np.ndarray:
        """Bᵀ M_E B (N, n_u, n_u) along a loop state: what the device's inertia adds to the user's mass matrix."""
        return np.array([B.T @ np.asarray(self._mass(q_v)) @ B for B, q_v in zip(state.B, state.q_v)])

    # --- the task's channels --------------------------------------------------------------------------------
    def state(self, q, qd, qdd, q_v0=None) -> LoopState:
        """The loop closed along samples (N, n_u) given in time order (each frame warm-starts the next)."""
        return self.loop.kinematics(q, qd, qdd, q_v0)

    def channels(self, q, qd, qdd, gravity, q_v0=None) -> tuple[dict[str, np.ndarray], LoopState]:
        """The device's channels (N, size) along samples in time order, and the loop state they come from."""
        state = self.state(q, qd, qdd, q_v0)
        forces = self.loop.device_forces(state, gravity, springs=self._fixed_springs)
        inertia = self.user_inertia(state)
        values = {REQUIRED_CHANNEL: forces["required"] - np.einsum("kij,kj->ki", inertia, qdd),
                  INERTIA_CHANNEL: inertia.transpose(0, 2, 1).reshape(len(q), -1),
                  SPRINGS_CHANNEL: forces["applied"], TRANSMISSION_CHANNEL: self.transmission(state),
                  VELOCITY_CHANNEL: state.qd_v}
        if self.spring_bounds is not None:
            values[SPRING_BASIS_CHANNEL] = self.spring_basis(state)
        return values, state

    def spring_basis(self, state: LoopState) -> np.ndarray:
        """Bᵀ of Q_springs' columns in (k, k∘q0, F) (N, n_u × n_springs, column-major) along a loop state: each
        torsion spring's −e_j q_j and e_j, each gas spring's −∂ℓ/∂q_E, evaluated as Q_springs at unit values."""
        d = self.sdev.device
        n_t, n_g = len(d.torsion_springs), len(d.tension_springs)
        unit_sets = ([(e, np.zeros(n_t), np.zeros(n_g)) for e in np.eye(n_t)]
                     + [(e, e, np.zeros(n_g)) for e in np.eye(n_t)]
                     + [(np.zeros(n_t), np.zeros(n_t), e) for e in np.eye(n_g)])
        n = len(state.q_v)
        q_v = state.q_v.T
        columns = [np.asarray(self.sdev.spring_forces.map(n)(q_v, *(np.tile(u[:, None], (1, n)) for u in unit))).T
                   for unit in unit_sets]  # each (N, n_v)
        columns[n_t:2 * n_t] = [c - columns[i] for i, c in enumerate(columns[n_t:2 * n_t])]  # e_j alone
        basis = np.stack(columns, axis=2)  # (N, n_v, n_springs)
        return np.einsum("kvu,kvs->kus", state.B, basis).transpose(0, 2, 1).reshape(n, -1)

    def transmission(self, state: LoopState) -> np.ndarray:
        """Bᵀ S (N, n_u × n_motors, column-major) along a loop state."""
        return np.einsum("kvu,vm->kum", state.B, self.sdev.motor_selection).transpose(0, 2, 1).reshape(len(state.B), -1)

    def task_data(self, data: TaskData) -> "WithDevice":
        return WithDevice(data, self)

    # --- the OCP part ---------------------------------------------------------------------------------------
    def part(self, name: str = "exoskeleton", motor_weight: str = "p_A") -> Part:
        """The device on the user's coordinates, for a problem whose task data is `task_data(...)`: the motor torques
        Q_A (controls within ± each stall torque) through Bᵀ S, the device's inertia and weight Bᵀ ID_e and its springs'
        Bᵀ Q_springs as data, the torque-speed lines at the prescribed motor speeds and p_A ∫ |Q_A|²."""
        motors, n_u, device = self.motors, self.sdev.n_u, self.sdev.device
        n_m, free = len(motors.specs), self.spring_bounds is not None
        labels = spring_labels(device)

        def springs(pt):
            if not free:
                return pt.data(SPRINGS_CHANNEL)
            k, q0, F = split_springs(device, pt["springs"])
            return (ca.reshape(pt.data(SPRING_BASIS_CHANNEL), n_u, len(labels)) @ ca.vertcat(k, k * q0, F)
                    + pt.data(SPRINGS_CHANNEL))

        def applied(pt):
            if not n_m:
                return springs(pt)
            return ca.reshape(pt.data(TRANSMISSION_CHANNEL), n_u, n_m) @ pt["Q_A"] + springs(pt)

        def responses(sol) -> dict:
            values = sol.trajectory.parameters["springs"][:, 0] if free else np.r_[tuple(self.springs)]
            return {"springs": dict(zip(labels, np.asarray(values, float).tolist())), **motors.responses(sol)}

        def required(pt):
            return ca.reshape(pt.data(INERTIA_CHANNEL), n_u, n_u) @ pt["qdd"] + pt.data(REQUIRED_CHANNEL)

        dynamics = (Dynamics(f"{name}_inertia_gravity", REQUIRED, required),
                    Dynamics(f"{name}_motors_springs", APPLIED, applied))
        parameters = (spring_block(device, self.spring_bounds, self.springs),) if free else ()
        return Part(name, controls=motors.controls(), parameters=parameters, terms=motors.terms(motor_weight),
                    dynamics=dynamics, constraints=motors.constraints(lambda pt: pt.data(VELOCITY_CHANNEL)),
                    responses=(responses,))

    # --- what a solution gives ------------------------------------------------------------------------------
    def solved_state(self, sol) -> LoopState:
        """The loop closed again on the solved motion, at the collocation points (time order), started from the
        prescribed device's configuration at the first point."""
        traj = sol.trajectory
        start = sol.ocp.data.device_coordinates(sol.ocp.grid.t_points[:1])[0]
        return self.state(traj.points["q"].T, traj.points["qd"].T, traj.points["qdd"].T, start)

    def prescription_error(self, sol, state: LoopState | None = None) -> dict:
        """How far the solved motion left the prescription: the largest difference, over the collocation points, of the
        device's load on the user Bᵀ ID_e (N·m, and over its RMS, %) and of the motors' transmission Bᵀ S (per unit
        motor torque), between the loop closed on the solved motion and what the OCP used (the prescribed channels,
        the inertia times the solved accelerations)."""
        state = state or self.solved_state(sol)
        used_channels = sol.ocp.sample  # the task data at the collocation points, the channels included
        forces = self.loop.device_forces(state, np.asarray(used_channels["gravity"]), springs=self.springs)
        n = len(state.B)
        inertia = used_channels[INERTIA_CHANNEL].reshape(n, self.sdev.n_u, self.sdev.n_u).transpose(0, 2, 1)
        used = np.einsum("kij,kj->ki", inertia, sol.trajectory.points["qdd"].T) + used_channels[REQUIRED_CHANNEL]
        load = forces["required"] - used
        rms = float(np.sqrt(np.mean(forces["required"] ** 2)))
        return {"device_load_error_max_nm": float(np.abs(load).max()),
                "device_load_error_max_pct": float(100 * np.abs(load).max() / rms) if rms > 0 else 0.0,
                "transmission_error_max": float(np.abs(self.transmission(state)
                                                       - used_channels[TRANSMISSION_CHANNEL]).max())}


class WithDevice:
    """A task's data with a prescribed device's channels added to every sample (what the OCP's parts read).

    The loop is closed once along the task's own frames, where Newton follows the device frame to frame as the
    customisation's assembly check does, and the channels are interpolated like the motion itself (cubic splines in
    time). Closing it at the OCP's sparser samples instead would let Newton jump between the loop's branches across
    the wide gaps between a coarse grid's nodes."""

    def __init__(self, data: TaskData, device: PrescribedDevice):
        self.data, self.device = data, device
        values, state = device.channels(data.q, data.qd, data.qdd, data.gravity)
        self._splines = {k: CubicSpline(data.time, v, axis=0) for k, v in values.items()}
        self._coordinates = CubicSpline(data.time, state.q_v, axis=0)

    def __getattr__(self, name):
        return getattr(self.data, name)

    def at(self, t: np.ndarray) -> dict[str, np.ndarray]:
        return {**self.data.at(t), **{k: f(t) for k, f in self._splines.items()}}

    def device_coordinates(self, t: np.ndarray) -> np.ndarray:
        """q_E (N, n_v) of the prescribed device at times t."""
        return self._coordinates(t)
