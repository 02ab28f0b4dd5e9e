"""The human–exoskeleton loop with the user's coordinates independent (coordinate partitioning, Eq. 2.15–2.17).

h(q_u, q_v) = 0 gives the device's coordinates q_v from the user's q_u (Newton's method: a CasADi `rootfinder`,
warm-started frame to frame along a task); then
    q̇_v = B q̇_u,  B = −h_v⁻¹ h_u;      q̈_v = B q̈_u + Ḃ q̇_u,  Ḃ q̇_u = −h_v⁻¹ γ(q, q̇)
with γ the velocity-product term of ḧ. Virtual power on the admissible motions R = [I; B] of the closed system,
Rᵀ(Φ − Q) = 0, gives the user's equation
    ID_h + Bᵀ [ID_e − Q_A − Q_springs] = Q_H + Dᵀ F,
so the device adds Bᵀ ID_e to what the motion requires (its links' inertia and weight, carried by the user) and
applies Bᵀ (Q_A + Q_springs). The device's own equations ID_e − Q_A − Q_springs = h_vᵀ λ give the multipliers
λ = h_v⁻ᵀ [ID_e − Q_A − Q_springs]: for each brace, the wrench the user applies on the device (segment frame,
at the cut point); the brace applies −λ to the user. Sign check (the tests): an aligned one-joint elbow device
has h = q_v − q_u, B = 1 and gives Q_u = ID_h + ID_e − Q_A.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from exomuscle.exo.device.symbolic import SymbolicDevice

NEWTON_TOLERANCE = 1e-13  # on |h|∞ (m, and sine of an angle): far below the 1e-9 the tests ask for
CONTINUATION_STEPS = 20


class LoopDidNotClose(RuntimeError):
    """Newton's method found no q_v closing the loop (out of reach, or a singular h_v)."""


@dataclass
class LoopState:
    """The device's kinematics along a task: one row per frame."""

    q_u: np.ndarray       # (N, n_u) the user's coordinates it was solved for
    q_v: np.ndarray       # (N, n_v)
    qd_v: np.ndarray      # (N, n_v)
    qdd_v: np.ndarray     # (N, n_v)
    B: np.ndarray         # (N, n_v, n_u)
    residual: np.ndarray  # (N,) |h|∞ after Newton
    condition: np.ndarray  # (N,) 2-norm condition number of h_v


