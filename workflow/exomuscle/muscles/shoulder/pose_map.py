"""Matching a pose of the project's model in MoBL-ARMS, by the bones' orientations.

The project's chain is thorax -> clavicle -> scapula -> humerus with its own angles; MoBL's inserts phantom
bodies ("unrotscap", "unrothum") that undo the parent's rotation, elevates the humerus with globe angles
(elv_angle, shoulder_elv, shoulder_rot) relative to a thorax-aligned frame, and drives the girdle from
shoulder_elv by coupler constraints. The bone frames are the same (the project's skeleton was read off this
file), so a pose is matched when every bone has the same orientation relative to the thorax:

- the couplers are switched off, so the girdle can take the project's (identified) pose, not MoBL's rhythm;
- clavicle: MoBL's sternoclavicular_r2, r3 are the project's sc_protraction, sc_elevation (same axes, order);
- scapula: acromioclavicular_r2, r3, r1 are solved so that the scapula's orientation in the thorax matches;
- humerus: elv_angle, shoulder_elv, shoulder_rot are solved so that the humerus's orientation matches
  (shoulder_elv kept in MoBL's range, >= 0);
- each phantom coordinate takes minus its parent's value, and shoulder1_r2 follows elv_angle, as MoBL's own
  couplers set them; elbow_flexion and pro_sup are the project's (same axes).

The humerus's orientation relative to the scapula then agrees as well, and the residual angle of every bone is
returned so that callers can check it, with the distance between the two models' bone origins (matched only
through orientations, so an independent check that the frames are the same). Needs OpenSim: run in a process that never imports CasADi.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from exomuscle.model.definition import Model
from exomuscle.model.numeric import body_poses

CLAVICLE = {"sternoclavicular_r2": "sc_protraction", "sternoclavicular_r3": "sc_elevation"}
SCAPULA_UNKNOWNS = ("acromioclavicular_r2", "acromioclavicular_r3", "acromioclavicular_r1")
HUMERUS_UNKNOWNS = ("elv_angle", "shoulder_elv", "shoulder_rot")
PHANTOMS = {"unrotscap_r2": "sternoclavicular_r2", "unrotscap_r3": "sternoclavicular_r3",
            "unrothum_r1": "acromioclavicular_r1", "unrothum_r2": "acromioclavicular_r2",
            "unrothum_r3": "acromioclavicular_r3"}
SAME = ("elbow_flexion", "pro_sup")
CHECKED_BODIES = ("clavicle", "scapula", "humerus", "ulna", "radius")
SOLVE_TOL = 1e-14


def _opensim():
    import opensim as osim

    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    return osim


def rotation_angle_deg(Ra: np.ndarray, Rb: np.ndarray) -> float:
    """The angle of the rotation taking frame a onto frame b."""
    return float(np.degrees(Rotation.from_matrix(Ra.T @ Rb).magnitude()))


@dataclass
class MatchedPose:
    mobl: dict[str, float]          # every MoBL coordinate that was set, rad
    residual_deg: dict[str, float]  # per bone: angle between the two models' orientations in the thorax
    humerus_in_scapula_deg: float   # the same for the humerus relative to the scapula
    origin_residual_m: dict[str, float]  # per bone: distance between the two models' bone origins


class MoblPoser:
    """MoBL-ARMS with its couplers off, posed from the project's coordinates."""

    def __init__(self, osim_path: str | Path, model: Model):
        osim = _opensim()
        self.osim = osim
        self.model = model
        self.mobl = osim.Model(str(osim_path))
        self.state = self.mobl.initSystem()
        constraints = self.mobl.getConstraintSet()
        self.shoulder1_r2 = None
        for i in range(constraints.getSize()):
            c = constraints.get(i)
            coupler = osim.CoordinateCouplerConstraint.safeDownCast(c)
            if coupler and coupler.getDependentCoordinateName() == "shoulder1_r2":
                self.shoulder1_r2 = coupler.getFunction().clone()
            c.setIsEnforced(self.state, False)
        if self.shoulder1_r2 is None:
            raise ValueError(f"{osim_path}: no coupler for shoulder1_r2")
        self.coords = self.mobl.getCoordinateSet()
        self.bodies = self.mobl.getBodySet()
        self._x = osim.Vector(1, 0.0)

    # --- MoBL side --------------------------------------------------------------------------------------
    def set(self, values: dict[str, float]) -> None:
        for name, value in values.items():
            self.coords.get(name).setValue(self.state, float(value), False)
        self.mobl.realizePosition(self.state)

    def _pose_in_ground(self, body: str) -> tuple[np.ndarray, np.ndarray]:
        T = self.bodies.get(body).getTransformInGround(self.state)
        R, p = T.R(), T.p()
        return np.array([[R.get(i, j) for j in range(3)] for i in range(3)]), np.array([p.get(i) for i in range(3)])

    def rotation_in_thorax(self, body: str) -> np.ndarray:
        return self._pose_in_ground("thorax")[0].T @ self._pose_in_ground(body)[0]

    def origin_in_thorax(self, body: str) -> np.ndarray:
        (Rt, pt), (_, p) = self._pose_in_ground("thorax"), self._pose_in_ground(body)
        return Rt.T @ (p - pt)

    def _humerus_values(self, x) -> dict[str, float]:
        self._x.set(0, float(x[0]))
        return {**dict(zip(HUMERUS_UNKNOWNS, x)), "shoulder1_r2": self.shoulder1_r2.calcValue(self._x)}

    def _scapula_values(self, x) -> dict[str, float]:
        values = dict(zip(SCAPULA_UNKNOWNS, x))
        return {**values, **{p: -values[a] for p, a in PHANTOMS.items() if a in values}}

    def _solve(self, body: str, target: np.ndarray, values_of, guess, lower) -> np.ndarray:
        def residual(x):
            self.set(values_of(x))
            return Rotation.from_matrix(target.T @ self.rotation_in_thorax(body)).as_rotvec()

        sol = least_squares(residual, guess, bounds=(lower, np.inf), xtol=SOLVE_TOL, ftol=SOLVE_TOL, gtol=SOLVE_TOL)
        self.set(values_of(sol.x))
        return sol.x

    # --- the map ----------------------------------------------------------------------------------------
    def match(self, q: np.ndarray, guess: dict[str, float] | None = None) -> MatchedPose:
        """Pose MoBL like the project's model at q (all its coordinates, rad); `guess` warm-starts the solves."""
        names = self.model.coordinate_names
        poses = body_poses(self.model, q)
        girdle = {m: float(q[names.index(p)]) for m, p in CLAVICLE.items()}
        girdle.update({p: -girdle[a] for p, a in PHANTOMS.items() if a in girdle})
        self.set({**girdle, **{n: float(q[names.index(n)]) for n in SAME}})
        guess = guess or {}
        scap0 = [guess.get(n, v) for n, v in zip(SCAPULA_UNKNOWNS, self._scapula_guess(q))]
        scap = self._solve("scapula", poses["scapula"][0], self._scapula_values, scap0, -np.inf)
        best = None
        for hum0 in self._humerus_guesses(guess):
            hum = self._solve("humerus", poses["humerus"][0], self._humerus_values, hum0, [-np.inf, 0.0, -np.inf])
            err = rotation_angle_deg(poses["humerus"][0], self.rotation_in_thorax("humerus"))
            if best is None or err < best[1] - 1e-9:
                best = (hum, err)
            if err < 1e-6:
                break
        hum = best[0]
        values = {**girdle, **self._scapula_values(scap), **self._humerus_values(hum),
                  **{n: float(q[names.index(n)]) for n in SAME}}
        self.set(values)
        residual = {b: rotation_angle_deg(poses[b][0], self.rotation_in_thorax(b)) for b in CHECKED_BODIES}
        in_scapula = rotation_angle_deg(poses["scapula"][0].T @ poses["humerus"][0],
                                        self.rotation_in_thorax("scapula").T @ self.rotation_in_thorax("humerus"))
        origins = {b: float(np.linalg.norm(poses[b][1] - self.origin_in_thorax(b))) for b in CHECKED_BODIES}
        return MatchedPose(values, residual, in_scapula, origins)

    def _scapula_guess(self, q):
        names = self.model.coordinate_names
        # the project's acromioclavicular angles are about MoBL's axes, without the phantom in between
        return [q[names.index(n)] for n in ("ac_protraction", "ac_upward_rotation", "ac_tilt")]

    @staticmethod
    def _humerus_guesses(guess):
        if all(n in guess for n in HUMERUS_UNKNOWNS):
            yield [guess[n] for n in HUMERUS_UNKNOWNS]
        for plane in (0.0, 0.8, 1.6, -0.8):
            for elevation in (0.2, 0.8, 1.4):
                yield [plane, elevation, 0.0]

    def lengths(self, muscles) -> np.ndarray:
        """Musculotendon lengths (m) of the named muscles at the current pose."""
        ms = self.mobl.getMuscles()
        return np.array([ms.get(m).getLength(self.state) for m in muscles])
