"""Rule exo_validation_design: the motor torques the device was designed to give on one task (exo.validation.design)."""
import os

os.environ["OMP_NUM_THREADS"] = os.environ["OPENBLAS_NUM_THREADS"] = str(snakemake.threads)

from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.exo.device.definition import Device  # noqa: E402
from exomuscle.exo.device.motors import load_catalogue  # noqa: E402
from exomuscle.exo.validation.design import design_motor_torques, design_settings  # noqa: E402
from exomuscle.exo.validation.solve import load_task, with_motors  # noqa: E402

i, p, w = snakemake.input, snakemake.params, snakemake.wildcards
catalogue = load_catalogue()
device = with_motors(Device.from_json(i.device), p.motors, catalogue)
model, data = load_task({k: i[k] for k in ("kinematics", "torques", "thorax", "model")}, p.lab_up_axis, p.gravity)
settings = design_settings(p.sizing, p.solver, p.codegen, p.device_kinematics)
design_motor_torques(model, data, device, settings, catalogue, w.task, snakemake.output.design)
