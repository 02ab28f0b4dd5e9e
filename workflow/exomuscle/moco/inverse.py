"""MocoInverse from our side: the settings, the request, the subprocess, and its answer as tables.

`exomuscle.moco.inverse_process` does the OpenSim work in its own interpreter (OpenSim's libcasadi cannot share a
process with ours); this module writes its request, runs it, and turns its JSON answer into a `MocoResult`.
It imports neither opensim nor casadi.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

RESERVE_PREFIX = "reserve_"  # as inverse_process names them


@dataclass(frozen=True)
class MocoSettings:
    """The config's `moco` section (config/README.md says why each default)."""

    mesh_intervals: int = 50
    convergence_tolerance: float = 1e-6
    constraint_tolerance: float = 1e-6
    max_iterations: int | None = 3000
    min_control: float = 0.0
    reserve_optimal_force_nm: float = 100.0
    reserve_overrides_nm: dict[str, float] = field(default_factory=lambda: {"elbow_flexion": 1.0})
    reserve_pricing: str = "ours"   # exomuscle.moco.pricing; "fixed": the two settings above

    @classmethod
    def from_config(cls, moco: dict) -> "MocoSettings":
        reserves = moco.get("reserves", {})
        return cls(mesh_intervals=int(moco["mesh_intervals"]),
                   convergence_tolerance=float(moco["convergence_tolerance"]),
                   constraint_tolerance=float(moco["constraint_tolerance"]),
                   max_iterations=moco.get("max_iterations"), min_control=float(moco.get("min_control", 0.0)),
                   reserve_optimal_force_nm=float(reserves.get("optimal_force_nm", 100.0)),
                   reserve_overrides_nm={k: float(v) for k, v in reserves.get("coordinates", {}).items()},
                   reserve_pricing=reserves.get("pricing", "ours"))

    def reserves(self, coordinates: list[str]) -> dict[str, float]:
        """Optimal force (N·m) of the reserve on each coordinate; an override of an unknown coordinate is an error."""
        unknown = sorted(set(self.reserve_overrides_nm) - set(coordinates))
        if unknown:
            raise ValueError(f"moco.reserves.coordinates: {unknown} are not coordinates of the model {coordinates}")
        return {c: self.reserve_overrides_nm.get(c, self.reserve_optimal_force_nm) for c in coordinates}


def build_request(model_osim: str | Path, kinematics: str | Path, coordinates: list[str], window: tuple[float, float],
                  settings: MocoSettings, moment_arm_coordinates=("elbow_flexion",),
                  solution: str | Path | None = None, reserves: dict[str, float] | None = None) -> dict:
    """The request inverse_process reads (absolute paths: it runs in a temporary directory). `reserves`, when
    given (moco.reserves.pricing: ours), are the reserves' optimal forces instead of the settings'."""
    if reserves is not None and sorted(reserves) != sorted(coordinates):
        raise ValueError(f"reserves name {sorted(reserves)}, the model's coordinates are {sorted(coordinates)}")
    t0, tf = map(float, window)
    if not tf > t0:
        raise ValueError(f"time window {window} is empty")
    return {"model": str(Path(model_osim).resolve()), "kinematics": str(Path(kinematics).resolve()),
            "initial_time": t0, "final_time": tf, "mesh_intervals": settings.mesh_intervals,
            "convergence_tolerance": settings.convergence_tolerance,
            "constraint_tolerance": settings.constraint_tolerance, "max_iterations": settings.max_iterations,
            "min_control": settings.min_control,
            "reserves": dict(reserves) if reserves is not None else settings.reserves(list(coordinates)),
            "moment_arm_coordinates": list(moment_arm_coordinates),
            "solution": str(Path(solution).resolve()) if solution else None}


