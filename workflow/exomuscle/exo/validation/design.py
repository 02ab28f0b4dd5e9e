"""The motor torques the device was designed to give, for the validation to play (exo.validation.motor_torques).

The study validates a device "designed to fully compensate the user's joint torque from inverse dynamics" (its
chapter 6.3): the design is the dynamic sizing's OCP (Eq. 5.4-5.6), the arm-only model with the device, whose
motors take what they can of the user's joint torques; the validation then asks whether those torques also relieve
the user's muscles. So the validation's motors play the design's torques instead of being optimised again with the
muscles: optimised with them at a small p_A (`optimised`), the motors take whatever each muscle cost does not want,
which measures the cost rather than the device, and on a misaligned device they are re-tuned to cancel the very
spurious loads the misalignment test looks for.

The design is solved once per task, on the customised (aligned) device, with the sizing's weights (exo.sizing.weights)
on the validation's grid, so that its controls are the validation's control columns. A misaligned device plays the
aligned design: the controller does not know the offset. Its motors may then be asked for more than their torque-speed
lines give, so the played solve leaves those lines out (part.Motors) and reports the usage instead.
"""
from __future__ import annotations

import dataclasses
import json
import logging
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from exomuscle.exo.device.definition import Device
from exomuscle.exo.device.motors import MotorSpec
from exomuscle.exo.sizing.solve import SizingSettings, solve_task
from exomuscle.model.definition import Model
from exomuscle.ocp.engine import OCP
from exomuscle.ocp.results import write_solve
from exomuscle.ocp.task_data import TaskData

log = logging.getLogger(__name__)
MOTOR_TORQUES = ("designed", "optimised")
CONTROLS_FILE, STATS_FILE = "controls.csv", "stats.json"


@dataclasses.dataclass(frozen=True)
class DesignedTorques:
    """The designed torques of each motor at the design's control times, and how the design solve ended."""

    times: np.ndarray          # (columns,)
    torques: np.ndarray        # (n_motors, columns)
    motors: tuple[str, ...]
    status: str
    success: bool
    source: str                # the design folder

    def record(self) -> dict:
        """What a played solve's stats.json says of the design it played."""
        return {"source": self.source, "status": self.status, "success": self.success,
                "motor_rms_torque_nm": {m: float(np.sqrt(np.mean(t**2))) for m, t in zip(self.motors, self.torques)}}


def design_settings(sizing_cfg: Mapping, solver_cfg: Mapping, codegen: bool, kinematics: str) -> SizingSettings:
    """The sizing's weights and IPOPT options on the validation's grid (ocp.n_intervals), the device's kinematics as
    the validation's."""
    settings = SizingSettings.from_config(sizing_cfg)
    return dataclasses.replace(settings, n_intervals=int(solver_cfg["n_intervals"]), codegen=codegen,
                               device_kinematics=kinematics)


def design_motor_torques(model: Model, data: TaskData, device: Device, settings: SizingSettings,
                         catalogue: Mapping[str, MotorSpec], task: str, out_dir: str | Path) -> dict:
    """Solve the design on one task and write it as an OCP stage's files (controls.csv holds the torques); a design
    that does not converge is kept and flagged, and every solve that plays it says so."""
    ocp, sol = solve_task(model, data, device, settings, False, catalogue)
    record = write_solve(ocp, sol, out_dir, task, {"variant": "aom", "design_of": "exo.validation.motor_torques",
                                                   "weights_source": "exo.sizing.weights",
                                                   "device_motors": {m.name: m.catalogue_model for m in device.motors}})
    level = logging.INFO if record["success"] else logging.WARNING
    log.log(level, "%s: motor design %s, %d iterations", task, record["status"], record["iter"])
    return record


def read_designed_torques(folder: str | Path, motors: tuple[str, ...]) -> DesignedTorques:
    """The torques of `motors` from a design folder (design_motor_torques), with a clear error when a motor or the
    file is missing."""
    folder = Path(folder)
    table = pd.read_csv(folder / CONTROLS_FILE)
    columns = [f"{m}_motor_torque" for m in motors]
    missing = [c for c in columns if c not in table]
    if missing:
        raise ValueError(f"{folder / CONTROLS_FILE}: no column {', '.join(missing)}: the design was solved for "
                         f"another motor set than exo.validation.motors ({', '.join(motors)})")
    stats = json.loads((folder / STATS_FILE).read_text())
    return DesignedTorques(table["time"].to_numpy(float), table[columns].to_numpy(float).T, tuple(motors),
                           str(stats["status"]), bool(stats["success"]), str(folder))


def play(ocp: OCP, designed: DesignedTorques, block: str = "Q_A") -> None:
    """Hold the problem's motor torques at the design's (OCP.fix_control), after checking that the design was
    solved on this problem's control times. Values a hair outside the stall bounds (IPOPT's bound relaxation) are
    brought onto them."""
    times = ocp.grid.control_times
    if designed.times.shape != times.shape or not np.allclose(designed.times, times, rtol=0, atol=1e-9):
        raise ValueError(f"{designed.source}: the design's {designed.times.size} control times are not this "
                         f"problem's {times.size} (ocp.n_intervals, degree and controls must be the validation's)")
    lower, upper = ocp.unpack(ocp.lbx).controls[block], ocp.unpack(ocp.ubx).controls[block]
    ocp.fix_control(block, np.clip(designed.torques, lower, upper))
