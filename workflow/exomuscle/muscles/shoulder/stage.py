"""Shoulder-muscle validation stage: the MoBL-derived paths against the committed OpenSim reference."""
from __future__ import annotations

import json
import logging
from pathlib import Path

import pandas as pd

from exomuscle.core.io import write_table_csv
from exomuscle.model.symbolic import SymbolicModel
from exomuscle.muscles.shoulder.definition import load_corrections, reference_model, via_points
from exomuscle.muscles.shoulder.figures import sweep_figure, task_figure
from exomuscle.muscles.shoulder.geometry import ShoulderGeometry
from exomuscle.muscles.shoulder.reference import read_reference
from exomuscle.muscles.shoulder.validation import our_curves, validation_table

log = logging.getLogger(__name__)


def validate_shoulder_muscles(resource_dir: str, dpi: int, out_validation: str, out_curves: str,
                              out_length_png: str, out_moment_png: str, out_sweep_png: str) -> None:
    poses, reference = read_reference(resource_dir)
    choices = {m: i["choice"] for m, i in
               json.loads((Path(resource_dir) / "corrections.provenance.json").read_text())["muscles"].items()}
    geometry = ShoulderGeometry(SymbolicModel(reference_model()), via_points(resource_dir), load_corrections(resource_dir))
    curves = our_curves(geometry, poses[poses["set"] != "train"], reference)
    table = pd.concat([validation_table(curves, choices, s) for s in ("task", "sweep")], ignore_index=True)
    write_table_csv(out_validation, table)
    write_table_csv(out_curves, curves)
    task_figure(curves, "length", out_length_png, dpi)
    task_figure(curves, "moment_arm", out_moment_png, dpi)
    sweep_figure(curves, poses, out_sweep_png, dpi)
    task = table[table["pose_set"] == "task"].set_index("muscle")
    log.info("shoulder muscles meeting the goal on the tasks' usable poses: %s; not: %s",
             ", ".join(task.index[task["meets_goal_usable_poses"]]),
             ", ".join(task.index[~task["meets_goal_usable_poses"]]) or "none")