class Loop:
    """Numerical coordinate partitioning of one device on one user (functions built once)."""

    def __init__(self, sdev: SymbolicDevice, tolerance: float = NEWTON_TOLERANCE, max_iter: int = 50):
        self.sdev = sdev
        self.tolerance = tolerance
        self._newton = ca.rootfinder("loop_newton", "newton",
                                     {"x": sdev.q_v, "p": sdev.q_u, "g": sdev.h_expr},
                                     {"abstol": tolerance, "abstolStep": 1e-15, "max_iter": max_iter,
                                      "error_on_fail": False})
        self._jac = sdev.loop_jacobians
        self._bias = sdev.loop_bias
        self._id = sdev.inverse_dynamics
        self._springs = sdev.spring_forces

    # --- positions ------------------------------------------------------------------------------------------
    def solve(self, q_u: np.ndarray, q_v_guess: np.ndarray) -> np.ndarray:
        """q_v with h(q_u, q_v) = 0, by Newton from `q_v_guess`; raises LoopDidNotClose if it fails."""
        q_v = np.asarray(self._newton(np.asarray(q_v_guess, float), np.asarray(q_u, float))).ravel()
        residual = np.abs(np.asarray(self.sdev.loop(q_u, q_v))).max(initial=0.0)
        if not np.all(np.isfinite(q_v)) or residual > 1e3 * self.tolerance:
            raise LoopDidNotClose(f"loop residual {residual:.3g} after Newton from the given guess")
        return q_v

    def solve_path(self, q_u: np.ndarray, q_v0: np.ndarray | None = None) -> np.ndarray:
        """q_v (N, n_v) along a path q_u (N, n_u), each frame warm-started from the previous one. The first frame
        starts from q_v0 if given; otherwise from the reference assembly (q_v = 0 on the device's reference user
        pose), followed to the first frame by continuation in `CONTINUATION_STEPS` straight-line steps of q_u, so
        that Newton stays on the assembly branch of the reference (the loop has other, folded, solutions)."""
        q_u = np.atleast_2d(q_u)
        if q_v0 is None:
            guess = self.from_reference(q_u[0])
        else:
            guess = np.asarray(q_v0, float)
        out = np.empty((q_u.shape[0], self.sdev.n_v))
        for k, qu in enumerate(q_u):
            try:
                guess = self.solve(qu, guess)
            except LoopDidNotClose as err:
                raise LoopDidNotClose(f"frame {k}: {err}") from None
            out[k] = guess
        return out

    def from_reference(self, q_u: np.ndarray) -> np.ndarray:
        """q_v at one user pose, reached from the reference assembly by continuation."""
        reference = np.asarray(self.sdev.device.reference_q_user, float)
        if reference.size != self.sdev.n_u:
            raise ValueError("the device has no reference user pose to continue from: give q_v0")
        guess = np.zeros(self.sdev.n_v)
        for s in np.linspace(0.0, 1.0, CONTINUATION_STEPS + 1)[1:]:
            try:
                guess = self.solve(reference + s * (np.asarray(q_u, float) - reference), guess)
            except LoopDidNotClose as err:
                raise LoopDidNotClose(f"continuation from the reference assembly, at {s:.2f} of the way: {err}") \
                    from None
        return guess

    # --- velocities and accelerations -------------------------------------------------------------------
    def partition(self, q_u: np.ndarray, q_v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(B, h_u, h_v) at one configuration."""
        _, h_u, h_v = (np.asarray(x) for x in self._jac(q_u, q_v))
        return -np.linalg.solve(h_v, h_u), h_u, h_v

    def kinematics(self, q_u, qd_u, qdd_u, q_v0=None) -> LoopState:
        """q_v, q̇_v = B q̇_u, q̈_v = B q̈_u − h_v⁻¹ γ along a task (arrays (N, n_u))."""
        q_u, qd_u, qdd_u = (np.atleast_2d(x) for x in (q_u, qd_u, qdd_u))
        q_v = self.solve_path(q_u, q_v0)
        n, nv, nu = q_u.shape[0], self.sdev.n_v, self.sdev.n_u
        qd_v, qdd_v = np.empty((n, nv)), np.empty((n, nv))
        B = np.empty((n, nv, nu))
        residual, condition = np.empty(n), np.empty(n)
        for k in range(n):
            B[k], _, h_v = self.partition(q_u[k], q_v[k])
            qd_v[k] = B[k] @ qd_u[k]
            gamma = np.asarray(self._bias(q_u[k], q_v[k], qd_u[k], qd_v[k])).ravel()
            qdd_v[k] = B[k] @ qdd_u[k] - np.linalg.solve(h_v, gamma)
            residual[k] = np.abs(np.asarray(self.sdev.loop(q_u[k], q_v[k]))).max(initial=0.0)
            condition[k] = np.linalg.cond(h_v)
        return LoopState(q_u, q_v, qd_v, qdd_v, B, residual, condition)

    # --- forces -----------------------------------------------------------------------------------------
    def device_forces(self, state: LoopState, gravity, motor_torques=None, springs=None) -> dict[str, np.ndarray]:
        """Along a task: the device's inverse dynamics ID_e, motor and spring generalised forces (N, n_v), what
        the device requires of the user Bᵀ ID_e and applies to the user Bᵀ(Q_A + Q_s) (N, n_u), their net
        contribution to the user's equation Bᵀ[ID_e − Q_A − Q_s], and the multipliers λ (N, n_h)."""
        n = state.q_v.shape[0]
        g = np.broadcast_to(np.asarray(gravity, float), (n, 3))
        S = self.sdev.motor_selection
        QA = np.zeros((n, S.shape[1])) if motor_torques is None else np.broadcast_to(motor_torques, (n, S.shape[1]))
        k, q0, F = springs if springs is not None else self.sdev.default_spring_values()
        out = {name: [] for name in ("ID_e", "Q_A", "Q_springs", "required", "applied", "user", "lambda")}
        for i in range(n):
            id_e = np.asarray(self._id(state.q_v[i], state.qd_v[i], state.qdd_v[i], g[i])).ravel()
            qa = S @ QA[i]
            qs = np.asarray(self._springs(state.q_v[i], k, q0, F)).ravel()
            B = state.B[i]
            _, _, h_v = self.partition(state.q_u[i], state.q_v[i])
            out["ID_e"].append(id_e)
            out["Q_A"].append(qa)
            out["Q_springs"].append(qs)
            out["required"].append(B.T @ id_e)
            out["applied"].append(B.T @ (qa + qs))
            out["user"].append(B.T @ (id_e - qa - qs))
            out["lambda"].append(np.linalg.solve(h_v.T, id_e - qa - qs))
        return {name: np.array(v) for name, v in out.items()}


def brace_wrenches(device, multipliers: np.ndarray) -> dict[str, np.ndarray]:
    """The wrench each brace applies to the user (−λ of its body cut, segment frame, at the cut point): (N, 6)
    force (N) then moment (N·m), for the braces whose six equations are all in the loop."""
    out, row = {}, 0
    for cut in device.cuts:
        rows = slice(row, row + cut.n_equations)
        row += cut.n_equations
        if cut.other_is_user and cut.n_equations == 6:
            out[cut.name] = -np.asarray(multipliers)[:, rows]
    return out
