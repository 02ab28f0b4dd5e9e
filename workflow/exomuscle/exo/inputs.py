"""The exo rules' task inputs read back: every exo stage works over tasks recorded on one subject, the one the device
is customised to (or refitted to), so their motions are loaded onto one subject model."""
from __future__ import annotations

from exomuscle.model.definition import Model
from exomuscle.ocp.task_data import TaskData


def load_tasks(inputs: dict[str, dict], lab_up_axis: str, gravity_m_s2: float) -> tuple[Model, dict[str, TaskData]]:
    """Each task's identified motion, on one subject model (the customisation fits one subject)."""
    models = {task: i["model"] for task, i in inputs.items()}
    if len(set(map(str, models.values()))) != 1:
        raise ValueError(f"exo.tasks must share one subject to customise one device; their models: {models}")
    model = Model.from_json(next(iter(models.values())))
    data = {task: TaskData.from_files(i["kinematics"], i["torques"], i["thorax"], model.coordinate_names, lab_up_axis,
                                      gravity_m_s2) for task, i in inputs.items()}
    return model, data


def task_inputs(named, tasks) -> dict[str, dict]:
    """The rules' <task>_<kind> inputs back as task -> {kinematics, torques, thorax, model}."""
    kinds = ("kinematics", "torques", "thorax", "model")
    return {t: {k: str(named[f"{t}_{k}"]) for k in kinds} for t in tasks}
