"""Rule exo_validation_id: the user's torques from inverse dynamics without and with the device (Table 5.2)."""
import os

os.environ["OMP_NUM_THREADS"] = os.environ["OPENBLAS_NUM_THREADS"] = str(snakemake.threads)

from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.exo.validation.solve import inverse_dynamics_table  # noqa: E402

i, p = snakemake.input, snakemake.params
inputs = {k: i[k] for k in ("kinematics", "torques", "thorax", "model")}
inverse_dynamics_table(inputs, i.device, p.lab_up_axis, p.gravity, snakemake.output.table)