@dataclass
class MocoResult:
    """What MocoInverse answered: solver record, and per actuator its tension and moment arms at Moco's times."""

    record: dict            # status, success, iterations, objective, solver_s, solve_s, process_s, ...
    time: np.ndarray
    forces: pd.DataFrame    # time, each muscle's tension (N), each reserve's torque (N·m, column reserve_<coord>)
    controls: pd.DataFrame  # time, each actuator's control
    moment_arms: dict[str, pd.DataFrame]  # coordinate -> time, each muscle's moment arm (m)
    optimal_force: dict[str, float]
    q: pd.DataFrame         # time, each coordinate (rad), as Moco prescribed it
    answer: dict = field(default_factory=dict, repr=False)  # the process's JSON, as read

    @property
    def muscles(self) -> list[str]:
        return [c for c in self.forces.columns if c != "time" and not c.startswith(RESERVE_PREFIX)]

    def muscle_moment(self, coordinate: str) -> np.ndarray:
        """Σ d_k F_k about `coordinate` at Moco's times (N·m)."""
        d = self.moment_arms[coordinate][self.muscles].to_numpy()
        return np.sum(d * self.forces[self.muscles].to_numpy(), axis=1)

    @classmethod
    def from_answer(cls, answer: dict) -> "MocoResult":
        t = np.asarray(answer["time"], float)
        actuators = answer["actuators"]
        forces = pd.DataFrame({"time": t, **{n: a["actuation"] for n, a in actuators.items()}})
        controls = pd.DataFrame({"time": t, **{n: a["control"] for n, a in actuators.items()}})
        muscles = [n for n, a in actuators.items() if a["kind"] == "muscle"]
        coordinates = sorted({c for n in muscles for c in actuators[n]["moment_arms"]})
        arms = {c: pd.DataFrame({"time": t, **{n: actuators[n]["moment_arms"][c] for n in muscles}})
                for c in coordinates}
        record = {k: v for k, v in answer.items() if k not in ("time", "actuators", "q")}
        return cls(record, t, forces, controls, arms, {n: a["optimal_force"] for n, a in actuators.items()},
                   pd.DataFrame({"time": t, **answer["q"]}), answer)

    def save(self, path: str | Path) -> Path:
        """The answer with the run's record (request, process_s) as one JSON file; `load` reads it back."""
        path = Path(path)
        path.write_text(json.dumps(self.answer))
        return path

    @classmethod
    def load(cls, path: str | Path) -> "MocoResult":
        return cls.from_answer(json.loads(Path(path).read_text()))

    def forces_table(self) -> pd.DataFrame:
        """time, muscle tensions (N), reserve torques (N·m), each muscle's moment about each reported
        coordinate (N·m, columns <coordinate>_muscles), for a CSV."""
        out = self.forces.copy()
        for c in self.moment_arms:
            out[f"{c}_muscles"] = self.muscle_moment(c)
        return out


def run(request: dict, timeout_s: float = 3600.0, log_path: str | Path | None = None) -> MocoResult:
    """Run inverse_process on `request` in a separate interpreter, single-threaded (OPENSIM_MOCO_PARALLEL=0, as
    our solves are); a failure inside OpenSim becomes a RuntimeError with its output. IPOPT's and Moco's printout
    goes to `log_path` when given. record["process_s"] is the wall time of the whole subprocess (interpreter start
    and OpenSim import included)."""
    env = {**os.environ, "OPENSIM_MOCO_PARALLEL": "0", "OMP_NUM_THREADS": "1"}
    with tempfile.TemporaryDirectory(prefix="exomuscle_moco_") as tmp:
        req, out = Path(tmp) / "request.json", Path(tmp) / "out.json"
        req.write_text(json.dumps(request))
        start = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "exomuscle.moco.inverse_process", str(req), str(out)],
                              capture_output=True, text=True, timeout=timeout_s, cwd=tmp, env=env)
        process_s = time.perf_counter() - start
        if log_path:
            Path(log_path).write_text(proc.stdout + proc.stderr)
        if proc.returncode != 0:
            raise RuntimeError(f"MocoInverse on {request['model']} failed (exit {proc.returncode}):\n"
                               f"{proc.stdout[-3000:]}\n{proc.stderr[-4000:]}")
        answer = json.loads(out.read_text())
    return MocoResult.from_answer({**answer, "process_s": process_s, "request": request})
